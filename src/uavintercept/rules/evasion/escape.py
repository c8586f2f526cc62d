"""Escape-side helpers of the velocity-obstacle decision (Numba, ``cache=True``).

Given the threat set of SPEC 1.6: the union of the threatened arcs, the side choice (minimal
|Delta|, ties of 1(c)-9, H2 of 1(c)-6), and the safe-from-every-known-defender search of
``avoid_all_known`` (1(c)-13); the sampled fallback of 1(c)-4 / 1.8 is in
:mod:`uavintercept.rules.evasion.fallback`. The set is T (``only < 0``) or the single defender
``only``. Units: km, km/s, rad.
"""

from __future__ import annotations

import math

import numpy as np

from uavintercept.compile.jit import njit
from uavintercept.rules.evasion.tangents import candidate_heading, one_sided_extents
from uavintercept.rules.evasion.vo_geometry import (
    EPS_D_KM,
    N_CANDIDATE_SLOTS,
    T_DIST,
    T_HEADING,
    T_PHI,
    T_RHO,
    clearance_below,
    gamma_of,
)
from uavintercept.rules.primitives import TWO_PI, cos_sin, wrap_angle

TIE_TOL_RAD = 1e-12  # Delta+ vs |Delta-| tie (1(c)-9), immune to rounding drift
SAFE_TOL_RAD = 1e-9  # a tangent heading (alpha = gamma) counts as safe


@njit(cache=True)
def union_extents(
    table: np.ndarray,
    heading: float,
    speed: float,
    threat_test: int,
    horizon_s: float,
    threats: np.ndarray,
    only: int,
    prev_threats: np.ndarray,
    clear_margin_rad: float,
    trig: np.ndarray,
) -> tuple[float, float]:
    """Ends (ccw >= 0, cw <= 0, unwrapped rad) of the union of the threatened arcs (SPEC 1.6).

    The set is T (``only < 0``) or the single defender ``only``; ``table`` is the
    ``defender_table`` of its members. All true threats' arcs contain the heading, so the
    union is one arc; an arc kept only by the H1 margin (a previous threat, ``prev_threats``,
    with ``clear_margin_rad > 0``) has zero width; (inf, -inf) when a threat has no candidate
    at all (rho > 1, everything threatened). ``trig`` (3,): the attacker's ``geom.cos_sin``
    memo (NaN: none).
    """
    c, s = cos_sin(heading, trig)
    vx = speed * c
    vy = speed * s
    ccw = 0.0
    cw = 0.0
    for i in range(threats.shape[0]):
        if not threats[i] or (only >= 0 and i != only):
            continue
        kept = prev_threats[i] and clear_margin_rad > 0.0  # else T has c < 0 already
        if kept and not clearance_below(vx, vy, speed, table, i, threat_test, horizon_s, 0.0):
            continue  # kept by the H1 margin only: zero-width arc
        up, down = one_sided_extents(
            heading,
            table[i, T_PHI],
            gamma_of(table, i),
            table[i, T_HEADING],
            table[i, T_RHO],
            threat_test,
        )
        ccw = max(ccw, up)  # SPEC 1.6: Delta+ = max_i Delta_i+
        cw = min(cw, down)  # Delta- = min_i Delta_i-
    return ccw, cw


@njit(cache=True)
def choose_side(
    cost_ccw_rad: float, cost_cw_rad: float, prev_side: int, hold: bool, side_switch_rad: float
) -> int:
    """+1 (CCW) or -1 (CW): minimal |Delta| (SPEC 1.6), ties 1(c)-9, H2 of 1(c)-6.

    Costs are positive turn magnitudes; ``hold`` says a defender of the escape set was
    already a threat at the previous step (the "same obstacle" of H2).
    """
    prev = 1 if prev_side > 0 else (-1 if prev_side < 0 else 0)
    if hold and side_switch_rad > 0.0 and prev != 0:  # H2: keep the side unless much cheaper
        keep = cost_ccw_rad if prev > 0 else cost_cw_rad
        other = cost_cw_rad if prev > 0 else cost_ccw_rad
        if keep < math.pi and keep - other < side_switch_rad:
            return prev
    if abs(cost_ccw_rad - cost_cw_rad) <= TIE_TOL_RAD:  # 1(c)-9: previous side, first CCW
        return prev if prev != 0 else 1
    return 1 if cost_ccw_rad < cost_cw_rad else -1


@njit(cache=True)
def safe_for_all(
    table: np.ndarray,
    heading: float,
    speed: float,
    members: np.ndarray,
    only: int,
    threat_test: int,
    horizon_s: float,
) -> bool:
    """True when no defender of the set is a threat at ``heading`` (tangents count as safe)."""
    vx = speed * math.cos(heading)
    vy = speed * math.sin(heading)
    for k in range(members.shape[0]):
        if (
            members[k]
            and (only < 0 or k == only)
            and clearance_below(vx, vy, speed, table, k, threat_test, horizon_s, -SAFE_TOL_RAD)
        ):
            return False
    return True


@njit(cache=True)
def nearest_safe_extent(
    table: np.ndarray,
    heading: float,
    speed: float,
    members: np.ndarray,
    only: int,
    threat_test: int,
    horizon_s: float,
    start_rad: float,
    direction: int,
) -> float:
    """Smallest turn e in [start, pi] on side ``direction`` (+1 CCW, -1 CW) whose heading is
    safe from every defender of the set (``members``, ``only``); inf if none.

    The safe set's boundaries are candidate endpoints of the set's arcs, so the search tries
    the union end ``start_rad`` and every candidate beyond it. With the threat set T it
    makes the union rule exact when a threat's set is not one arc (rho > 1, or the line
    test's two cones, SPEC 1.4); with the known set K it is ``avoid_all_known`` (1(c)-13).
    ``table`` is the ``defender_table`` of the members.
    """
    if start_rad <= math.pi and safe_for_all(
        table, heading + direction * start_rad, speed, members, only, threat_test, horizon_s
    ):
        return start_rad  # no candidate e can satisfy start <= e < start
    best = np.inf
    for k in range(members.shape[0]):
        if not members[k] or (only >= 0 and k != only) or table[k, T_DIST] < EPS_D_KM:
            continue
        for slot in range(N_CANDIDATE_SLOTS):
            c, ok = candidate_heading(
                slot,
                table[k, T_PHI],
                gamma_of(table, k),
                table[k, T_HEADING],
                table[k, T_RHO],
                threat_test,
            )
            if not ok:
                continue
            w = wrap_angle(direction * (c - heading))
            e = w if w >= 0.0 else w + TWO_PI
            if (
                start_rad <= e < best
                and e <= math.pi
                and safe_for_all(
                    table, heading + direction * e, speed, members, only, threat_test, horizon_s
                )
            ):
                best = e
    return best
