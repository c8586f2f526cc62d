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
from typing import ClassVar

import numpy as np

from uavintercept.config.options import Assignment, RoleCode
from uavintercept.config.params import GameParams
from uavintercept.config.scenario import Scenario
from uavintercept.config.tables import DefenseOptions, Roles
from uavintercept.libm import arctan2
from uavintercept.rules.assignment.assign import AssignmentMemory, AssignOptions, matching_columns
from uavintercept.rules.defense.roles import RoleBook, RoleOptions
from uavintercept.rules.search.follow import SearchProgress, Waypoints
from uavintercept.rules.search.plan import SearchPlan, pass_radius_km
from uavintercept.state import DefenderView, GameState
from uavintercept.strategies.base import StrategyBase, StrategyKernel
from uavintercept.strategies.voronoi_kernels import (
    ROLES,
    VoronoiMemory,
    VoronoiOptions,
    VoronoiScratch,
    decide,
    decide_assigned,
    scratch_for,
    voronoi_scratch,
)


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
        return StrategyKernel(play, options, scratch_for(int(o.assignment)))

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
        return arctan2(delta[..., 1], delta[..., 0])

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


__all__ = [
    "ROLES",
    "AreaReductionDefense",
    "DefenderView",
    "PiersonDefense",
    "VoronoiDefense",
    "VoronoiMemory",
    "VoronoiOptions",
    "VoronoiScratch",
    "decide",
    "decide_assigned",
    "voronoi_scratch",
]
