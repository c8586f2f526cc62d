"""Defenders that fly at the attacker's predicted intercept point, written twice.

Each defender takes the nearest tracked attacker, assumes it keeps its course (the track's
heading at the attacker's speed), and heads for the point where it would meet it flying
straight at its own speed: the smallest t > 0 with |r + v_a t| = v_d t, r the attacker's
position relative to the defender. With no such point it flies at the attacker. Before any
attacker is tracked it holds a station beyond the protected area, on the bearing of its start
(a counter-clockwise orbit, as the ``pure-pursuit`` baseline does).

``InterceptPointNumpy`` is the strategy in NumPy over the batch (the Python loop plays it);
``InterceptPointKernel`` is the same decision as a per-episode Numba kernel (the fused driver
plays it, the fast path). Both are checked with ``uavintercept.testing.check_strategy``, then
played on ``seed-montecarlo`` against ``vo-evasion`` beside the built-in ``voronoi-defense``.

Run:  python examples/intercept_point.py [--episodes 200]
"""

from __future__ import annotations

import argparse
import math
import time
from dataclasses import dataclass
from typing import ClassVar, NamedTuple

import numpy as np
from numba import njit

from uavintercept import (
    RoleCode,
    StrategyBase,
    StrategyKernel,
    kernel,
    load_scenario,
    register_strategy,
    simulate,
)
from uavintercept.testing import check_strategy

LOITER, PURSUE = int(RoleCode.LOITER), int(RoleCode.PURE_PURSUIT)


class InterceptMemory(NamedTuple):
    """Each defender's station (B, N, 2) km and orbit radius (B, N) km, and its role (B, N)."""

    station: np.ndarray
    orbit_km: np.ndarray
    role: np.ndarray


@dataclass(frozen=True)
class _InterceptBase(StrategyBase):
    """What both versions share: the parameters, the memory and its start."""

    team: ClassVar[str] = "defenders"
    record: ClassVar[tuple[str, ...]] = ("role",)
    station_offset_km: float = 30.0  # beyond the protected area's edge

    @classmethod
    def from_scenario(cls, scenario, station_offset_km: float = 30.0):
        """The strategy for ``scenario`` (``station_offset_km`` from strategy_options)."""
        return cls(station_offset_km=float(station_offset_km))

    def init_memory(self, game, start, rngs) -> InterceptMemory:
        """Stations on the bearing from O to each defender's start; orbits of two turn radii."""
        rel = start.defenders.pos - game.center
        out = np.arctan2(rel[..., 1], rel[..., 0])
        reach = game.radius + self.station_offset_km
        station = game.center + reach * np.stack([np.cos(out), np.sin(out)], axis=-1)
        station = np.clip(station, game.region.min(axis=0), game.region.max(axis=0))
        turn_radius = game.defenders.speed * game.dt / game.defenders.turn_step
        orbit = np.broadcast_to(np.maximum(5.0, 2.0 * turn_radius), rel.shape[:2]).copy()
        role = np.full(rel.shape[:2], LOITER, np.int8)
        return InterceptMemory(np.ascontiguousarray(station), orbit, role)


@dataclass(frozen=True)
class InterceptPointNumpy(_InterceptBase):
    """Intercept-point defenders, NumPy over the batch."""

    def act(self, game, view, memory):
        """Desired headings (B, N), rad."""
        pos = view.own.pos  # (B, N, 2)
        rel = view.target_pos[:, None, :, :] - pos[:, :, None, :]  # (B, N, M, 2)
        dist = np.sqrt(rel[..., 0] * rel[..., 0] + rel[..., 1] * rel[..., 1])
        dist = np.where(view.tracked[:, None, :], dist, np.inf)
        j = dist.argmin(axis=2)  # the nearest tracked attacker, (B, N)
        r = np.take_along_axis(rel, j[..., None, None], axis=2)[:, :, 0]
        th = np.take_along_axis(view.target_heading, j, axis=1)
        v_a = game.attackers.speed[j]
        vx, vy = v_a * np.cos(th), v_a * np.sin(th)
        t = _intercept_time(r[..., 0], r[..., 1], vx, vy, game.defenders.speed[None, :])
        t = np.where(np.isfinite(t), t, 0.0)  # no intercept point: at the attacker itself
        aim_x, aim_y = r[..., 0] + vx * t, r[..., 1] + vy * t
        chase = np.arctan2(aim_y, aim_x)
        sx, sy = memory.station[..., 0] - pos[..., 0], memory.station[..., 1] - pos[..., 1]
        d = np.maximum(np.sqrt(sx * sx + sy * sy), 1e-9)
        hold = np.arctan2(sy, sx) - 0.5 * np.pi * np.minimum(1.0, memory.orbit_km / d)
        tracked = np.broadcast_to(view.tracked.any(axis=1)[:, None], j.shape)
        role = np.where(tracked, PURSUE, LOITER).astype(np.int8)
        return np.where(tracked, chase, hold), memory._replace(role=role)


def _intercept_time(rx, ry, vx, vy, speed):
    """Smallest t > 0 with |r + v t| = speed t (inf: none), elementwise."""
    a = vx * vx + vy * vy - speed * speed
    b = 2.0 * (rx * vx + ry * vy)
    c = rx * rx + ry * ry
    with np.errstate(divide="ignore", invalid="ignore"):
        disc = b * b - 4.0 * a * c
        root = np.sqrt(np.maximum(disc, 0.0))
        t1, t2 = (-b - root) / (2.0 * a), (-b + root) / (2.0 * a)
        small = np.abs(a) < 1e-12
        linear = np.where(b < 0.0, -c / b, np.inf)
        t1 = np.where((t1 > 0.0) & (disc >= 0.0), t1, np.inf)
        t2 = np.where((t2 > 0.0) & (disc >= 0.0), t2, np.inf)
        return np.where(small, linear, np.minimum(t1, t2))


@kernel
def intercept_kernel(b, game, view, memory, options, scratch, heading):
    """Episode ``b`` of the same decision: heading[b, i] for each defender, rad."""
    own = view.own
    for i in range(own.heading.shape[1]):
        x, y = own.pos[b, i, 0], own.pos[b, i, 1]
        best, best_d = -1, np.inf
        for j in range(view.tracked.shape[1]):
            if view.tracked[b, j]:
                rx, ry = view.target_pos[b, j, 0] - x, view.target_pos[b, j, 1] - y
                d = math.sqrt(rx * rx + ry * ry)
                if d < best_d:
                    best, best_d = j, d
        if best < 0:  # nothing tracked: hold the station
            sx, sy = memory.station[b, i, 0] - x, memory.station[b, i, 1] - y
            d = max(math.sqrt(sx * sx + sy * sy), 1e-9)
            orbit = 0.5 * np.pi * min(1.0, memory.orbit_km[b, i] / d)
            heading[b, i] = math.atan2(sy, sx) - orbit
            memory.role[b, i] = LOITER
            continue
        rx, ry = view.target_pos[b, best, 0] - x, view.target_pos[b, best, 1] - y
        th, v_a = view.target_heading[b, best], game.attackers.speed[best]
        vx, vy = v_a * math.cos(th), v_a * math.sin(th)
        t = _intercept_time_1(rx, ry, vx, vy, game.defenders.speed[i])
        t = t if math.isfinite(t) else 0.0  # no intercept point: at the attacker itself
        heading[b, i] = math.atan2(ry + vy * t, rx + vx * t)
        memory.role[b, i] = PURSUE


@njit(cache=True)
def _intercept_time_1(rx, ry, vx, vy, speed):
    """Smallest t > 0 with |r + v t| = speed t (inf: none)."""
    a = vx * vx + vy * vy - speed * speed
    b = 2.0 * (rx * vx + ry * vy)
    c = rx * rx + ry * ry
    if abs(a) < 1e-12:
        return -c / b if b < 0.0 else np.inf
    disc = b * b - 4.0 * a * c
    if disc < 0.0:
        return np.inf
    root = math.sqrt(max(disc, 0.0))
    t1, t2 = (-b - root) / (2.0 * a), (-b + root) / (2.0 * a)
    t1 = t1 if t1 > 0.0 else np.inf
    t2 = t2 if t2 > 0.0 else np.inf
    return min(t1, t2)


@dataclass(frozen=True)
class InterceptPointKernel(_InterceptBase):
    """Intercept-point defenders as a per-episode kernel (no act: StrategyBase plays it)."""

    def kernel(self, game):
        """:func:`intercept_kernel`, with no options and no scratch."""
        return StrategyKernel(intercept_kernel)


def main(argv: list[str] | None = None) -> None:
    """Check both versions, then compare capture rates on seed-montecarlo."""
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--episodes", type=int, default=200)
    args = ap.parse_args(argv)
    for strategy in (InterceptPointNumpy(), InterceptPointKernel()):
        for line in check_strategy(strategy):
            print(f"{type(strategy).__name__}: ok: {line}")
    register_strategy("intercept-point", InterceptPointKernel)
    scenario = load_scenario("seed-montecarlo")
    print(f"\n{args.episodes} episodes of seed-montecarlo against vo-evasion:")
    print(f"{'defenders':24s} {'captured':>9s} {'breached':>9s} {'wall s':>7s}")
    for label, defenders in (
        ("voronoi-defense", "voronoi-defense"),
        ("intercept point, NumPy", InterceptPointNumpy()),
        ("intercept point, kernel", "intercept-point"),
    ):
        started = time.perf_counter()
        res = simulate(scenario, episodes=args.episodes, defenders=defenders, record=0)
        wall = time.perf_counter() - started
        share = res.episodes.outcome.value_counts(normalize=True)
        print(
            f"{label:24s} {share.get('captured', 0.0):9.1%} {share.get('breached', 0.0):9.1%}"
            f" {wall:7.2f}"
        )


if __name__ == "__main__":
    main()
