"""Waypoint follower for the parallel (boustrophedon) search (SPEC 4.4), one episode at a time.

Each defender flies its own waypoint list; after the last waypoint it flies the pattern in
reverse, and so on (ping-pong). theta* = atan2(wp - x). A waypoint is reached when it is
closer than ``switch_km`` (SPEC 4.4: 1.5 v dt), or when it has fallen behind the defender
while closer than ``pass_km`` (one turn diameter): without that second rule a turn-limited
defender that misses a waypoint by more than ``switch_km`` would orbit it for ever.
"""

from __future__ import annotations

import math
from typing import NamedTuple

import numpy as np

from uavintercept.compile.jit import kernel, njit
from uavintercept.rules.primitives import farther_than
from uavintercept.state import TeamState


@njit(cache=True)
def _advance(index: int, direction: int, count: int) -> tuple[int, int]:
    """Next waypoint of a ping-pong walk over ``count`` waypoints."""
    if count == 1:
        return 0, direction
    nxt = index + direction
    if nxt < 0 or nxt >= count:
        direction = -direction
        nxt = index + direction
    return nxt, direction


@njit(cache=True)
def _nearest(x: float, y: float, wp: np.ndarray, count: int) -> int:
    best = np.inf
    k_best = 0
    for k in range(count):
        d = (wp[k, 0] - x) ** 2 + (wp[k, 1] - y) ** 2
        if d < best:
            best = d
            k_best = k
    return k_best


class Waypoints(NamedTuple):
    """Each defender's search waypoints, as the follower takes them.

    Attributes:
        waypoints: (N, W, 2) each defender's waypoints in flying order (padded), km.
        counts: (N,) int64 number of waypoints of each defender.
        switch_km: (N,) reach radius, km (SPEC 4.4: 1.5 v dt).
        pass_km: (N,) radius within which a waypoint behind the defender counts as
            passed, km.
    """

    waypoints: np.ndarray
    counts: np.ndarray
    switch_km: np.ndarray
    pass_km: np.ndarray


class SearchProgress(NamedTuple):
    """Where each defender is in its pattern: ``index`` (B, N) int64, the current waypoint,
    and ``direction`` (B, N) int64, +1 forward, -1 reverse."""

    index: np.ndarray
    direction: np.ndarray


@kernel
def search_episode(
    b: int,
    own: TeamState,
    plan: Waypoints,
    resume: bool,
    progress: SearchProgress,
    desired: np.ndarray,
) -> None:
    """Episode ``b``'s searching defenders: desired headings theta* = atan2(wp - x) written
    into ``desired[b]`` (B, N) rad, waypoint progress updated in place.

    Args:
        b: the episode's row.
        own: the defenders' TeamState; entries of inactive defenders are left as they are.
        plan: the Waypoints.
        resume: the episode returns to searching (a lost track): each defender restarts at
            its nearest waypoint.
        progress: SearchProgress, in/out.
        desired: (B, N) float64, out.
    """
    index, direction = progress.index, progress.direction
    for i in range(own.heading.shape[1]):
        if not own.active[b, i]:
            continue
        x = own.pos[b, i, 0]
        y = own.pos[b, i, 1]
        n_wp = plan.counts[i]
        wp = plan.waypoints
        if resume:
            index[b, i] = _nearest(x, y, wp[i], n_wp)
        reach = max(plan.switch_km[i], plan.pass_km[i])
        for _ in range(n_wp):
            dx = wp[i, index[b, i], 0] - x
            dy = wp[i, index[b, i], 1] - y
            if farther_than(dx, dy, reach):
                break  # (then neither rule below holds: the hypot is not needed)
            dist = math.hypot(dx, dy)
            advance = dist < plan.switch_km[i]
            if not advance and dist < plan.pass_km[i]:  # passed behind: the waypoint is astern
                h = own.heading[b, i]
                advance = dx * math.cos(h) + dy * math.sin(h) < 0.0
            if not advance:
                break
            index[b, i], direction[b, i] = _advance(index[b, i], direction[b, i], n_wp)
        wx = wp[i, index[b, i], 0]
        wy = wp[i, index[b, i], 1]
        desired[b, i] = math.atan2(wy - y, wx - x) if (wx != x or wy != y) else own.heading[b, i]
