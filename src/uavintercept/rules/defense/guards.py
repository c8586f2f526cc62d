"""Who guards and who hunts (SPEC 2.6, 2(c)-3, 10.1): the guard rules and the hunter fixed
at detection, for the Voronoi defence of :mod:`uavintercept.rules.defense.roles`.
"""

from __future__ import annotations

import math

import numpy as np

from uavintercept.compile.jit import njit
from uavintercept.config.options import GuardRule
from uavintercept.rules.voronoi.cells import edge_normal


@njit(cache=True)
def distance(ax: float, ay: float, bx: float, by: float) -> float:
    """|a - b|, km."""
    return math.hypot(ax - bx, ay - by)


@njit(cache=True)
def _face_distance(b, i, j, def_pos, tgt_pos, edge_mid, edge_len, qx, qy) -> float:
    """Distance from (qx, qy) to defender i's shared edge with attacker j (inf: none)."""
    L = edge_len[b, j, i]
    if L <= 0.0:
        return np.inf
    nx, ny, nn = edge_normal(b, i, j, def_pos, tgt_pos)
    ux, uy = -ny / nn, nx / nn  # the bisector's direction
    s = (qx - edge_mid[b, j, i, 0]) * ux + (qy - edge_mid[b, j, i, 1]) * uy
    s = min(0.5 * L, max(-0.5 * L, s))
    return distance(qx, qy, edge_mid[b, j, i, 0] + s * ux, edge_mid[b, j, i, 1] + s * uy)


@njit(cache=True)
def pick_guard(
    b,
    j,
    rule,
    free,
    def_pos,
    tgt_pos,
    center,
    critical,
    edge_mid,
    edge_len,
    fixed,
    previous,
    hysteresis,
) -> int:
    """The guard of attacker j among the free defenders (SPEC 2.6, 2(c)-3), or -1."""
    N = free.shape[0]
    if rule == GuardRule.NEAREST_CENTER_AT_DETECTION:
        g = fixed[b, j]
        return g if g >= 0 and free[g] else -1
    qx, qy = critical[b, j, 0], critical[b, j, 1]
    if rule == GuardRule.NEAREST_CENTER:
        qx, qy = center[0], center[1]
    if rule == GuardRule.CRITICAL_FACE_OWNER:
        best, best_d = -1, np.inf
        for i in range(N):
            if free[i]:
                d = _face_distance(b, i, j, def_pos, tgt_pos, edge_mid, edge_len, qx, qy)
                if d < best_d:
                    best, best_d = i, d
        if best >= 0 and best_d < 1e-6:
            return best  # the owner of the face of V_j that holds I*
    g = previous[b, j]
    best, best_d, g_d = -1, np.inf, np.inf
    for i in range(N):
        if free[i]:
            d = distance(def_pos[b, i, 0], def_pos[b, i, 1], qx, qy)
            if i == g:
                g_d = d
            if d < best_d:
                best, best_d = i, d
    keep = g >= 0 and free[g] and rule != GuardRule.CRITICAL_FACE_OWNER
    # hysteresis: keep the previous guard unless another is closer by more than the margin
    if keep and g_d <= best_d + hysteresis:
        return g
    return best


@njit(cache=True)
def start_tracks(
    b, def_pos, def_active, tracked, first_detector, center, hunter_of, started, fixed_guard
) -> None:
    """First step an attacker is tracked: fix its hunter and the 'at detection' guard."""
    N = def_pos.shape[1]
    M = tracked.shape[1]
    for j in range(M):
        if not tracked[b, j] or started[b, j]:
            continue
        started[b, j] = True
        h = first_detector[b, j]
        for k in range(M):  # a defender hunts at most one attacker (SPEC 10.1)
            if k != j and hunter_of[b, k] == h:
                h = -1
        hunter_of[b, j] = h
        best, best_d = -1, np.inf
        for i in range(N):
            if def_active[b, i] and i != hunter_of[b, j]:
                d = distance(def_pos[b, i, 0], def_pos[b, i, 1], center[0], center[1])
                if d < best_d:
                    best, best_d = i, d
        fixed_guard[b, j] = best
