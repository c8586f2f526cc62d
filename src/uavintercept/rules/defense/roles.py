"""Voronoi defence after detection: roles (SPEC 2.6, 10.1) and their headings (2.3-2.5).

Inputs are the attackers' cells from ``rules.voronoi.cells`` (computed on the defenders'
tracks). Role assignment keeps its state (hunters, guards) in arrays the strategy
owns; every decision is recomputed each step from the state at time t. Who guards (the
guard rules, the hunter fixed at detection) is in :mod:`uavintercept.rules.defense.guards`.
"""

from __future__ import annotations

import math
from typing import NamedTuple

import numpy as np

from uavintercept.compile.jit import kernel, njit
from uavintercept.config.options import GuardMode, RoleCode
from uavintercept.rules.defense.engagement import engaged_episode
from uavintercept.rules.defense.guards import distance as _dist
from uavintercept.rules.defense.guards import pick_guard, start_tracks
from uavintercept.rules.defense.sort import SORT_STACK, argsort_into
from uavintercept.rules.primitives import farther_than
from uavintercept.rules.voronoi.cells import Cells, edge_normal
from uavintercept.rules.voronoi.polygon import clip_segment_to_disk
from uavintercept.state import DefenderView

# the RoleCode values the kernels assign (plain ints: a variable keeps one Numba type)
SEARCH = int(RoleCode.SEARCH)
AR = int(RoleCode.AREA_REDUCTION)
DR = int(RoleCode.DISTANCE_REDUCTION)
PURSUIT = int(RoleCode.PURSUIT)
PURE_PURSUIT = int(RoleCode.PURE_PURSUIT)
OVERLAP_AR = int(RoleCode.OVERLAP_AREA_REDUCTION)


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
        return tgt_pos[b, j, 0], tgt_pos[b, j, 1], PURE_PURSUIT
    if behaviour == DR:
        clearance = _dist(critical[b, j, 0], critical[b, j, 1], center[0], center[1]) - radius
        if mode == GuardMode.SWITCHING and clearance > band_km:
            behaviour = AR  # far from E: the guard reduces the area like the others
        elif mode == GuardMode.DR_ONLY or clearance >= 0.0:
            return critical[b, j, 0], critical[b, j, 1], DR  # SPEC 2.4: head for I*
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
                    return cx, cy, OVERLAP_AR
            return critical[b, j, 0], critical[b, j, 1], DR
    code = AR if behaviour == AR else PURSUIT
    if edge_len[b, j, i] > 0.0:  # SPEC 2.3: neighbour -> midpoint of the shared edge
        return edge_mid[b, j, i, 0], edge_mid[b, j, i, 1], code
    return tgt_pos[b, j, 0], tgt_pos[b, j, 1], code  # not a neighbour: head at the attacker


class RoleOptions(NamedTuple):
    """The role map and the guard's settings (SPEC 2.6), as the kernels take them.

    Attributes:
        roles: (3,) int64 ``RoleCode`` behaviours of the hunter, the guard and the others.
        guard_rule: ``GuardRule`` code; guard_mode: ``GuardMode`` code.
        band_km: the switching mode's guard band c_band, km.
        hysteresis_km: guard hysteresis, km.
    """

    roles: np.ndarray
    guard_rule: int
    guard_mode: int
    band_km: float
    hysteresis_km: float


class RoleBook(NamedTuple):
    """Who hunts and who guards each attacker, (B, M) each, kept across steps.

    Attributes:
        hunter_of, guard_of: int64 each attacker's hunter and guard (-1: none).
        started: bool, the attacker's hunter has been fixed (its first tracked step).
        fixed_guard: int64 the defender nearest O when the attacker was first tracked.
    """

    hunter_of: np.ndarray
    guard_of: np.ndarray
    started: np.ndarray
    fixed_guard: np.ndarray

    @classmethod
    def empty(cls, B: int, M: int) -> RoleBook:
        """No attacker tracked yet."""
        none = np.full((B, M), -1, np.int64)
        return cls(none, none.copy(), np.zeros((B, M), np.bool_), none.copy())


class RoleScratch(NamedTuple):
    """Scratch of :func:`defense_episode`: ``behaviour`` (N,) int64, ``free`` (N,) bool,
    ``clearance`` (M,), ``order`` (M,) int64, ``sort_stack`` (2, SORT_STACK) int64."""

    behaviour: np.ndarray
    free: np.ndarray
    clearance: np.ndarray
    order: np.ndarray
    sort_stack: np.ndarray

    @classmethod
    def empty(cls, N: int, M: int) -> RoleScratch:
        """Scratch for N defenders and M attackers."""
        return cls(
            np.empty(N, np.int64),
            np.empty(N, np.bool_),
            np.empty(M),
            np.zeros(M, np.int64),
            np.empty((2, SORT_STACK), np.int64),
        )


@kernel
def defense_episode(
    b: int,
    view: DefenderView,
    cells: Cells,
    center: np.ndarray,
    radius: float,
    opt: RoleOptions,
    book: RoleBook,
    scratch: RoleScratch,
    desired: np.ndarray,
    role: np.ndarray,
    target: np.ndarray,
    grouped: bool,
    assigned: np.ndarray,
    rank: np.ndarray,
) -> None:
    """Roles and desired headings of episode ``b``'s defenders after detection (SPEC 2.6).

    With ``grouped`` (an assignment method of SPEC 11.3 other than ``roles``, and several
    attackers), the defenders ``assigned`` to attacker j play its roles by their ``rank``:
    the first the hunter law, the second the guard law, the others the others' law, each
    on j's cell V_j; otherwise the roles of SPEC 2.6 and 10.1.

    Args:
        b: the episode's row.
        view: the defenders' view (their own state and their tracks of the attackers).
        cells: the attackers' cells on the tracks (``rules.voronoi.cells.cells_episode``).
        center, radius: O (2,) and R_E, km.
        opt: RoleOptions.
        book: RoleBook, in/out.
        scratch: RoleScratch.
        desired: (B, N) desired headings, rad, out (the current heading where no attacker
            is tracked, or at the aim point).
        role: (B, N) int8 ``RoleCode`` executed, out (SEARCH where not engaged).
        target: (B, N) int64 attacker each defender acts on, out (-1).
        grouped: play the assignment (above); assigned, rank: (B, N) int64 each defender's
            attacker (-1: none) and its place among that attacker's defenders
            (``rules.assignment.assign.AssignmentMemory``).
    """
    def_pos, def_heading, def_active = view.own
    tgt_pos, tracked, first_detector = view.target_pos, view.tracked, view.first_detector
    edge_mid, edge_len, critical = cells.edge_mid, cells.edge_len, cells.critical
    roles, guard_rule, guard_mode, band_km, hysteresis_km = opt
    hunter_of, guard_of, started, fixed_guard = book
    behaviour, free, clearance, order, sort_stack = scratch
    N = def_heading.shape[1]
    M = tracked.shape[1]
    for i in range(N):
        desired[b, i] = def_heading[b, i]
        role[b, i] = SEARCH
        target[b, i] = -1
    if not engaged_episode(b, tracked):
        return
    start_tracks(
        b, def_pos, def_active, tracked, first_detector, center, hunter_of, started, fixed_guard
    )
    if grouped:
        for i in range(N):
            j = assigned[b, i]
            if def_active[b, i] and j >= 0 and tracked[b, j]:
                k = min(rank[b, i], 2)
                behaviour[i], target[b, i] = roles[k], j
        _aim_all(b, behaviour, target, guard_mode, band_km, def_pos, tgt_pos, center, radius,
                 critical, edge_mid, edge_len, role, desired)  # fmt: skip
        return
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
    _aim_all(b, behaviour, target, guard_mode, band_km, def_pos, tgt_pos, center, radius,
             critical, edge_mid, edge_len, role, desired)  # fmt: skip


@njit(cache=True)
def _aim_all(b, behaviour, target, guard_mode, band_km, def_pos, tgt_pos, center, radius,
             critical, edge_mid, edge_len, role, desired) -> None:  # fmt: skip
    """Every defender with a target: its aim point by its behaviour, its role code executed
    and its desired heading."""
    for i in range(target.shape[1]):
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
