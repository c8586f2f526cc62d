"""``hj-pursuit`` (defenders) and ``hj-evasion`` (attackers): optimal 1v1 play from a solved table.

Both read the cached solution for the scenario's kinematics (``uavintercept hj solve``) and
decide in a per-episode kernel (the strategy kernel contract of ``docs/writing-a-strategy.md``),
so that any pairing with another kernel strategy plays in the fused driver; ``act`` is
``StrategyBase``'s, which plays the same kernel over a batch. The table's interpolation and the
bang-bang turns are ``hj.kernels``.

Rules beyond the 1v1 game (documented in ``docs/optimal-play.md``):

- Defenders act only on attackers the network tracks (``view.tracked``). Until one is tracked
  they fly the search of ``voronoi-defense`` (SPEC §4, its kernel pieces). Each defender then
  plays its own 1v1 against the tracked attacker of lowest value V (the one it is best placed
  to capture); an attacker outside the table's box counts after every one inside it, nearest
  first, and is chased by pure pursuit until it comes inside the box.
- Attackers act only on defenders they know (``view.known``). Each flies at the centre O of
  the protected area while every known defender's value exceeds ``margin_km``; otherwise it
  plays the optimal evasion against the known defender of lowest value (a least-restrictive
  safety filter). The default margin is two steps of the largest closing, 2 (v_d + v_a) dt.

Recorded ``hj_mode`` codes (``kernels.MODE_*``): 0 idle (defenders: searching; attackers:
flying at O), 1 chase (defenders only: the target is outside the box, pure pursuit), 2 outside
(optimal play on V: outside the capture set), 3 inside (optimal play on R: inside it).
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from typing import ClassVar, NamedTuple

import numpy as np

from uavintercept.compile.jit import kernel
from uavintercept.config.options import Assignment
from uavintercept.config.params import GameParams
from uavintercept.config.scenario import Scenario
from uavintercept.hj import kernels as hk
from uavintercept.hj.table import ValueTable
from uavintercept.hj.tables import find_table
from uavintercept.rules.assignment.assign import (
    AssignmentMemory,
    AssignOptions,
    AssignScratch,
    assign_episode,
    matching_columns,
)
from uavintercept.rules.defense.engagement import engaged_episode
from uavintercept.rules.search.follow import SearchProgress, Waypoints, search_episode
from uavintercept.state import GameState
from uavintercept.strategies.base import StrategyBase, StrategyKernel
from uavintercept.strategies.voronoi_defense import VoronoiDefense


class PursuitOptions(NamedTuple):
    """``hj-pursuit``'s constants: the search plan, the table, and the hold threshold (km: a
    target counts as held inside the capture set below V = -hold_km, the grid's resolution)."""

    plan: Waypoints
    table: hk.TableArrays
    hold_km: float
    assign: AssignOptions


class PursuitMemory(NamedTuple):
    """What ``hj-pursuit`` keeps between steps, (B, ...) each.

    Attributes:
        progress: the SearchProgress of every defender.
        engaged: (B,) bool, the episode was engaged at the previous step.
        hj_mode: (B, N) int8 ``kernels.MODE_*`` (recorded).
        target: (B, N) int64 the attacker pursued (-1: none; recorded).
        value: (B, N) V of the defender against its target, km (nan: none or outside the
            box; recorded).
        first_inside_s: (B,) the first time a defender held its target clearly inside its
            capture set (V < -hold_km), s (nan: never).
        assign: the AssignmentMemory of SPEC 11.3 (``matched`` (B,) recorded).
    """

    progress: SearchProgress
    engaged: np.ndarray
    hj_mode: np.ndarray
    target: np.ndarray
    value: np.ndarray
    first_inside_s: np.ndarray
    assign: AssignmentMemory

    @property
    def matched(self) -> np.ndarray:
        """(B, N) bool: the defender stops its attacker by the assignment's prediction (SPEC
        11.3; their sum is the matching's size with ``matching``; False with ``roles``)."""
        return self.assign.stops


ROLES = int(Assignment.ROLES)


class PursuitScratch(NamedTuple):
    """``hj-pursuit``'s scratch: the interpolation's and the assignment's."""

    hj: hk.HJScratch
    assign: AssignScratch


@kernel
def decide_pursuit(b, game, view, memory, options, scratch, heading):
    """Episode ``b``: the search where nothing is tracked, the optimal pursuit elsewhere.

    (The strategy kernel contract: ``view`` DefenderView, ``memory`` PursuitMemory,
    ``options`` PursuitOptions, ``scratch`` PursuitScratch, ``heading`` (B, N) out, rad.)
    """
    own = view.own
    engaged = engaged_episode(b, view.tracked)
    if engaged:
        grouped = False
        if options.assign.method != ROLES:  # SPEC 11.3 (one attacker: every defender on it)
            assign_episode(
                b, view.time_s[b], own, view.tracked, view.target_pos, view.target_heading,
                game.defenders, game.attackers.speed, game.center, game.radius, game.dt,
                options.assign, memory.assign, scratch.assign,
            )  # fmt: skip
            grouped = view.tracked.shape[1] > 1
        lowest = hk.pursue_episode(
            b, options.table, own, view.tracked, view.target_pos, view.target_heading,
            game.defenders.turn_step, scratch.hj, heading, memory.hj_mode, memory.target,
            memory.value, grouped, memory.assign.target,
        )  # fmt: skip
        if lowest < -options.hold_km and math.isnan(memory.first_inside_s[b]):
            memory.first_inside_s[b] = view.time_s[b]
    else:  # returning to the search after a lost track: the nearest waypoint first
        for i in range(own.heading.shape[1]):
            heading[b, i] = own.heading[b, i]
            memory.hj_mode[b, i] = hk.MODE_IDLE
            memory.target[b, i] = -1
            memory.value[b, i] = np.nan
        search_episode(b, own, options.plan, memory.engaged[b], memory.progress, heading)
    memory.engaged[b] = engaged


def _scratch(game: GameParams, batch: int) -> hk.HJScratch:
    return hk.HJScratch.empty()


def table_summary(table: ValueTable) -> dict:
    """What a run's results say of the table played (``Results.extra``)."""
    g = table.spec.grid
    return {
        "hj_grid": list(g.shape),
        "hj_box_km": g.box_km,
        "hj_horizon_s": table.spec.horizon_s,
        "hj_accuracy": table.spec.accuracy,
    }


@dataclass(frozen=True, eq=False)
class HJPursuit(StrategyBase):
    """Defenders: search, then each plays the optimal 1v1 pursuit of a solved HJ game.

    Recorded per step: ``hj_mode`` (``kernels.MODE_*``), ``target`` (attacker index, -1:
    none) and ``value`` (V of the defender against its target, km; nan when none or outside
    the box). Per episode: ``hj_first_inside_s``.

    Attributes:
        table: the solved game.
        search: the ``voronoi-defense`` whose search plan (and start headings) it flies.
    """

    team: ClassVar[str] = "defenders"
    record: ClassVar[tuple[str, ...]] = ("hj_mode", "target", "value", "matched")
    table: ValueTable = field(default=None, repr=False)  # type: ignore[assignment]
    search: VoronoiDefense = field(default=None, repr=False)  # type: ignore[assignment]

    @classmethod
    def from_scenario(cls, scenario: Scenario) -> HJPursuit:
        """The cached table for the scenario's kinematics and its search plan."""
        return cls.for_table(scenario, find_table(scenario, "hj-pursuit", "defenders"))

    @classmethod
    def for_table(cls, scenario: Scenario, table: ValueTable) -> HJPursuit:
        """The strategy for ``scenario`` playing ``table`` (whatever is cached)."""
        return cls(table=table, search=VoronoiDefense.from_scenario(scenario))

    def describe(self) -> dict:
        """The search plan and the table."""
        return {**self.search.describe(), **table_summary(self.table)}

    def kernel(self, game: GameParams) -> StrategyKernel:
        """:func:`decide_pursuit` with the search plan and the table as its options."""
        options = PursuitOptions(
            self.search.kernel(game).options.plan,
            hk.TableArrays.of(self.table),
            float(self.table.spec.grid.resolution_km),
            AssignOptions.of(self.search.options, game.capture_radius),
        )
        method = int(self.search.options.assignment)
        return StrategyKernel(
            decide_pursuit,
            options,
            lambda game, batch: PursuitScratch(
                hk.HJScratch.empty(),
                AssignScratch.empty(game.defenders.count, game.attackers.count, method),
            ),
        )

    def initial_headings(self, game: GameParams, start: GameState) -> np.ndarray:
        """As ``voronoi-defense``: at the first waypoint beyond the follower's reach."""
        return self.search.initial_headings(game, start)

    def init_memory(self, game: GameParams, start: GameState, rngs) -> PursuitMemory:
        """The search progress (``voronoi-defense``'s), the record and the first-inside time."""
        B, N = start.defenders.active.shape
        return PursuitMemory(
            self.search.init_memory(game, start, rngs).progress,
            np.zeros(B, np.bool_),
            np.zeros((B, N), np.int8),
            np.full((B, N), -1, np.int64),
            np.full((B, N), np.nan),
            np.full(B, np.nan),
            AssignmentMemory.empty(B, N, start.attackers.active.shape[1]),
        )

    def episode_columns(self, memory: PursuitMemory) -> dict[str, np.ndarray]:
        """``hj_first_inside_s``: when a defender first held its target clearly inside its
        capture set (V below minus the grid's resolution; nan: never)."""
        return {
            "hj_first_inside_s": memory.first_inside_s,
            **matching_columns(int(self.search.options.assignment), memory.assign),
        }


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
