"""``hj-pursuit`` (defenders): optimal 1v1 play from a solved table (``hj-evasion``, its
attackers' counterpart, is ``hj.evasion``).

It reads the cached solution for the scenario's kinematics (``uavintercept hj solve``) and
decides in a per-episode kernel (the strategy kernel contract of ``docs/writing-a-strategy.md``),
so that any pairing with another kernel strategy plays in the fused driver; ``act`` is
``StrategyBase``'s, which plays the same kernel over a batch. The table's interpolation and the
bang-bang turns are ``hj.kernels``.

Rules beyond the 1v1 game (documented in ``docs/optimal-play.md``): defenders act only on
attackers the network tracks (``view.tracked``; with limited links, SPEC 12.3, each on the
attackers its own picture tracks). Until one is tracked they fly the search of
``voronoi-defense`` (SPEC §4, its kernel pieces). Each defender then plays its own 1v1
against the tracked attacker of lowest value V (the one it is best placed to capture); an
attacker outside the table's box counts after every one inside it, nearest first, and is
chased by pure pursuit until it comes inside the box.

Recorded ``hj_mode`` codes (``kernels.MODE_*``): 0 idle (searching), 1 chase (the target is
outside the box, pure pursuit), 2 outside (optimal play on V: outside the capture set), 3
inside (optimal play on R: inside it).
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
from uavintercept.strategies.own_picture import (
    PictureScratch,
    group_by_picture,
    load_picture,
    picture_view,
)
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
    """``hj-pursuit``'s scratch: the interpolation's, the assignment's, and the pictures'
    (limited links, SPEC 12.3) with ``value`` (B, N) km, a picture's plan's V."""

    hj: hk.HJScratch
    assign: AssignScratch
    pictures: PictureScratch
    value: np.ndarray


def pursuit_scratch(game: GameParams, batch: int, method: int) -> PursuitScratch:
    """Scratch for ``batch`` episodes of ``game`` (assignment ``method``)."""
    N, M = game.defenders.count, game.attackers.count
    return PursuitScratch(
        hk.HJScratch.empty(),
        AssignScratch.empty(N, M, method),
        PictureScratch.empty(batch, N, M),
        np.empty((batch, N)),
    )


@kernel
def decide_pursuit(b, game, view, memory, options, scratch, heading):
    """Episode ``b``: the search where nothing is tracked, the optimal pursuit elsewhere.

    (The strategy kernel contract: ``view`` DefenderView, ``memory`` PursuitMemory,
    ``options`` PursuitOptions, ``scratch`` PursuitScratch, ``heading`` (B, N) out, rad.)
    Where the defenders' pictures differ (limited links, SPEC 12.3) each defender plays on
    its own picture (:func:`pursuit_by_picture`).
    """
    if not view.pictures_shared[b]:
        pursuit_by_picture(b, game, view, memory, options, scratch, heading)
        return
    engaged = engaged_episode(b, view.tracked)
    if engaged:
        lowest = pursue(b, game, view, memory, options, scratch, heading, memory.hj_mode,
                        memory.target, memory.value)  # fmt: skip
        if lowest < -options.hold_km and math.isnan(memory.first_inside_s[b]):
            memory.first_inside_s[b] = view.time_s[b]
    else:
        searching(b, view, memory, options, memory.engaged[b], heading, memory.hj_mode,
                  memory.target, memory.value)  # fmt: skip
    memory.engaged[b] = engaged


@kernel
def pursuit_by_picture(b, game, view, memory, options, scratch, heading):
    """The pursuit played once per distinct picture of episode ``b`` (``own_picture``), each
    defender taking its decision from its own picture: the optimal pursuit where its picture
    tracks an attacker, the search where it tracks none. ([INTERP] as in ``voronoi-defense``
    the team's memory is shared by the plans: the search progress, the assignment's memory
    of 11.3; the episode is engaged when some picture is.)"""
    ps = scratch.pictures
    pv = picture_view(view, ps)
    was, engaged_any, lowest = memory.engaged[b], False, math.inf
    group_by_picture(b, view, ps.leader)
    for i in range(ps.leader.shape[1]):
        if ps.leader[b, i] != i:
            continue
        load_picture(b, i, view, ps)
        if engaged_episode(b, ps.tracked):
            engaged_any = True
            pursue(b, game, pv, memory, options, scratch, ps.heading_out, ps.role, ps.target,
                   scratch.value)  # fmt: skip
        else:
            searching(b, pv, memory, options, was, ps.heading_out, ps.role, ps.target,
                      scratch.value)  # fmt: skip
        for k in range(i, ps.leader.shape[1]):
            if ps.leader[b, k] == i:
                heading[b, k] = ps.heading_out[b, k]
                memory.hj_mode[b, k] = ps.role[b, k]
                memory.target[b, k] = ps.target[b, k]
                memory.value[b, k] = scratch.value[b, k]
                if scratch.value[b, k] < lowest:  # (nan: none in the box)
                    lowest = scratch.value[b, k]
    if lowest < -options.hold_km and math.isnan(memory.first_inside_s[b]):
        memory.first_inside_s[b] = view.time_s[b]
    memory.engaged[b] = engaged_any


@kernel
def pursue(b, game, view, memory, options, scratch, heading, mode, target, value) -> float:
    """The optimal pursuit on the view's tracks (assigned by SPEC 11.3 unless ``roles``):
    ``heading``, ``mode``, ``target`` and ``value`` (B, N) out; returns the lowest V, km."""
    grouped = False
    if options.assign.method != ROLES:  # SPEC 11.3 (one attacker: every defender on it)
        assign_episode(
            b, view.time_s[b], view.own, view.tracked, view.target_pos, view.target_heading,
            game.defenders, game.attackers.speed, game.center, game.radius, game.dt,
            options.assign, memory.assign, scratch.assign,
        )  # fmt: skip
        grouped = view.tracked.shape[1] > 1
    return hk.pursue_episode(
        b, options.table, view.own, view.tracked, view.target_pos, view.target_heading,
        game.defenders.turn_step, scratch.hj, heading, mode, target, value, grouped,
        memory.assign.target,
    )  # fmt: skip


@kernel
def searching(b, view, memory, options, resume, heading, mode, target, value) -> None:
    """The search's headings (``resume``: returning after a lost track, the nearest waypoint
    first), ``mode`` idle, no ``target`` or ``value``: (B, N) out each."""
    own = view.own
    for i in range(own.heading.shape[1]):
        heading[b, i] = own.heading[b, i]
        mode[b, i] = hk.MODE_IDLE
        target[b, i] = -1
        value[b, i] = np.nan
    search_episode(b, own, options.plan, resume, memory.progress, heading)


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
            decide_pursuit, options, lambda game, batch: pursuit_scratch(game, batch, method)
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
