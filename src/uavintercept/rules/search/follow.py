"""Waypoint follower for the parallel (boustrophedon) search (SPEC 4.4), batched.

Each defender flies its own waypoint list; after the last waypoint it flies the pattern in
reverse, and so on (ping-pong). theta* = atan2(wp - x). A waypoint is reached when it is
closer than ``switch_km`` (SPEC 4.4: 1.5 v dt), or when it has fallen behind the defender
while closer than ``pass_km`` (one turn diameter): without that second rule a turn-limited
defender that misses a waypoint by more than ``switch_km`` would orbit it for ever.
"""

from __future__ import annotations

import math

import numpy as np
from numba import njit, prange

from uavintercept.jit import PRANGE_ONLY
from uavintercept.rules.geom import farther_than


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


@njit(cache=True, parallel=PRANGE_ONLY)
def search_batch(
    pos: np.ndarray,
    heading: np.ndarray,
    active: np.ndarray,
    waypoints: np.ndarray,
    counts: np.ndarray,
    switch_km: np.ndarray,
    pass_km: np.ndarray,
    searching: np.ndarray,
    resume: np.ndarray,
    index: np.ndarray,
    direction: np.ndarray,
) -> np.ndarray:
    """Desired headings of searching defenders; waypoint indices updated in place.

    Args:
        pos: (B, N, 2) positions, km.
        heading: (B, N) headings, rad.
        active: (B, N) bool.
        waypoints: (N, W, 2) each defender's waypoints (padded), km.
        counts: (N,) number of waypoints of each defender.
        switch_km: (N,) reach radius, km.
        pass_km: (N,) radius within which a waypoint behind counts as passed, km.
        searching: (B,) bool, episodes whose defenders search this step.
        resume: (B,) bool, episodes returning to search: restart at the nearest waypoint.
        index: (B, N) int64, in/out: current waypoint.
        direction: (B, N) int64, in/out: +1 forward, -1 reverse.

    Returns:
        (B, N) desired headings (the current heading where not searching).
    """
    B, N = heading.shape
    desired = heading.copy()
    for pb in prange(B):
        b = np.int64(pb)  # (prange's index is uint64 in the gufunc: one helper signature)
        if searching[b]:
            search_episode(
                b, pos, heading, active, waypoints, counts, switch_km, pass_km, resume[b],
                index, direction, desired,
            )  # fmt: skip
    return desired


@njit(cache=True, _nrt=False, forceinline=True)
def search_episode(
    b: int,
    pos: np.ndarray,
    heading: np.ndarray,
    active: np.ndarray,
    waypoints: np.ndarray,
    counts: np.ndarray,
    switch_km: np.ndarray,
    pass_km: np.ndarray,
    resume: bool,
    index: np.ndarray,
    direction: np.ndarray,
    desired: np.ndarray,
) -> None:
    """Episode ``b`` of :func:`search_batch` (searching): ``desired[b]`` written in place.

    Entries of inactive defenders are left as they are.
    """
    for i in range(heading.shape[1]):
        if not active[b, i]:
            continue
        x = pos[b, i, 0]
        y = pos[b, i, 1]
        n_wp = counts[i]
        if resume:
            index[b, i] = _nearest(x, y, waypoints[i], n_wp)
        reach = max(switch_km[i], pass_km[i])
        for _ in range(n_wp):
            dx = waypoints[i, index[b, i], 0] - x
            dy = waypoints[i, index[b, i], 1] - y
            if farther_than(dx, dy, reach):
                break  # (then neither rule below holds: the hypot is not needed)
            dist = math.hypot(dx, dy)
            advance = dist < switch_km[i]
            if not advance and dist < pass_km[i]:  # passed behind: the waypoint is astern
                advance = dx * math.cos(heading[b, i]) + dy * math.sin(heading[b, i]) < 0.0
            if not advance:
                break
            index[b, i], direction[b, i] = _advance(index[b, i], direction[b, i], n_wp)
        wx = waypoints[i, index[b, i], 0]
        wy = waypoints[i, index[b, i], 1]
        desired[b, i] = math.atan2(wy - y, wx - x) if (wx != x or wy != y) else heading[b, i]
