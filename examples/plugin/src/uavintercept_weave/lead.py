"""Defenders that lead their target (the example plug-in's defender strategy).

Before any attacker is tracked, each defender holds a station ``station_offset_km`` beyond
the protected area on the bearing of its start (a counter-clockwise orbit of two turn
radii, as the ``pure-pursuit`` baseline does). Then it takes the nearest tracked attacker
and flies at the point that attacker would reach, on its tracked course, in the time the
defender needs to cover the distance between them (at most ``lead_s``). Written as a
per-episode kernel, so any pairing with a kernel strategy runs in the fused driver.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import ClassVar, NamedTuple

import numpy as np

from uavintercept import StrategyBase, StrategyKernel, kernel


class LeadMemory(NamedTuple):
    """Each defender's station (B, N, 2) km and the radius of its orbit there (B, N) km."""

    station: np.ndarray
    orbit_km: np.ndarray


class LeadOptions(NamedTuple):
    """The longest lead, s."""

    lead_s: float


@kernel
def lead(b, game, view, memory, options, scratch, heading):
    """Episode ``b``: every defender's heading, rad."""
    own = view.own
    for i in range(own.heading.shape[1]):
        x, y = own.pos[b, i, 0], own.pos[b, i, 1]
        best, best_d = -1, math.inf
        for j in range(view.tracked.shape[1]):
            if view.tracked[b, j]:
                d = math.hypot(view.target_pos[b, j, 0] - x, view.target_pos[b, j, 1] - y)
                if d < best_d:
                    best, best_d = j, d
        if best < 0:  # nothing tracked: orbit the station
            sx, sy = memory.station[b, i, 0] - x, memory.station[b, i, 1] - y
            d = max(math.hypot(sx, sy), 1e-9)
            heading[b, i] = math.atan2(sy, sx) - 0.5 * math.pi * min(1.0, memory.orbit_km[b, i] / d)
            continue
        t = min(best_d / game.defenders.speed[i], options.lead_s)
        th, v = view.target_heading[b, best], game.attackers.speed[best]
        aim_x = view.target_pos[b, best, 0] + v * t * math.cos(th)
        aim_y = view.target_pos[b, best, 1] + v * t * math.sin(th)
        heading[b, i] = math.atan2(aim_y - y, aim_x - x)


@dataclass(frozen=True)
class LeadPursuit(StrategyBase):
    """Hold a station beyond O; then fly where the nearest tracked attacker will be."""

    team: ClassVar[str] = "defenders"
    lead_s: float = 120.0
    station_offset_km: float = 30.0

    @classmethod
    def from_scenario(cls, scenario, lead_s: float = 120.0, station_offset_km: float = 30.0):
        """The strategy (``lead_s`` and ``station_offset_km`` from ``strategy_options``)."""
        if not (lead_s >= 0.0 and station_offset_km >= 0.0):
            raise ValueError(
                "lead-pursuit: lead_s and station_offset_km must be >= 0 (got "
                f"{lead_s}, {station_offset_km})"
            )
        return cls(lead_s=float(lead_s), station_offset_km=float(station_offset_km))

    def init_memory(self, game, start, rngs) -> LeadMemory:
        """Stations on the bearing from O to each defender's start; orbits of two turn radii."""
        rel = start.defenders.pos - game.center
        out = np.arctan2(rel[..., 1], rel[..., 0])
        reach = game.radius + self.station_offset_km
        station = game.center + reach * np.stack([np.cos(out), np.sin(out)], axis=-1)
        station = np.clip(station, game.region.min(axis=0), game.region.max(axis=0))
        turn_radius = game.defenders.speed * game.dt / game.defenders.turn_step
        orbit = np.broadcast_to(np.maximum(5.0, 2.0 * turn_radius), rel.shape[:2]).copy()
        return LeadMemory(np.ascontiguousarray(station), orbit)

    def kernel(self, game):
        """:func:`lead` with its constant."""
        return StrategyKernel(lead, LeadOptions(self.lead_s))
