"""Voronoi defence after detection: roles (SPEC 2.6, 10.1) and their headings (2.3-2.5).

Inputs are the attackers' cells from ``kernels.cells.attacker_cells_batch`` (computed on the
defenders' tracks). Role assignment keeps its state (hunters, guards) in arrays the strategy
owns; every decision is recomputed each step from the state at time t. Who guards (the
guard rules, the hunter fixed at detection) is in :mod:`uavintercept.rules.defense.guards`.
"""

from __future__ import annotations

import math

import numpy as np
from numba import njit, prange

from uavintercept.jit import PRANGE_ONLY
from uavintercept.rules.defense.engagement import engaged_episode
from uavintercept.rules.defense.guards import distance as _dist
from uavintercept.rules.defense.guards import pick_guard, start_tracks
from uavintercept.rules.defense.sort import SORT_STACK, argsort_into
from uavintercept.rules.geom import farther_than
from uavintercept.rules.voronoi.cells import edge_normal
from uavintercept.rules.voronoi.polygon import clip_segment_to_disk

# behaviours (options.Role)
AR = 0
DR = 1
PIERSON = 2
PURE_PURSUIT = 3
# guard modes (options.GuardMode)
MODE_DR_OVERLAP = 0
MODE_DR_ONLY = 1
MODE_SWITCHING = 2
# recorded role codes (strategies.base.RoleCode)
CODE_SEARCH = 0
CODE_AR = 1
CODE_DR = 2
CODE_PURSUIT = 3
CODE_PURE_PURSUIT = 4
CODE_OVERLAP_AR = 6


@njit(cache=True)
def _aim(
    b,
    i,
    j,
    behaviour,
    mode,
    band_km,
    def_pos,
    tgt_pos,
    center,
    radius,
    critical,
    edge_mid,
    edge_len,
) -> tuple[float, float, int]:
    """Aim point of defender i against attacker j, and the role code actually executed."""
    if behaviour == PURE_PURSUIT:
        return tgt_pos[b, j, 0], tgt_pos[b, j, 1], CODE_PURE_PURSUIT
    if behaviour == DR:
        clearance = _dist(critical[b, j, 0], critical[b, j, 1], center[0], center[1]) - radius
        if mode == MODE_SWITCHING and clearance > band_km:
            behaviour = AR  # far from E: the guard reduces the area like the others
        elif mode == MODE_DR_ONLY or clearance >= 0.0:
            return critical[b, j, 0], critical[b, j, 1], CODE_DR  # SPEC 2.4: head for I*
        else:  # overlap mode: midpoint of B_g inside E (SPEC 2.4), else I*
            L = edge_len[b, j, i]
            if L > 0.0:
                nx, ny, nn = edge_normal(b, i, j, def_pos, tgt_pos)
                ux, uy = -0.5 * L * ny / nn, 0.5 * L * nx / nn
                mx, my = edge_mid[b, j, i, 0], edge_mid[b, j, i, 1]
                length, cx, cy = clip_segment_to_disk(
                    mx - ux, my - uy, mx + ux, my + uy, center[0], center[1], radius
                )
                if length > 0.0:
                    return cx, cy, CODE_OVERLAP_AR
            return critical[b, j, 0], critical[b, j, 1], CODE_DR
    code = CODE_AR if behaviour == AR else CODE_PURSUIT
    if edge_len[b, j, i] > 0.0:  # SPEC 2.3: neighbour -> midpoint of the shared edge
        return edge_mid[b, j, i, 0], edge_mid[b, j, i, 1], code
    return tgt_pos[b, j, 0], tgt_pos[b, j, 1], code  # not a neighbour: head at the attacker


@njit(cache=True, parallel=PRANGE_ONLY)
def defense_batch(
    def_pos: np.ndarray,
    def_heading: np.ndarray,
    def_active: np.ndarray,
    tgt_pos: np.ndarray,
    tracked: np.ndarray,
    first_detector: np.ndarray,
    edge_mid: np.ndarray,
    edge_len: np.ndarray,
    critical: np.ndarray,
    center: np.ndarray,
    radius: float,
    roles: np.ndarray,
    guard_rule: int,
    guard_mode: int,
    band_km: float,
    hysteresis_km: float,
    hunter_of: np.ndarray,
    guard_of: np.ndarray,
    started: np.ndarray,
    fixed_guard: np.ndarray,
    frozen: np.ndarray,
    prev_role: np.ndarray,
    prev_target: np.ndarray,
) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Roles and desired headings of engaged defenders (episodes with a tracked attacker).

    Args:
        def_pos, def_heading, def_active: (B, N, 2), (B, N), (B, N).
        tgt_pos, tracked, first_detector: the defenders' tracks, (B, M, 2), (B, M), (B, M).
        edge_mid, edge_len, critical: from ``attacker_cells_batch`` on the tracks:
            (B, M, N, 2), (B, M, N) (0: not a neighbour), (B, M, 2) (I*).
        center, radius: O (2,) and R_E, km.
        roles: (3,) int64 behaviours of the hunter, the guard and the others (AR, DR, ...).
        guard_rule, guard_mode: GUARD_* and MODE_* codes.
        band_km: the switching mode's guard band c_band, km.
        hysteresis_km: guard hysteresis, km.
        hunter_of, guard_of: (B, M) int64, in/out: each attacker's hunter and guard (-1).
        started: (B, M) bool, in/out: the attacker's hunter has been fixed.
        fixed_guard: (B, M) int64, in/out: the defender nearest O at detection.
        frozen: (B,) bool, episodes that ended before the previous step (``engagement_batch``):
            they get ``prev_role`` and ``prev_target`` (B, N), the previous step's output,
            and keep their heading. Their inputs no longer change (frozen state, no cells)
            and one step after its end an episode's decision is a fixed point (the guard
            rules are idempotent on frozen inputs), so this is what recomputing gives; the
            heading of an ended episode is not used.

    Returns:
        desired (B, N) headings (current heading where not engaged), role (B, N) int8 codes
        (CODE_SEARCH where not engaged), target (B, N) int64 attacker (-1).
    """
    B, N = def_heading.shape
    M = tracked.shape[1]
    desired = def_heading.copy()
    role = np.zeros((B, N), np.int8)
    target = np.full((B, N), -1, np.int64)
    behaviours = np.empty((B, N), np.int64)  # per-episode scratch, allocated once
    frees = np.empty((B, N), np.bool_)
    clearances = np.empty((B, M))
    orders = np.zeros((B, M), np.int64)
    stacks = np.empty((B, 2, SORT_STACK), np.int64)
    for pb in prange(B):
        b = np.int64(pb)  # (prange's index is uint64 in the gufunc: one helper signature)
        if frozen[b]:
            for i in range(N):
                role[b, i] = prev_role[b, i]
                target[b, i] = prev_target[b, i]
        else:
            defense_episode(
                b, def_pos, def_heading, def_active, tgt_pos, tracked, first_detector,
                edge_mid, edge_len, critical, center, radius, roles, guard_rule, guard_mode,
                band_km, hysteresis_km, hunter_of, guard_of, started, fixed_guard, desired,
                role, target, behaviours[b], frees[b], clearances[b], orders[b], stacks[b],
            )  # fmt: skip
    return desired, role, target


@njit(cache=True, _nrt=False, forceinline=True)
def defense_episode(
    b, def_pos, def_heading, def_active, tgt_pos, tracked, first_detector, edge_mid,
    edge_len, critical, center, radius, roles, guard_rule, guard_mode, band_km,
    hysteresis_km, hunter_of, guard_of, started, fixed_guard, desired, role, target,
    behaviour, free, clearance, order, sort_stack,
) -> None:  # fmt: skip
    """Row ``b`` of :func:`defense_batch` (an episode not frozen), written in place.

    ``desired[b]``, ``role[b]`` and ``target[b]`` are reset first (heading, CODE_SEARCH, -1).
    Scratch: ``behaviour`` (N,) int64, ``free`` (N,) bool, ``clearance`` (M,), ``order``
    (M,) int64, ``sort_stack`` (2, SORT_STACK) int64.
    """
    N = def_heading.shape[1]
    M = tracked.shape[1]
    for i in range(N):
        desired[b, i] = def_heading[b, i]
        role[b, i] = CODE_SEARCH
        target[b, i] = -1
    if not engaged_episode(b, tracked, False):
        return
    start_tracks(
        b, def_pos, def_active, tracked, first_detector, center, hunter_of, started, fixed_guard
    )
    for i in range(N):
        behaviour[i] = -1
        free[i] = def_active[b, i]
    for j in range(M):  # hunters: AR (by default) on their own attacker
        h = hunter_of[b, j]
        if tracked[b, j] and h >= 0 and def_active[b, h]:
            behaviour[h], target[b, h], free[h] = roles[0], j, False
    n_tracked = 0
    for j in range(M):
        n_tracked += tracked[b, j]
    for j in range(M):
        clearance[j] = np.inf
        if tracked[b, j]:  # (a single tracked attacker comes first whatever its distance)
            clearance[j] = (
                _dist(critical[b, j, 0], critical[b, j, 1], center[0], center[1])
                if n_tracked > 1
                else 0.0
            )
    argsort_into(clearance, order, sort_stack)
    for j in order:  # guards, most threatened attacker first
        if not tracked[b, j]:
            guard_of[b, j] = -1
            continue
        g = pick_guard(
            b,
            j,
            guard_rule,
            free,
            def_pos,
            tgt_pos,
            center,
            critical,
            edge_mid,
            edge_len,
            fixed_guard,
            guard_of,
            hysteresis_km,
        )
        guard_of[b, j] = g
        if g >= 0:
            behaviour[g], target[b, g], free[g] = roles[1], j, False
    for i in range(N):  # everyone else: the nearest neighbouring attacker, else nearest
        if not free[i]:
            continue
        best, best_nb, d_best, d_nb = -1, -1, np.inf, np.inf
        for j in range(M):
            if tracked[b, j]:  # (distances only choose between several tracked attackers)
                d = 0.0
                if n_tracked > 1:
                    d = _dist(
                        def_pos[b, i, 0], def_pos[b, i, 1], tgt_pos[b, j, 0], tgt_pos[b, j, 1]
                    )
                if d < d_best:
                    best, d_best = j, d
                if edge_len[b, j, i] > 0.0 and d < d_nb:
                    best_nb, d_nb = j, d
        use_nb = best_nb >= 0 and roles[2] != PURE_PURSUIT
        behaviour[i], target[b, i] = roles[2], best_nb if use_nb else best
    for i in range(N):
        j = target[b, i]
        if j < 0:
            continue
        ax, ay, code = _aim(
            b,
            i,
            j,
            behaviour[i],
            guard_mode,
            band_km,
            def_pos,
            tgt_pos,
            center,
            radius,
            critical,
            edge_mid,
            edge_len,
        )
        role[b, i] = code
        dx, dy = ax - def_pos[b, i, 0], ay - def_pos[b, i, 1]
        if farther_than(dx, dy, 1e-9):  # SPEC 2.7: at the aim point, hold the heading
            desired[b, i] = math.atan2(dy, dx)
