"""Strategies written with NumPy over the batch (no kernel): the batch path's test cases and
an oracle of the built-in kernels they equal (pure pursuit, the centroid-free direct).

Their bearings come from the C library's ``atan2``, as the kernels' and the built-ins'
memories do (``uavintercept.libm``), written here with ``np.frompyfunc`` of its own: on a
CPU with AVX-512 NumPy's ``arctan2`` differs from it in the last bit, and over hundreds of
steps an episode then ends a few hundredths of a second apart (seen on an AMD EPYC with
AVX-512: 890.347 s against 890.387 s).
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import ClassVar, NamedTuple

import numpy as np

from uavintercept import RoleCode, StrategyBase


class PursuitMemory(NamedTuple):
    """Stations (B, N, 2) km and orbit radii (B, N) km of the loiter pattern; roles (B, N)."""

    station: np.ndarray
    orbit_km: np.ndarray
    role: np.ndarray


atan2 = np.frompyfunc(math.atan2, 2, 1)  # element by element, the C library's


def bearing(from_xy, to_xy):
    delta = np.asarray(to_xy) - from_xy
    return atan2(delta[..., 1], delta[..., 0]).astype(np.float64)


@dataclass(frozen=True)
class NumpyPurePursuit(StrategyBase):
    """Pure pursuit of the nearest tracked attacker, else a loiter orbit (the built-in
    ``pure-pursuit``, in NumPy)."""

    team: ClassVar[str] = "defenders"
    record: ClassVar[tuple[str, ...]] = ("role",)
    loiter_offset_km: float = 30.0

    @classmethod
    def from_scenario(cls, scenario):
        return cls(loiter_offset_km=scenario.defense.loiter_offset_km)

    def init_memory(self, game, start, rngs):
        pos = start.defenders.pos
        out = bearing(game.center, pos)
        reach = game.radius + self.loiter_offset_km
        station = game.center + reach * np.stack([np.cos(out), np.sin(out)], axis=-1)
        station = np.clip(station, game.region.min(axis=0), game.region.max(axis=0))
        turn_radius = game.defenders.speed * game.dt / game.defenders.turn_step
        orbit = np.maximum(5.0, 2.0 * np.nan_to_num(turn_radius, nan=0.0))
        role = np.full(pos.shape[:2], RoleCode.LOITER, dtype=np.int8)
        return PursuitMemory(station, np.broadcast_to(orbit, role.shape).copy(), role)

    def act(self, game, view, memory):
        pos = view.own.pos
        dist = np.linalg.norm(pos[:, :, None, :] - view.target_pos[:, None, :, :], axis=-1)
        dist = np.where(view.tracked[:, None, :], dist, np.inf)
        target, has_target = dist.argmin(axis=2), view.tracked.any(axis=1)
        aim = np.take_along_axis(view.target_pos, target[..., None], axis=1)
        pursue = bearing(pos, aim)
        to_station = np.maximum(np.linalg.norm(memory.station - pos, axis=-1), 1e-9)
        loiter = bearing(pos, memory.station) - 0.5 * np.pi * np.minimum(
            1.0, memory.orbit_km / to_station
        )
        chase = np.broadcast_to(has_target[:, None], pos.shape[:2])
        role = np.where(chase, RoleCode.PURE_PURSUIT, RoleCode.LOITER).astype(np.int8)
        return np.where(chase, pursue, loiter), memory._replace(role=role)


@dataclass(frozen=True)
class NumpyDirect(StrategyBase):
    """Straight at the centre of the protected area (the built-in ``direct``, in NumPy)."""

    team: ClassVar[str] = "attackers"

    @classmethod
    def from_scenario(cls, scenario):
        return cls()

    def act(self, game, view, memory):
        return bearing(view.own.pos, game.center), memory
