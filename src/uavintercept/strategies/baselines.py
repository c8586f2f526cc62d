"""Baseline strategies: a straight-line attacker and pure-pursuit defenders."""

from __future__ import annotations

from dataclasses import dataclass
from typing import ClassVar

import numpy as np

from uavintercept.config.params import GameParams
from uavintercept.config.scenario import Scenario
from uavintercept.game.state import GameState
from uavintercept.rules.geom import bearing_to_batch
from uavintercept.rules.sensing.views import AttackerView, DefenderView
from uavintercept.strategies.base import Memory, RoleCode, StrategyBase, bearing, nearest_tracked


@dataclass(frozen=True)
class DirectAttacker(StrategyBase):
    """Fly straight at the centre O of the protected area (SPEC 1.6, |T| = 0)."""

    team: ClassVar[str] = "attackers"

    @classmethod
    def from_scenario(cls, scenario: Scenario) -> DirectAttacker:
        """No parameters."""
        return cls()

    def act(self, params: GameParams, view: AttackerView, memory: Memory):
        """theta* = atan2(O - x_a) for every attacker."""
        return bearing_to_batch(view.own.pos, params.center), memory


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
    record: ClassVar[tuple[str, ...]] = ("role",)
    loiter_offset_km: float = 30.0

    @classmethod
    def from_scenario(cls, scenario: Scenario) -> PurePursuitDefenders:
        """Read ``defense.loiter_offset_km``."""
        return cls(loiter_offset_km=scenario.defense.loiter_offset_km)

    def init_memory(self, params: GameParams, state: GameState, rngs) -> Memory:
        """Stations (B, N, 2) from the start positions, and roles (B, N)."""
        start = state.defenders.pos
        out = bearing(params.center, start)
        reach = params.radius + self.loiter_offset_km
        station = params.center + reach * np.stack([np.cos(out), np.sin(out)], axis=-1)
        station = np.stack(
            [
                np.clip(station[..., k], params.region[:, k].min(), params.region[:, k].max())
                for k in range(2)
            ],
            axis=-1,
        )
        turn_radius = params.defenders.speed * params.dt / params.defenders.turn_step
        orbit = np.maximum(5.0, 2.0 * np.nan_to_num(turn_radius, nan=0.0))
        role = np.full(start.shape[:2], RoleCode.LOITER, dtype=np.int8)
        return {
            "station": station,
            "orbit_km": np.broadcast_to(orbit, role.shape).copy(),
            "role": role,
        }

    def act(self, params: GameParams, view: DefenderView, memory: Memory):
        """Pure pursuit of the nearest tracked attacker, else the loiter pattern."""
        pos = view.own.pos
        target, has_target = nearest_tracked(pos, view.target_pos, view.tracked)
        aim = np.take_along_axis(view.target_pos, target[..., None], axis=1)
        pursue = bearing(pos, aim)
        to_station = memory["station"] - pos
        dist = np.maximum(np.linalg.norm(to_station, axis=-1), 1e-9)
        loiter = bearing(pos, memory["station"]) - 0.5 * np.pi * np.minimum(
            1.0, memory["orbit_km"] / dist
        )
        chase = np.broadcast_to(has_target[:, None], pos.shape[:2])
        memory["role"] = np.where(chase, RoleCode.PURE_PURSUIT, RoleCode.LOITER).astype(np.int8)
        return np.where(chase, pursue, loiter), memory
