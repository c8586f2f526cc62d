"""Baseline strategies: a straight-line attacker and pure-pursuit defenders."""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import ClassVar, NamedTuple

import numpy as np

from uavintercept.compile.jit import kernel, njit
from uavintercept.config.options import Assignment, RoleCode
from uavintercept.config.params import GameParams
from uavintercept.config.scenario import Scenario
from uavintercept.config.tables import DefenseOptions
from uavintercept.libm import arctan2
from uavintercept.rules.assignment.assign import (
    AssignmentMemory,
    AssignOptions,
    AssignScratch,
    assign_episode,
    matching_columns,
)
from uavintercept.rules.primitives import bearing_to
from uavintercept.state import GameState
from uavintercept.strategies.base import StrategyBase, StrategyKernel

LOITER = int(RoleCode.LOITER)
PURE_PURSUIT = int(RoleCode.PURE_PURSUIT)
ROLES = int(Assignment.ROLES)


@kernel
def fly_at_center(b, game, view, memory, options, scratch, heading):
    """Episode ``b``: theta* = atan2(O - x_a) for every attacker."""
    own = view.own
    for j in range(own.heading.shape[1]):
        heading[b, j] = bearing_to(
            own.pos[b, j, 0], own.pos[b, j, 1], game.center[0], game.center[1]
        )


@dataclass(frozen=True)
class DirectAttacker(StrategyBase):
    """Fly straight at the centre O of the protected area (SPEC 1.6, |T| = 0)."""

    team: ClassVar[str] = "attackers"

    @classmethod
    def from_scenario(cls, scenario: Scenario) -> DirectAttacker:
        """No parameters."""
        return cls()

    def kernel(self, game: GameParams) -> StrategyKernel:
        """:func:`fly_at_center`."""
        return StrategyKernel(fly_at_center)


class PursuitMemory(NamedTuple):
    """Pure pursuit's memory: ``station`` (B, N, 2) km and ``orbit_km`` (B, N) of the loiter
    pattern, the ``role`` (B, N) int8 executed and the ``target`` (B, N) int64 pursued (-1:
    none), and the AssignmentMemory of SPEC 11.3 (``matched`` (B,) int64; all three
    recorded)."""

    station: np.ndarray
    orbit_km: np.ndarray
    role: np.ndarray
    target: np.ndarray
    assign: AssignmentMemory

    @property
    def matched(self) -> np.ndarray:
        """(B, N) bool: the defender stops its attacker by the assignment's prediction (SPEC
        11.3; their sum is the matching's size with ``matching``; False with ``roles``)."""
        return self.assign.stops


class PursuitScratch(NamedTuple):
    """Pure pursuit's scratch: the assignment's."""

    assign: AssignScratch


@kernel
def pursue(b, game, view, memory, options, scratch, heading):
    """Episode ``b``: straight at the nearest tracked attacker, else the loiter pattern.

    (``options``: AssignOptions; ``scratch``: PursuitScratch.) :func:`pursue_assigned`
    plays ``defense.assignment`` other than ``roles`` (SPEC 11.3): two kernels, so that a
    driver compiles the assignment's solvers only where it plays them."""
    pursue_targets(b, game, view, memory, heading, False)


@kernel
def pursue_assigned(b, game, view, memory, options, scratch, heading):
    """Episode ``b``: straight at the attacker assigned to each defender (SPEC 11.3), else
    the loiter pattern."""
    assign_episode(
        b, view.time_s[b], view.own, view.tracked, view.target_pos, view.target_heading,
        game.defenders, game.attackers.speed, game.center, game.radius, game.dt,
        options, memory.assign, scratch.assign,
    )  # fmt: skip
    pursue_targets(b, game, view, memory, heading, True)


@njit(cache=True)
def _target(b: int, i: int, j: int, view, mine: bool) -> tuple[float, float]:
    """Attacker j's position as defender i knows it: its own picture's (``mine``) or the
    network's."""
    if mine:
        return view.own_target_pos[b, i, j, 0], view.own_target_pos[b, i, j, 1]
    return view.target_pos[b, j, 0], view.target_pos[b, j, 1]


@kernel
def pursue_targets(b, game, view, memory, heading, grouped) -> None:
    """Each defender at its attacker (``grouped``: the one assigned, else the nearest
    tracked), else on its loiter pattern."""
    own = view.own
    M = view.tracked.shape[1]
    mine = not view.pictures_shared[b]  # each on its own picture (limited links, SPEC 12.3)
    for i in range(own.heading.shape[1]):
        x, y = own.pos[b, i, 0], own.pos[b, i, 1]
        best, best_d = -1, np.inf
        if grouped:
            best = memory.assign.target[b, i]
            if mine and best >= 0 and not view.own_tracked[b, i, best]:
                best = -1
        else:
            for j in range(M):
                if view.own_tracked[b, i, j] if mine else view.tracked[b, j]:
                    tx, ty = _target(b, i, j, view, mine)
                    dx, dy = x - tx, y - ty
                    d = math.sqrt(dx * dx + dy * dy)
                    if d < best_d:
                        best, best_d = j, d
        memory.target[b, i] = best
        if best >= 0:
            tx, ty = _target(b, i, best, view, mine)
            heading[b, i] = math.atan2(ty - y, tx - x)
            memory.role[b, i] = PURE_PURSUIT
        else:
            sx, sy = memory.station[b, i, 0], memory.station[b, i, 1]
            dx, dy = sx - x, sy - y
            dist = max(math.sqrt(dx * dx + dy * dy), 1e-9)
            orbit = 0.5 * np.pi * min(1.0, memory.orbit_km[b, i] / dist)
            heading[b, i] = math.atan2(dy, dx) - orbit
            memory.role[b, i] = LOITER


@dataclass(frozen=True)
class PurePursuitDefenders(StrategyBase):
    """Loiter until the network tracks an attacker, then fly straight at the nearest one.

    Loiter pattern (before detection): defender i's station is the point ``loiter_offset_km``
    beyond the protected area's edge on the bearing from O to the defender's start,
    s_i = O + (R_E + offset) e(bearing_i). Its desired heading is
    atan2(s_i - x) - (pi/2) min(1, r_orbit / |s_i - x|), with r_orbit = max(5 km, 2 v/omega):
    straight at the station from afar, then a counter-clockwise orbit of radius ~r_orbit.

    Attributes:
        loiter_offset_km: station distance beyond the protected area's edge, km.
    """

    team: ClassVar[str] = "defenders"
    record: ClassVar[tuple[str, ...]] = ("role", "target", "matched")
    loiter_offset_km: float = 30.0
    options: DefenseOptions = DefenseOptions()

    @classmethod
    def from_scenario(cls, scenario: Scenario) -> PurePursuitDefenders:
        """Read ``defense.loiter_offset_km`` and the assignment of ``[defense]``."""
        d = scenario.defense
        return cls(loiter_offset_km=d.loiter_offset_km, options=d)

    def kernel(self, game: GameParams) -> StrategyKernel:
        """:func:`pursue` with the assignment's options."""
        method = int(self.options.assignment)
        return StrategyKernel(
            pursue if method == ROLES else pursue_assigned,
            AssignOptions.of(self.options, game.capture_radius),
            lambda game, batch: PursuitScratch(
                AssignScratch.empty(game.defenders.count, game.attackers.count, method)
            ),
        )

    def episode_columns(self, memory: PursuitMemory) -> dict[str, np.ndarray]:
        """With ``defense.assignment = "matching"``, the matching's columns (SPEC 11.5)."""
        return matching_columns(int(self.options.assignment), memory.assign)

    def init_memory(self, game: GameParams, start: GameState, rngs) -> PursuitMemory:
        """Stations (B, N, 2) from the start positions, and roles (B, N)."""
        pos = start.defenders.pos
        rel = pos - game.center
        out = arctan2(rel[..., 1], rel[..., 0])
        reach = game.radius + self.loiter_offset_km
        station = game.center + reach * np.stack([np.cos(out), np.sin(out)], axis=-1)
        lo, hi = game.region.min(axis=0), game.region.max(axis=0)
        station = np.ascontiguousarray(np.clip(station, lo, hi))
        turn_radius = game.defenders.speed * game.dt / game.defenders.turn_step
        orbit = np.maximum(5.0, 2.0 * np.nan_to_num(turn_radius, nan=0.0))
        role = np.full(pos.shape[:2], RoleCode.LOITER, dtype=np.int8)
        B, N = role.shape
        return PursuitMemory(
            station,
            np.broadcast_to(orbit, role.shape).copy(),
            role,
            np.full((B, N), -1, np.int64),
            AssignmentMemory.empty(B, N, start.attackers.active.shape[1]),
        )
