"""Defenders: parallel search before detection, Voronoi defence after it (SPEC §2-§4, 10.1).

Before any attacker is tracked, every defender flies the boustrophedon sweep of its anchored
piece of the search region. Once the network tracks an attacker, the roles of SPEC 2.6 take
over: the hunter (its first detector) reduces the attacker's Voronoi cell (AR), the guard
keeps the cell away from the protected area (DR, overlap mode inside it), and the others
pursue (Pierson et al.). ``pierson`` and ``area-reduction`` are the same machinery with every
defender given one behaviour.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from functools import cached_property
from typing import ClassVar, NamedTuple

import numpy as np

from uavintercept.config.options import DefenseOptions, GuardMode, GuardRule, Role, Roles
from uavintercept.config.params import GameParams
from uavintercept.config.scenario import Scenario
from uavintercept.game.state import GameState
from uavintercept.rules.defense import engagement as ke
from uavintercept.rules.defense import guards as kg
from uavintercept.rules.defense import roles as kd
from uavintercept.rules.search.follow import search_batch
from uavintercept.rules.search.plan import SearchPlan, pass_radius_km
from uavintercept.rules.sensing.views import DefenderView
from uavintercept.rules.voronoi.cells import attacker_cells_batch
from uavintercept.strategies.base import Memory, StrategyBase

_ROLE = {
    Role.AR: kd.AR,
    Role.DR: kd.DR,
    Role.PIERSON: kd.PIERSON,
    Role.PURE_PURSUIT: kd.PURE_PURSUIT,
}
_RULE = {
    GuardRule.NEAREST_CRITICAL_POINT: kg.GUARD_NEAREST_CRITICAL,
    GuardRule.NEAREST_CENTER_AT_DETECTION: kg.GUARD_AT_DETECTION,
    GuardRule.NEAREST_CENTER: kg.GUARD_NEAREST_CENTER,
    GuardRule.CRITICAL_FACE_OWNER: kg.GUARD_FACE_OWNER,
}
_MODE = {
    GuardMode.DR_OVERLAP: kd.MODE_DR_OVERLAP,
    GuardMode.DR_ONLY: kd.MODE_DR_ONLY,
    GuardMode.SWITCHING: kd.MODE_SWITCHING,
}


class DefenseKernelOptions(NamedTuple):
    """The defence's constants as its kernels take them (``kernels.rollout`` ``dopt``)."""

    waypoints: np.ndarray  # (N, W, 2) km, padded
    counts: np.ndarray  # (N,) waypoints per defender
    switch_km: np.ndarray  # (N,) reach radius, km
    pass_km: np.ndarray  # (N,) passed-behind radius, km
    min_edge_km: float
    role_codes: np.ndarray  # (3,) behaviours of the hunter, the guard and the others
    guard_rule: int
    guard_mode: int
    band_km: float
    hysteresis_km: float


# memory keys in the order of ``kernels.rollout.play_batch``'s ``dmem``
MEMORY_KEYS = (
    "wp_index", "wp_direction", "engaged", "was_done", "hunter_of", "guard_of", "started",
    "fixed_guard", "role", "target", "cell_area", "area_steps", "area_growth_steps",
)  # fmt: skip


@dataclass(frozen=True)
class VoronoiDefense(StrategyBase):
    """Search, then the role map ``roles`` (hunter, guard, others) of SPEC 2.6.

    Recorded per step: ``role`` (RoleCode per defender), ``target`` (attacker index),
    ``cell_area`` (km^2 of each attacker's cell on the tracks, nan when untracked).
    """

    team: ClassVar[str] = "defenders"
    record: ClassVar[tuple[str, ...]] = ("role", "target", "cell_area")
    options: DefenseOptions = DefenseOptions()
    plan: SearchPlan = field(default=None, repr=False)  # type: ignore[assignment]
    pass_km: np.ndarray = field(default=None, repr=False)  # type: ignore[assignment]

    @classmethod
    def from_scenario(cls, scenario: Scenario) -> VoronoiDefense:
        """Read ``[defense]`` and lay out the search plan of ``[search]``."""
        return cls(
            options=scenario.defense,
            plan=SearchPlan.from_scenario(scenario),
            pass_km=pass_radius_km(scenario),
        )

    def describe(self) -> dict:
        """The search plan: piece areas (km^2), swaths (km), waypoints and grid coverage."""
        from uavintercept.rules.search.partition import polygon_area

        return {
            "search_region_km2": polygon_area(self.plan.region),
            "piece_area_km2": [polygon_area(p) for p in self.plan.pieces],
            "swath_km": self.plan.swath_km.tolist(),
            "waypoints": self.plan.counts.tolist(),
            "coverage_per_cycle": self.plan.coverage.tolist(),
        }

    @cached_property
    def role_codes(self) -> np.ndarray:
        """(3,) behaviour codes of the hunter, the guard and the others."""
        r = self.options.roles
        return np.array([_ROLE[r.hunter], _ROLE[r.guard], _ROLE[r.others]], np.int64)

    def kernel_options(self, params: GameParams) -> DefenseKernelOptions:
        """The options resolved to the values and codes the kernels take."""
        o = self.options
        return DefenseKernelOptions(
            self.plan.waypoints,
            self.plan.counts,
            own_switch_km(params),
            self.pass_km,
            o.min_edge_km,
            self.role_codes,
            _RULE[o.guard_rule],
            _MODE[o.guard_mode],
            o.guard_band_km,
            o.guard_hysteresis_km,
        )

    def initial_headings(self, params: GameParams, state: GameState) -> np.ndarray:
        """Each defender starts heading at its first waypoint (SPEC 6(b)) beyond the follower's
        reach radius 1.5 v dt (SPEC 4.4): one it starts on is reached at once, and aiming at
        it would start the sweep with a turn to wherever that point happens to lie."""
        wps, counts = self.plan.waypoints, self.plan.counts  # (N, W, 2), (N,)
        gap = np.linalg.norm(wps[None] - state.defenders.pos[:, :, None], axis=-1)  # (B, N, W)
        far = (gap >= own_switch_km(params)[:, None]) & (np.arange(wps.shape[1]) < counts[:, None])
        k = np.where(far.any(axis=-1), far.argmax(axis=-1), 0)  # (B, N), 0 if none is beyond
        delta = wps[np.arange(len(counts)), k] - state.defenders.pos
        return np.arctan2(delta[..., 1], delta[..., 0])

    def init_memory(self, params: GameParams, state: GameState, rngs) -> Memory:
        """Waypoint progress, role bookkeeping and the cell-area record."""
        B, N = state.defenders.active.shape
        M = state.attackers.active.shape[1]
        index = np.zeros((B, N), np.int64)
        direction = np.ones((B, N), np.int64)
        if params.scenario.search.randomize_phase:  # SPEC 6(c)-1: a random point of the cycle
            for b, rng in enumerate(rngs):
                index[b] = (rng.random(N) * self.plan.counts).astype(np.int64)
                direction[b] = np.where(rng.random(N) < 0.5, 1, -1)
        return {
            "wp_index": index,
            "wp_direction": direction,
            "engaged": np.zeros(B, np.bool_),
            "was_done": np.zeros(B, np.bool_),
            "hunter_of": np.full((B, M), -1, np.int64),
            "guard_of": np.full((B, M), -1, np.int64),
            "started": np.zeros((B, M), np.bool_),
            "fixed_guard": np.full((B, M), -1, np.int64),
            "role": np.zeros((B, N), np.int8),
            "target": np.full((B, N), -1, np.int64),
            "cell_area": np.full((B, M), np.nan),
            "area_steps": np.zeros(B, np.int64),
            "area_growth_steps": np.zeros(B, np.int64),
        }

    def act(self, params: GameParams, view: DefenderView, memory: Memory):
        """Search where no attacker is tracked; the Voronoi roles elsewhere."""
        own, k = view.own, self.kernel_options(params)
        # engaged: some attacker tracked; resume: a lost track, back to the nearest waypoint
        engaged, resume, searching, idle, frozen = ke.engagement_batch(
            view.tracked, view.done, memory["engaged"], memory["was_done"]
        )
        wish = search_batch(
            own.pos, own.heading, own.active, k.waypoints, k.counts, k.switch_km, k.pass_km,
            searching, resume, memory["wp_index"], memory["wp_direction"],
        )  # fmt: skip
        _, _, mid, length, area, critical = attacker_cells_batch(
            view.target_pos, view.tracked, own.pos, own.active, params.region, params.center,
            k.min_edge_km, idle,
        )  # fmt: skip
        desired, role, target = kd.defense_batch(
            own.pos, own.heading, own.active, view.target_pos, view.tracked,
            view.first_detector, mid, length, critical, params.center, params.radius,
            k.role_codes, k.guard_rule, k.guard_mode, k.band_km, k.hysteresis_km,
            memory["hunter_of"], memory["guard_of"], memory["started"], memory["fixed_guard"],
            frozen, memory["role"], memory["target"],
        )  # fmt: skip
        # defence headings where engaged; the cell-area record (nan where not tracked)
        heading, area = ke.combine_batch(
            engaged,
            view.tracked,
            desired,
            wish,
            area,
            memory["cell_area"],
            memory["area_steps"],
            memory["area_growth_steps"],
        )
        memory.update(engaged=engaged, was_done=view.done, role=role, target=target, cell_area=area)
        return heading, memory

    def episode_columns(self, memory: Memory) -> dict[str, np.ndarray]:
        """Steps with a tracked cell and steps in which its area grew (SPEC 2.2 under turns)."""
        return {
            "cell_area_steps": memory["area_steps"],
            "cell_area_growth_steps": memory["area_growth_steps"],
        }


def own_switch_km(params: GameParams) -> np.ndarray:
    """SPEC 4.4: a waypoint is reached within 1.5 v dt."""
    return 1.5 * params.defenders.speed * params.dt


@dataclass(frozen=True)
class UniformDefense(VoronoiDefense):
    """A VoronoiDefense whose role map is one behaviour for everyone (set by subclasses)."""

    behaviour: ClassVar[Role] = Role.PIERSON

    @classmethod
    def from_scenario(cls, scenario: Scenario):
        """Search plan as usual; every defender gets ``behaviour`` after detection."""
        opts = scenario.defense.model_copy(
            update={"roles": Roles(hunter=cls.behaviour, guard=cls.behaviour, others=cls.behaviour)}
        )
        return cls(
            options=opts, plan=SearchPlan.from_scenario(scenario), pass_km=pass_radius_km(scenario)
        )


@dataclass(frozen=True)
class PiersonDefense(UniformDefense):
    """Search, then Pierson et al.'s pursuit for every defender (SPEC §3)."""

    behaviour: ClassVar[Role] = Role.PIERSON


@dataclass(frozen=True)
class AreaReductionDefense(UniformDefense):
    """Search, then area reduction for every defender (SPEC 2.3)."""

    behaviour: ClassVar[Role] = Role.AR
