"""Attacker ``vo-evasion``: head for the protected area; evade threatening defenders (SPEC §1).

The intent (fly at O) and the avoidance (the velocity-obstacle correction of the known,
threatening defenders) are both decided by ``rules.evasion.batch.vo_episode``; this module
resolves the options once and keeps the memory the rule needs (the previous side and threat
set, for ties and the damping options) and the explanation of every step. The decision is
the per-episode kernel :func:`decide`.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import ClassVar, NamedTuple

import numpy as np

from uavintercept.compile.jit import kernel
from uavintercept.config.params import GameParams
from uavintercept.config.scenario import Scenario
from uavintercept.config.tables import EvasionOptions
from uavintercept.rules.evasion.batch import (
    VODecision,
    VOOptions,
    VOScratch,
    count_threats_episode,
    vo_episode,
)
from uavintercept.rules.evasion.cases import VOCase
from uavintercept.rules.primitives import bearing_to
from uavintercept.state import GameState
from uavintercept.strategies.base import StrategyBase, StrategyKernel


class EvasionKernelOptions(NamedTuple):
    """The evasion's constants: whether it evades at all (else it flies at O, the paired
    "no evasion" arm of protocol P1) and the rule's options."""

    enabled: bool
    vo: VOOptions


NO_GOALS = np.zeros((1, 1, 2))  # the goal of every attacker is O (``vo_episode``'s goals)


class EvasionMemory(NamedTuple):
    """What the attacker keeps between steps, (B, ...) each.

    Attributes:
        decision: this step's VODecision (recorded: ``case``, ``threats``, ``dplus``,
            ``dminus``; the next step reads its ``side`` and ``threats`` as the previous).
        prev_side, prev_threats: the previous step's side (B, M) and threat sets (B, M, N).
        desired: (B, M) theta*, rad (recorded).
        steps_threat_1, steps_threat_2, steps_threat_3: (B,) int64 steps in which some
            attacker had at least 1, 2, 3 threats (SPEC 6(c)-3).
        first_evasion_s: (B,) first time some attacker had a threat, s (nan: never).
    """

    decision: VODecision
    prev_side: np.ndarray
    prev_threats: np.ndarray
    desired: np.ndarray
    steps_threat_1: np.ndarray
    steps_threat_2: np.ndarray
    steps_threat_3: np.ndarray
    first_evasion_s: np.ndarray

    @property
    def case(self) -> np.ndarray:
        """(B, M) int64 the VOCase that decided (NOT_DECIDED when not evading)."""
        return self.decision.case

    @property
    def threats(self) -> np.ndarray:
        """(B, M, N) bool, the threat sets T."""
        return self.decision.threats

    @property
    def dplus(self) -> np.ndarray:
        """(B, M) combined CCW escape margin, rad (nan: none used)."""
        return self.decision.dplus

    @property
    def dminus(self) -> np.ndarray:
        """(B, M) combined CW escape margin, rad (nan: none used)."""
        return self.decision.dminus


@kernel
def decide(b, game, view, memory, options, scratch, heading):
    """Episode ``b``: theta* from the velocity-obstacle rule (or straight at O when disabled).

    (The strategy kernel contract: ``view`` AttackerView, ``memory`` EvasionMemory,
    ``options`` EvasionKernelOptions, ``scratch`` VOScratch, ``heading`` (B, M) out, rad.)
    """
    evade_episode(b, game, view, memory, options, scratch, heading, False, NO_GOALS)


@kernel
def evade_episode(b, game, view, memory, options, scratch, heading, use_goals, goals) -> None:
    """:func:`decide`, each attacker heading for its point of ``goals`` (B, M, 2) km with
    ``use_goals`` (else for O)."""
    own = view.own
    M = own.heading.shape[1]
    if options.enabled:
        d = memory.decision
        vo_episode(
            b, game, view, options.vo, memory.prev_side, memory.prev_threats, scratch, d,
            use_goals, goals,
        )  # fmt: skip
        for j in range(M):
            heading[b, j] = d.heading[b, j]
            memory.prev_side[b, j] = d.side[b, j]
            for i in range(d.threats.shape[2]):
                memory.prev_threats[b, j, i] = d.threats[b, j, i]
        count_threats_episode(
            b, d.threats, view.time_s[b], memory.steps_threat_1, memory.steps_threat_2,
            memory.steps_threat_3, memory.first_evasion_s,
        )  # fmt: skip
    else:
        for j in range(M):  # straight at O (or the goal)
            gx, gy = game.center[0], game.center[1]
            if use_goals:
                gx, gy = goals[b, j, 0], goals[b, j, 1]
            heading[b, j] = bearing_to(own.pos[b, j, 0], own.pos[b, j, 1], gx, gy)
    for j in range(M):
        memory.desired[b, j] = heading[b, j]


@dataclass(frozen=True)
class VOEvasionAttacker(StrategyBase):
    """The study's evasive attacker, options of SPEC §0.5 ``[evasion]``.

    With ``enabled = False`` it flies at O exactly like ``direct`` (the paired "no evasion"
    arm of protocol P1); detection and knowledge are unchanged.

    Recorded per step (``attackers.<key>`` in the trajectory): ``case`` (the rule that
    decided, ``VOCase`` codes, -1 when not evading), ``threats`` (B, M, N), ``dplus`` /
    ``dminus`` (the combined escape margins, rad), ``desired`` (theta*, rad).
    """

    team: ClassVar[str] = "attackers"
    record: ClassVar[tuple[str, ...]] = ("case", "threats", "dplus", "dminus", "desired")
    options: EvasionOptions = EvasionOptions()
    threat_radius_km: float = 5.0

    @classmethod
    def from_scenario(cls, scenario: Scenario) -> VOEvasionAttacker:
        """Read ``[evasion]`` and the threat radius d."""
        return cls(options=scenario.evasion, threat_radius_km=scenario.threat_radius_km)

    def kernel(self, game: GameParams) -> StrategyKernel:
        """:func:`decide` with the options resolved to the values and codes it takes."""
        o = self.options
        vo = VOOptions(
            float(self.threat_radius_km),
            int(o.threat_test),
            math.inf if o.horizon_s is None else float(o.horizon_s),
            int(o.multi_threat),
            float(o.multi_factor),
            math.radians(o.clear_margin_deg),
            0.0 if o.side_switch_deg is None else math.radians(o.side_switch_deg),
            bool(o.lookahead),
            bool(o.avoid_all_known),
        )
        scratch = lambda game, batch: VOScratch.empty(game.defenders.count)  # noqa: E731
        return StrategyKernel(decide, EvasionKernelOptions(bool(o.enabled), vo), scratch)

    def init_memory(self, game: GameParams, start: GameState, rngs) -> EvasionMemory:
        """Previous side and threats, the last explanation, and per-episode counters."""
        B, M = start.attackers.active.shape
        N = start.defenders.active.shape[1]
        decision = VODecision(
            start.attackers.heading.copy(),
            np.full((B, M), VOCase.NOT_DECIDED, np.int64),
            np.zeros((B, M, N), np.bool_),
            np.full((B, M), np.nan),
            np.full((B, M), np.nan),
            np.zeros((B, M), np.int64),
        )
        return EvasionMemory(
            decision,
            np.zeros((B, M), np.int64),
            np.zeros((B, M, N), np.bool_),
            start.attackers.heading.copy(),
            np.zeros(B, np.int64),
            np.zeros(B, np.int64),
            np.zeros(B, np.int64),
            np.full(B, np.nan),
        )

    def episode_columns(self, memory: EvasionMemory) -> dict[str, np.ndarray]:
        """Steps with at least 1, 2 and 3 threats (SPEC 6(c)-3) and the first evasion time."""
        return {
            "steps_threat_ge1": memory.steps_threat_1,
            "steps_threat_ge2": memory.steps_threat_2,
            "steps_threat_ge3": memory.steps_threat_3,
            "first_evasion_s": memory.first_evasion_s,
        }
