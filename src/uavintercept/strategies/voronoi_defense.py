"""Defenders: parallel search before detection, Voronoi defence after it (SPEC §2-§4, 10.1).

Before any attacker is tracked, every defender flies the boustrophedon sweep of its anchored
piece of the search region. Once the network tracks an attacker, the roles of SPEC 2.6 take
over: the hunter (its first detector) reduces the attacker's Voronoi cell (AR), the guard
keeps the cell away from the protected area (DR, overlap mode inside it), and the others
pursue (Pierson et al.). ``pierson`` and ``area-reduction`` are the same machinery with every
defender given one behaviour.

The decision is the per-episode kernel :func:`decide`; the fused driver plays it inside its
loop, and ``act`` (``StrategyBase``) plays it over a batch.
"""

from __future__ import annotations

from dataclasses import dataclass, field, replace
from typing import ClassVar, NamedTuple

import numpy as np

from uavintercept.compile.jit import kernel
from uavintercept.config.options import Assignment, DefenseOptions, RoleCode, Roles
from uavintercept.config.params import GameParams
from uavintercept.config.scenario import Scenario
from uavintercept.rules.assignment.assign import (
    AssignmentMemory,
    AssignOptions,
    AssignScratch,
    assign_episode,
    matching_columns,
)
from uavintercept.rules.defense.engagement import combine_episode, engaged_episode
from uavintercept.rules.defense.roles import RoleBook, RoleOptions, RoleScratch, defense_episode
from uavintercept.rules.search.follow import SearchProgress, Waypoints, search_episode
from uavintercept.rules.search.plan import SearchPlan, pass_radius_km
from uavintercept.rules.voronoi.cells import Cells, CellScratch, cells_episode
from uavintercept.state import DefenderView, GameState
from uavintercept.strategies.base import StrategyBase, StrategyKernel


class VoronoiOptions(NamedTuple):
    """The defence's constants: the search plan, the Voronoi neighbour threshold eps_len
    (km), the role map and the assignment of defenders to attackers (SPEC 11.3)."""

    plan: Waypoints
    min_edge_km: float
    roles: RoleOptions
    assign: AssignOptions


class VoronoiMemory(NamedTuple):
    """What the defence keeps between steps, (B, ...) each.

    Attributes:
        progress: the SearchProgress of every defender.
        engaged: (B,) bool, the episode defended at the previous step (a lost track sends
            the defenders back to their nearest waypoint).
        book: the RoleBook (hunters, guards).
        role: (B, N) int8 ``RoleCode`` executed (recorded).
        target: (B, N) int64 the attacker each defender acts on (-1; recorded).
        cell_area: (B, M) km^2 of each attacker's cell on the tracks (nan when untracked;
            recorded).
        area_steps, area_growth_steps: (B,) int64 steps with a cell area at both ends, and
            those in which some attacker's area grew (SPEC 2.2 under turn limits).
        assign: the AssignmentMemory of SPEC 11.3 (``defense.assignment`` other than
            ``roles``); ``matched`` (B, N): the defenders it predicts stop their attackers.
    """

    progress: SearchProgress
    engaged: np.ndarray
    book: RoleBook
    role: np.ndarray
    target: np.ndarray
    cell_area: np.ndarray
    area_steps: np.ndarray
    area_growth_steps: np.ndarray
    assign: AssignmentMemory

    @property
    def matched(self) -> np.ndarray:
        """(B, N) bool: the defender stops its attacker by the assignment's prediction (SPEC
        11.3; their sum is the matching's size with ``matching``; False with ``roles``)."""
        return self.assign.stops


class VoronoiScratch(NamedTuple):
    """One thread's scratch: the search and defence headings (B, N), the attackers' Cells
    and the cells', roles' and assignment's own scratch."""

    wish: np.ndarray
    desired: np.ndarray
    cells: Cells
    cell: CellScratch
    roles: RoleScratch
    assign: AssignScratch


def voronoi_scratch(game: GameParams, batch: int, method: int = 0) -> VoronoiScratch:
    """Scratch for a batch of ``batch`` episodes of ``game`` (assignment ``method``)."""
    N, M, K = game.defenders.count, game.attackers.count, game.region.shape[0]
    return VoronoiScratch(
        np.empty((batch, N)),
        np.empty((batch, N)),
        Cells.empty(batch, M, N, K),
        CellScratch.empty(M, N, K),
        RoleScratch.empty(N, M),
        AssignScratch.empty(N, M, method),
    )


def _scratch_for(method: int):
    """The scratch factory (game, batch) -> VoronoiScratch of an assignment method."""
    return lambda game, batch: voronoi_scratch(game, batch, method)


ROLES = int(Assignment.ROLES)


@kernel
def decide(b, game, view, memory, options, scratch, heading):
    """Episode ``b``: search where no attacker is tracked, the Voronoi roles elsewhere.

    (The strategy kernel contract: ``game`` GameParams, ``view`` DefenderView, ``memory``
    VoronoiMemory, ``options`` VoronoiOptions, ``scratch`` VoronoiScratch, ``heading``
    (B, N) out, rad.) The roles of SPEC 2.6 and 10.1 (``defense.assignment = "roles"``);
    :func:`decide_assigned` plays the other methods: two kernels, so that a driver compiles
    the assignment's solvers only where it plays them.
    """
    engaged = search_or_cells(b, game, view, memory, options, scratch)
    roles_and_headings(b, game, view, memory, options, scratch, heading, engaged, False)


@kernel
def decide_assigned(b, game, view, memory, options, scratch, heading):
    """:func:`decide` with ``defense.assignment`` (SPEC 11.3): each attacker's roles played
    by the defenders assigned to it (with one attacker, the roles of 10.1)."""
    engaged = search_or_cells(b, game, view, memory, options, scratch)
    if options.assign.method != ROLES:
        assign_episode(
            b, view.time_s[b], view.own, view.tracked, view.target_pos, view.target_heading,
            game.defenders, game.attackers.speed, game.center, game.radius, game.dt,
            options.assign, memory.assign, scratch.assign,
        )  # fmt: skip
    grouped = options.assign.method != ROLES and view.tracked.shape[1] > 1
    roles_and_headings(b, game, view, memory, options, scratch, heading, engaged, grouped)


@kernel
def search_or_cells(b, game, view, memory, options, scratch) -> bool:
    """The search's headings where no attacker is tracked, else the attackers' cells; returns
    whether the episode defends."""
    own = view.own
    wish, cells = scratch.wish, scratch.cells
    engaged = engaged_episode(b, view.tracked)
    for i in range(own.heading.shape[1]):
        wish[b, i] = own.heading[b, i]
    if not engaged:  # returning to the search after a lost track: the nearest waypoint first
        search_episode(b, own, options.plan, memory.engaged[b], memory.progress, wish)
    else:
        cells_episode(
            b, view.target_pos, view.tracked, own, game.region, game.center,
            options.min_edge_km, cells, scratch.cell,
        )  # fmt: skip
    return engaged


@kernel
def roles_and_headings(b, game, view, memory, options, scratch, heading, engaged, grouped):
    """The roles' desired headings (``grouped``: by the assignment), merged with the search's."""
    desired, cells = scratch.desired, scratch.cells
    defense_episode(
        b, view, cells, game.center, game.radius, options.roles, memory.book, scratch.roles,
        desired, memory.role, memory.target, grouped, memory.assign.target, memory.assign.rank,
    )  # fmt: skip
    combine_episode(
        b, engaged, view.tracked, desired, scratch.wish, cells.area, memory.cell_area,
        memory.area_steps, memory.area_growth_steps, heading, memory.cell_area,
    )  # fmt: skip
    memory.engaged[b] = engaged


@dataclass(frozen=True)
class VoronoiDefense(StrategyBase):
    """Search, then the role map ``roles`` (hunter, guard, others) of SPEC 2.6, played by
    the defenders each ``defense.assignment`` gives an attacker (SPEC 11.3).

    Recorded per step: ``role`` (RoleCode per defender), ``target`` (attacker index),
    ``cell_area`` (km^2 of each attacker's cell on the tracks, nan when untracked),
    ``matched`` (the defenders the assignment predicts stop their attackers, SPEC 11.3).
    """

    team: ClassVar[str] = "defenders"
    record: ClassVar[tuple[str, ...]] = ("role", "target", "cell_area", "matched")
    options: DefenseOptions = DefenseOptions()
    plan: SearchPlan = field(default=None, repr=False)  # type: ignore[assignment]
    pass_km: np.ndarray = field(default=None, repr=False)  # type: ignore[assignment]
    randomize_phase: bool = False  # SPEC 6(c)-1: start each defender at a random waypoint

    @classmethod
    def from_scenario(cls, scenario: Scenario) -> VoronoiDefense:
        """Read ``[defense]`` and lay out the search plan of ``[search]``."""
        return cls(
            options=scenario.defense,
            plan=SearchPlan.from_scenario(scenario),
            pass_km=pass_radius_km(scenario),
            randomize_phase=scenario.search.randomize_phase,
        )

    def describe(self) -> dict:
        """The search plan: piece areas (km^2), swaths (km) and waypoints (its grid coverage,
        a slower figure, is ``plan.coverage``)."""
        from uavintercept.rules.search.partition import polygon_area

        return {
            "search_region_km2": polygon_area(self.plan.region),
            "piece_area_km2": [polygon_area(p) for p in self.plan.pieces],
            "swath_km": self.plan.swath_km.tolist(),
            "waypoints": self.plan.counts.tolist(),
        }

    def kernel(self, game: GameParams) -> StrategyKernel:
        """:func:`decide` with the plan and the role map as its options."""
        o = self.options
        roles = np.array([o.roles.hunter, o.roles.guard, o.roles.others], np.int64)
        options = VoronoiOptions(
            Waypoints(
                self.plan.waypoints,
                np.ascontiguousarray(self.plan.counts, np.int64),
                np.ascontiguousarray(1.5 * game.defenders.speed * game.dt),  # SPEC 4.4
                np.ascontiguousarray(self.pass_km, np.float64),
            ),
            float(o.min_edge_km),
            RoleOptions(
                roles,
                int(o.guard_rule),
                int(o.guard_mode),
                float(o.guard_band_km),
                float(o.guard_hysteresis_km),
            ),
            AssignOptions.of(o, game.capture_radius),
        )
        play = decide if o.assignment == Assignment.ROLES else decide_assigned
        return StrategyKernel(play, options, _scratch_for(int(o.assignment)))

    def initial_headings(self, game: GameParams, start: GameState) -> np.ndarray:
        """Each defender starts heading at its first waypoint (SPEC 6(b)) beyond the follower's
        reach radius 1.5 v dt (SPEC 4.4): one it starts on is reached at once, and aiming at
        it would start the sweep with a turn to wherever that point happens to lie."""
        wps, counts = self.plan.waypoints, self.plan.counts  # (N, W, 2), (N,)
        gap = np.linalg.norm(wps[None] - start.defenders.pos[:, :, None], axis=-1)  # (B, N, W)
        reach = 1.5 * game.defenders.speed * game.dt  # SPEC 4.4 (the follower's switch_km)
        far = (gap >= reach[:, None]) & (np.arange(wps.shape[1]) < counts[:, None])
        k = np.where(far.any(axis=-1), far.argmax(axis=-1), 0)  # (B, N), 0 if none is beyond
        delta = wps[np.arange(len(counts)), k] - start.defenders.pos
        return np.arctan2(delta[..., 1], delta[..., 0])

    def init_memory(self, game: GameParams, start: GameState, rngs) -> VoronoiMemory:
        """Waypoint progress, role bookkeeping and the cell-area record."""
        B, N = start.defenders.active.shape
        M = start.attackers.active.shape[1]
        index = np.zeros((B, N), np.int64)
        direction = np.ones((B, N), np.int64)
        if self.randomize_phase:  # SPEC 6(c)-1: a random point of the cycle
            for b, rng in enumerate(rngs):
                index[b] = (rng.random(N) * self.plan.counts).astype(np.int64)
                direction[b] = np.where(rng.random(N) < 0.5, 1, -1)
        return VoronoiMemory(
            SearchProgress(index, direction),
            np.zeros(B, np.bool_),
            RoleBook.empty(B, M),
            np.zeros((B, N), np.int8),
            np.full((B, N), -1, np.int64),
            np.full((B, M), np.nan),
            np.zeros(B, np.int64),
            np.zeros(B, np.int64),
            AssignmentMemory.empty(B, N, M),
        )

    def episode_columns(self, memory: VoronoiMemory) -> dict[str, np.ndarray]:
        """Steps with a tracked cell and steps in which its area grew (SPEC 2.2 under turns);
        with ``defense.assignment = "matching"`` the matching's size at the first detection
        and its largest (SPEC 11.3, 11.5)."""
        return {
            "cell_area_steps": memory.area_steps,
            "cell_area_growth_steps": memory.area_growth_steps,
            **matching_columns(int(self.options.assignment), memory.assign),
        }


@dataclass(frozen=True)
class UniformDefense(VoronoiDefense):
    """A VoronoiDefense whose role map is one behaviour for everyone (set by subclasses)."""

    behaviour: ClassVar[RoleCode] = RoleCode.PURSUIT

    @classmethod
    def from_scenario(cls, scenario: Scenario):
        """Search plan as usual; every defender gets ``behaviour`` after detection."""
        b = cls.behaviour
        opts = scenario.defense.model_copy(update={"roles": Roles(hunter=b, guard=b, others=b)})
        return replace(super().from_scenario(scenario), options=opts)


@dataclass(frozen=True)
class PiersonDefense(UniformDefense):
    """Search, then Pierson et al.'s pursuit for every defender (SPEC §3)."""

    behaviour: ClassVar[RoleCode] = RoleCode.PURSUIT


@dataclass(frozen=True)
class AreaReductionDefense(UniformDefense):
    """Search, then area reduction for every defender (SPEC 2.3)."""

    behaviour: ClassVar[RoleCode] = RoleCode.AREA_REDUCTION


__all__ = ["AreaReductionDefense", "PiersonDefense", "VoronoiDefense", "DefenderView"]
