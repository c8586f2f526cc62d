"""``hj-evasion`` (attackers): optimal 1v1 evasion from a solved table, as a safety filter.

Like ``hj-pursuit`` (``hj.strategies``) it reads the cached solution for the scenario's
kinematics and decides in a per-episode kernel. Attackers act only on defenders they know
(``view.known``). Each flies at the centre O of the protected area while every known
defender's value exceeds ``margin_km``; otherwise it plays the optimal evasion against the
known defender of lowest value (a least-restrictive safety filter). The default margin is two
steps of the largest closing, 2 (v_d + v_a) dt.

Recorded ``hj_mode`` codes (``kernels.MODE_*``): 0 flying at O, 2 outside (optimal play on
V), 3 inside (optimal play on R).
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from typing import ClassVar, NamedTuple

import numpy as np

from uavintercept.compile.jit import kernel
from uavintercept.config.params import GameParams
from uavintercept.config.scenario import Scenario
from uavintercept.hj import kernels as hk
from uavintercept.hj.strategies import table_summary
from uavintercept.hj.table import ValueTable
from uavintercept.hj.tables import find_table
from uavintercept.state import GameState
from uavintercept.strategies.base import StrategyBase, StrategyKernel


def _scratch(game: GameParams, batch: int) -> hk.HJScratch:
    return hk.HJScratch.empty()


class EvasionOptions(NamedTuple):
    """``hj-evasion``'s constants: the table and the filter's margin, km."""

    table: hk.TableArrays
    margin_km: float


class EvasionMemory(NamedTuple):
    """What ``hj-evasion`` keeps: ``hj_mode`` (B, M) int8, ``threat`` (B, M) int64 (the
    defender evaded, -1: none), ``value`` (B, M) km (the lowest V of a known defender in the
    box, nan: none), all recorded; ``evasion_steps`` (B,) int64, steps in which some attacker
    evaded."""

    hj_mode: np.ndarray
    threat: np.ndarray
    value: np.ndarray
    evasion_steps: np.ndarray


@kernel
def decide_evasion(b, game, view, memory, options, scratch, heading):
    """Episode ``b``: theta* at O, or the optimal evasion of the most dangerous known defender.

    (The strategy kernel contract: ``view`` AttackerView, ``memory`` EvasionMemory,
    ``options`` EvasionOptions, ``scratch`` kernels.HJScratch, ``heading`` (B, M) out, rad.)
    """
    evading = hk.evade_episode(
        b, options.table, view.own, view.known, view.threat_pos, view.threat_heading,
        game.center, options.margin_km, game.attackers.turn_step, scratch, heading,
        memory.hj_mode, memory.threat, memory.value,
    )  # fmt: skip
    memory.evasion_steps[b] += evading


@dataclass(frozen=True, eq=False)
class HJEvasion(StrategyBase):
    """Attackers: fly at O, evading optimally when a known defender nears its HJ capture set.

    Attributes:
        table: the solved game.
        margin_km: evade when some known defender's V is below this, km (None: two steps of
            the largest closing, 2 (v_d + v_a) dt).

    Recorded per step: ``hj_mode`` (``kernels.MODE_*``), ``threat`` (the defender evaded, -1:
    none), ``value`` (its V, km; nan when no known defender is inside the box). Per episode:
    ``hj_evasion_steps``.
    """

    team: ClassVar[str] = "attackers"
    record: ClassVar[tuple[str, ...]] = ("hj_mode", "threat", "value")
    table: ValueTable = field(default=None, repr=False)  # type: ignore[assignment]
    margin_km: float | None = None

    def __post_init__(self) -> None:
        m = self.margin_km
        if m is not None and not (isinstance(m, int | float) and math.isfinite(m) and m >= 0):
            raise ValueError(f"margin_km: a distance >= 0 in km, or unset (got {m!r})")

    @classmethod
    def from_scenario(cls, scenario: Scenario, margin_km: float | None = None) -> HJEvasion:
        """The cached table for the scenario's kinematics (option: ``margin_km``)."""
        return cls(table=find_table(scenario, "hj-evasion", "attackers"), margin_km=margin_km)

    @classmethod
    def for_table(cls, scenario: Scenario, table: ValueTable) -> HJEvasion:
        """The strategy playing ``table`` (whatever is cached)."""
        return cls(table=table)

    def describe(self) -> dict:
        """The table."""
        return table_summary(self.table)

    def margin(self, game: GameParams) -> float:
        """The filter's margin, km."""
        if self.margin_km is not None:
            return float(self.margin_km)
        k = self.table.spec.kinematics
        return 2.0 * (k.defender_speed_km_s + k.attacker_speed_km_s) * game.dt

    def kernel(self, game: GameParams) -> StrategyKernel:
        """:func:`decide_evasion` with the table and the margin as its options."""
        options = EvasionOptions(hk.TableArrays.of(self.table), self.margin(game))
        return StrategyKernel(decide_evasion, options, _scratch)

    def init_memory(self, game: GameParams, start: GameState, rngs) -> EvasionMemory:
        """The record and a per-episode count of evading steps."""
        B, M = start.attackers.active.shape
        return EvasionMemory(
            np.zeros((B, M), np.int8),
            np.full((B, M), -1, np.int64),
            np.full((B, M), np.nan),
            np.zeros(B, np.int64),
        )

    def episode_columns(self, memory: EvasionMemory) -> dict[str, np.ndarray]:
        """``hj_evasion_steps``: steps in which some attacker evaded."""
        return {"hj_evasion_steps": memory.evasion_steps}
