"""Attacker ``vo-evasion``: head for the protected area; evade threatening defenders (SPEC §1).

The intent (fly at O) and the avoidance (the velocity-obstacle correction of the known,
threatening defenders) are both computed by ``kernels.vo_batch.vo_decide_batch``;
this module only resolves the options once and keeps the memory the rule needs (the previous
side and threat set, for ties and the damping options) and the explanation of every step.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import ClassVar, NamedTuple

import numpy as np

from uavintercept.config.options import EvasionOptions
from uavintercept.config.params import GameParams
from uavintercept.config.scenario import Scenario
from uavintercept.game.state import GameState
from uavintercept.rules.evasion import batch as vb
from uavintercept.rules.evasion import decide as vo
from uavintercept.rules.evasion.vo import MULTI_THREAT_CODE, THREAT_TEST_CODE
from uavintercept.rules.geom import bearing_to_batch
from uavintercept.rules.sensing.views import AttackerView
from uavintercept.strategies.base import Memory, StrategyBase


class EvasionKernelOptions(NamedTuple):
    """``[evasion]`` as the kernels take it (``kernels.rollout`` ``aopt``)."""

    enabled: bool
    threat_radius_km: float
    threat_test: int
    horizon_s: float  # inf: no horizon
    multi_mode: int
    multi_factor: float
    clear_margin_rad: float  # H1, 0: off
    side_switch_rad: float  # H2, 0: off
    lookahead: bool  # H3
    avoid_all_known: bool


# memory keys in the order of ``kernels.rollout.play_batch``'s ``amem``
MEMORY_KEYS = (
    "side", "threats", "case", "dplus", "dminus", "desired", "steps_threat_1",
    "steps_threat_2", "steps_threat_3", "first_evasion_s",
)  # fmt: skip


@dataclass(frozen=True)
class VOEvasionAttacker(StrategyBase):
    """The study's evasive attacker, options of SPEC §0.5 ``[evasion]``.

    With ``enabled = False`` it flies at O exactly like ``direct`` (the paired "no evasion"
    arm of protocol P1); detection and knowledge are unchanged.

    Recorded per step (``attackers.<key>`` in the trajectory): ``case`` (the rule that decided,
    ``evasion.VOCase`` codes, -1 when not evading), ``threats`` (B, M, N), ``dplus`` /
    ``dminus`` (the combined escape margins, rad), ``desired`` (theta*, rad).
    """

    team: ClassVar[str] = "attackers"
    record: ClassVar[tuple[str, ...]] = ("case", "threats", "dplus", "dminus", "desired")
    options: EvasionOptions = EvasionOptions()

    @classmethod
    def from_scenario(cls, scenario: Scenario) -> VOEvasionAttacker:
        """Read ``[evasion]``."""
        return cls(options=scenario.evasion)

    def kernel_options(self, params: GameParams) -> EvasionKernelOptions:
        """The options resolved to the values and codes the kernels take."""
        o = self.options
        return EvasionKernelOptions(
            o.enabled,
            params.threat_radius,
            THREAT_TEST_CODE[o.threat_test],
            math.inf if o.horizon_s is None else o.horizon_s,
            MULTI_THREAT_CODE[o.multi_threat],
            o.multi_factor,
            math.radians(o.clear_margin_deg),
            0.0 if o.side_switch_deg is None else math.radians(o.side_switch_deg),
            o.lookahead,
            o.avoid_all_known,
        )

    def init_memory(self, params: GameParams, state: GameState, rngs) -> Memory:
        """Previous side and threats, the last explanation, and per-episode counters."""
        B, M = state.attackers.active.shape
        N = state.defenders.active.shape[1]
        return {
            "side": np.zeros((B, M), np.int64),
            "threats": np.zeros((B, M, N), np.bool_),
            "case": np.full((B, M), vo.NOT_DECIDED, np.int64),
            "dplus": np.full((B, M), np.nan),
            "dminus": np.full((B, M), np.nan),
            "desired": state.attackers.heading.copy(),
            "steps_threat_1": np.zeros(B, np.int64),
            "steps_threat_2": np.zeros(B, np.int64),
            "steps_threat_3": np.zeros(B, np.int64),
            "first_evasion_s": np.full(B, np.nan),
        }

    def act(self, params: GameParams, view: AttackerView, memory: Memory):
        """theta* from the velocity-obstacle rule (or straight at O when disabled)."""
        own, k = view.own, self.kernel_options(params)
        if not k.enabled:
            heading = bearing_to_batch(own.pos, params.center)
            memory["desired"] = heading
            return heading, memory
        heading, case, threats, dplus, dminus, side = vb.vo_decide_batch(
            own.pos, own.heading, params.attackers.speed, own.active, view.threat_pos,
            view.threat_heading, params.defenders.speed, view.known, params.center,
            k.threat_radius_km, params.attackers.turn_step, k.threat_test, k.horizon_s,
            k.multi_mode, k.multi_factor, k.clear_margin_rad, k.side_switch_rad, k.lookahead,
            k.avoid_all_known, memory["side"], memory["threats"], view.done,
        )  # fmt: skip
        vb.count_threats_batch(
            threats,
            view.time_s,
            memory["steps_threat_1"],
            memory["steps_threat_2"],
            memory["steps_threat_3"],
            memory["first_evasion_s"],
        )
        memory.update(
            side=side, threats=threats, case=case, dplus=dplus, dminus=dminus, desired=heading
        )
        return heading, memory

    def episode_columns(self, memory: Memory) -> dict[str, np.ndarray]:
        """Steps with at least 1, 2 and 3 threats (SPEC 6(c)-3) and the first evasion time."""
        return {
            "steps_threat_ge1": memory["steps_threat_1"],
            "steps_threat_ge2": memory["steps_threat_2"],
            "steps_threat_ge3": memory["steps_threat_3"],
            "first_evasion_s": memory["first_evasion_s"],
        }
