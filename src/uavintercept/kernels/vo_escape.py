"""Escape-side helpers of the velocity-obstacle decision (Numba, ``cache=True``).

Given the threat set of SPEC 1.6: the union of the threatened arcs, the side choice (minimal
|Delta|, ties of 1(c)-9, H2 of 1(c)-6), the sampled fallback of 1(c)-4 / 1.8, and the
safe-from-every-known-defender search of ``avoid_all_known`` (1(c)-13). The set is T
(``only < 0``) or the single defender ``only``. Units: km, km/s, rad.
"""

from __future__ import annotations

import math

import numpy as np
from numba import njit

from uavintercept.kernels.geom import TWO_PI, wrap_angle
from uavintercept.kernels.vo_geometry import (
    EPS_D_KM,
    N_CANDIDATE_SLOTS,
    candidate_heading,
    clearance_rad,
    los_angles,
    one_sided_extents,
    threat,
)

TIE_TOL_RAD = 1e-12  # Delta+ vs |Delta-| tie (1(c)-9), immune to rounding drift
SAFE_TOL_RAD = 1e-9  # a tangent heading (alpha = gamma) counts as safe
FALLBACK_SAMPLES = 720  # sampler of 1(c)-4 / 1.8: 0.5 degree steps
FALLBACK_TIE_TOL_RAD = 1e-12  # clearances this close tie: the smaller |Delta| wins


@njit(cache=True)
def union_extents(
    ax: float,
    ay: float,
    heading: float,
    speed: float,
    def_xy: np.ndarray,
    def_heading: np.ndarray,
    def_speed: np.ndarray,
    threat_radius: float,
    threat_test: int,
    horizon_s: float,
    threats: np.ndarray,
    only: int,
) -> tuple[float, float]:
    """Ends (ccw >= 0, cw <= 0, unwrapped rad) of the union of the threatened arcs (SPEC 1.6).

    The set is T (``only < 0``) or the single defender ``only``. All true threats' arcs
    contain the heading, so the union is one arc; an arc kept only by the H1 margin has zero
    width; (inf, -inf) when a threat has no candidate at all (rho > 1, everything threatened).
    """
    ccw = 0.0
    cw = 0.0
    for i in range(def_heading.shape[0]):
        if not threats[i] or (only >= 0 and i != only):
            continue
        if not threat(
            ax,
            ay,
            heading,
            speed,
            def_xy[i, 0],
            def_xy[i, 1],
            def_heading[i],
            def_speed[i],
            threat_radius,
            threat_test,
            horizon_s,
            0.0,
        ):
            continue  # kept by the H1 margin only: zero-width arc
        phi, gamma, _ = los_angles(ax, ay, def_xy[i, 0], def_xy[i, 1], threat_radius)
        up, down = one_sided_extents(
            heading, phi, gamma, def_heading[i], def_speed[i] / speed, threat_test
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
def fallback_delta(
    ax: float,
    ay: float,
    heading: float,
    speed: float,
    def_xy: np.ndarray,
    def_heading: np.ndarray,
    def_speed: np.ndarray,
    threat_radius: float,
    threat_test: int,
    horizon_s: float,
    threats: np.ndarray,
    only: int,
) -> float:
    """Sampled Delta (rad) maximising min_i (alpha_i - gamma_i) over the set (1(c)-4, 1.8).

    Samples 0, +h, -h, +2h, ... +pi with h = 2 pi / FALLBACK_SAMPLES; the first best wins
    (within ``FALLBACK_TIE_TOL_RAD``), so ties go to the smaller |Delta|, CCW first.
    """
    step = TWO_PI / FALLBACK_SAMPLES
    best = -np.inf
    best_delta = 0.0
    for k in range(FALLBACK_SAMPLES):
        m = (k + 1) // 2
        delta = m * step if k % 2 == 1 else -m * step
        worst = math.pi
        for i in range(def_heading.shape[0]):
            if threats[i] and (only < 0 or i == only):
                worst = min(
                    worst,
                    clearance_rad(
                        ax,
                        ay,
                        heading + delta,
                        speed,
                        def_xy[i, 0],
                        def_xy[i, 1],
                        def_heading[i],
                        def_speed[i],
                        threat_radius,
                        threat_test,
                        horizon_s,
                    ),
                )
        if worst > best + FALLBACK_TIE_TOL_RAD:
            best = worst
            best_delta = delta
    return best_delta


@njit(cache=True)
def safe_for_all(
    ax: float,
    ay: float,
    heading: float,
    speed: float,
    def_xy: np.ndarray,
    def_heading: np.ndarray,
    def_speed: np.ndarray,
    members: np.ndarray,
    only: int,
    threat_radius: float,
    threat_test: int,
    horizon_s: float,
) -> bool:
    """True when no defender of the set is a threat at ``heading`` (tangents count as safe)."""
    for k in range(def_heading.shape[0]):
        if (
            members[k]
            and (only < 0 or k == only)
            and threat(
                ax,
                ay,
                heading,
                speed,
                def_xy[k, 0],
                def_xy[k, 1],
                def_heading[k],
                def_speed[k],
                threat_radius,
                threat_test,
                horizon_s,
                -SAFE_TOL_RAD,
            )
        ):
            return False
    return True


@njit(cache=True)
def nearest_safe_extent(
    ax: float,
    ay: float,
    heading: float,
    speed: float,
    def_xy: np.ndarray,
    def_heading: np.ndarray,
    def_speed: np.ndarray,
    members: np.ndarray,
    only: int,
    threat_radius: float,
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
    """
    best = np.inf
    if start_rad <= math.pi and safe_for_all(
        ax,
        ay,
        heading + direction * start_rad,
        speed,
        def_xy,
        def_heading,
        def_speed,
        members,
        only,
        threat_radius,
        threat_test,
        horizon_s,
    ):
        best = start_rad
    for k in range(def_heading.shape[0]):
        phi, gamma, dist_km = los_angles(ax, ay, def_xy[k, 0], def_xy[k, 1], threat_radius)
        if not members[k] or (only >= 0 and k != only) or dist_km < EPS_D_KM:
            continue
        for slot in range(N_CANDIDATE_SLOTS):
            c, ok = candidate_heading(
                slot, phi, gamma, def_heading[k], def_speed[k] / speed, threat_test
            )
            w = wrap_angle(direction * (c - heading))
            e = w if w >= 0.0 else w + TWO_PI
            if (
                ok
                and start_rad <= e < best
                and e <= math.pi
                and safe_for_all(
                    ax,
                    ay,
                    heading + direction * e,
                    speed,
                    def_xy,
                    def_heading,
                    def_speed,
                    members,
                    only,
                    threat_radius,
                    threat_test,
                    horizon_s,
                )
            ):
                best = e
    return best
