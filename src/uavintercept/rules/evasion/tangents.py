"""Tangent headings and escape margins of SPEC 1.3-1.5 (Numba, ``cache=True``).

The candidate arc endpoints of one defender (roots of the tangent-ray equation for any speed
ratio rho, with explicit root selection) and the one-sided margins Delta+/- they give. The
threat test and the defender table are in :mod:`uavintercept.rules.evasion.vo_geometry`, whose
conventions (km, km/s, rad, headings CCW from +x) hold here.
"""

from __future__ import annotations

import math

import numpy as np

from uavintercept.compile.jit import njit
from uavintercept.rules.evasion.vo_geometry import (
    EPS_D_KM,
    N_CANDIDATE_SLOTS,
    THREAT_LINE,
    los_angles,
)
from uavintercept.rules.primitives import TWO_PI, wrap_angle


@njit(cache=True)
def tangent_root(psi_rad: float, def_heading_rad: float, rho: float, which: int):
    """Root ``which`` (0 or 1) of v_a e(theta) - u_i = lambda e(psi), lambda > 0 (SPEC 1.3).

    Returns (theta, valid). General rho: sin(theta - psi) = k, k = rho sin(theta_i - psi),
    beta_1 = arcsin k, beta_2 = pi - arcsin k, valid iff lambda / v_a = cos(beta) -
    rho cos(theta_i - psi) > 0. rho == 1 exactly: the closed form theta = 2 psi + pi - theta_i,
    valid iff cos(psi - theta_i) < 0 (root 1 is then theta_i, handled as slot 8 of
    :func:`candidate_heading`).
    """
    if rho == 1.0:
        if which != 0:
            return def_heading_rad, False
        theta = wrap_angle(2.0 * psi_rad + math.pi - def_heading_rad)  # SPEC 1.3 equal speeds
        return theta, math.cos(psi_rad - def_heading_rad) < 0.0
    k = rho * math.sin(def_heading_rad - psi_rad)  # SPEC 1.3: sin(theta - psi) = k
    if abs(k) > 1.0:
        return def_heading_rad, False
    asin_k = math.asin(k)
    beta = asin_k if which == 0 else math.pi - asin_k
    lam = math.cos(beta) - rho * math.cos(def_heading_rad - psi_rad)  # lambda / v_a
    return wrap_angle(psi_rad + beta), lam > 0.0


@njit(cache=True)
def candidate_heading(
    slot: int,
    phi_rad: float,
    gamma_rad: float,
    def_heading_rad: float,
    rho: float,
    threat_test: int,
):
    """Candidate arc endpoint number ``slot`` in [0, 9) of SPEC 1.5, as (theta, valid).

    Slots 0-3: roots on the tangent rays psi+ = phi + gamma and psi- = phi - gamma; slots 4-7:
    the backward rays phi + pi +- gamma, used by the line test only (both halves of line l
    bound its threatened set); slot 8: theta_i when rho == 1 (u_r = 0, SPEC 1(c)-4).
    """
    if slot == 8:
        return def_heading_rad, rho == 1.0
    ray = slot // 2
    if ray >= 2 and threat_test != THREAT_LINE:
        return def_heading_rad, False
    psi = phi_rad + (gamma_rad if ray % 2 == 0 else -gamma_rad)
    if ray >= 2:
        psi += math.pi
    return tangent_root(psi, def_heading_rad, rho, slot % 2)


@njit(cache=True)
def ray_roots(
    ray: int, phi_rad: float, gamma_rad: float, def_heading_rad: float, rho: float
) -> tuple[float, bool, float, bool]:
    """Candidate slots ``2 ray`` and ``2 ray + 1`` of :func:`candidate_heading` at once.

    The same arithmetic as two :func:`tangent_root` calls on the ray's psi, sharing the
    terms both roots use (sin, arcsin and cos of theta_i - psi), so the values are identical.
    Returns (root 0, valid, root 1, valid).
    """
    psi = phi_rad + (gamma_rad if ray % 2 == 0 else -gamma_rad)
    if ray >= 2:
        psi += math.pi
    if rho == 1.0:
        theta = wrap_angle(2.0 * psi + math.pi - def_heading_rad)  # SPEC 1.3 equal speeds
        return theta, math.cos(psi - def_heading_rad) < 0.0, def_heading_rad, False
    k = rho * math.sin(def_heading_rad - psi)
    if abs(k) > 1.0:
        return def_heading_rad, False, def_heading_rad, False
    asin_k = math.asin(k)
    rc = rho * math.cos(def_heading_rad - psi)
    beta = math.pi - asin_k
    return (
        wrap_angle(psi + asin_k),
        math.cos(asin_k) - rc > 0.0,
        wrap_angle(psi + beta),
        math.cos(beta) - rc > 0.0,
    )


@njit(cache=True)
def one_sided_extents(
    heading_rad: float,
    phi_rad: float,
    gamma_rad: float,
    def_heading_rad: float,
    rho: float,
    threat_test: int,
) -> tuple[float, float]:
    """Unwrapped distances (rad) to the nearest candidate on each side of the heading.

    Returns (ccw in [0, 2 pi), cw in (-2 pi, 0]); (inf, -inf) when no candidate exists
    (rho > 1 with every heading threatened, SPEC 1.4). Clipping them to pi / -pi gives
    exactly Delta+ / Delta- of SPEC 1.5. The candidates are those of
    :func:`candidate_heading`, slot by slot, two roots per ray (:func:`ray_roots`).
    """
    ccw = np.inf
    cw = -np.inf
    n_rays = 4 if threat_test == THREAT_LINE else 2
    for ray in range(n_rays):
        c0, ok0, c1, ok1 = ray_roots(ray, phi_rad, gamma_rad, def_heading_rad, rho)
        if ok0:
            w = wrap_angle(c0 - heading_rad)
            ccw = min(ccw, w if w >= 0.0 else w + TWO_PI)
            cw = max(cw, w if w <= 0.0 else w - TWO_PI)
        if ok1:
            w = wrap_angle(c1 - heading_rad)
            ccw = min(ccw, w if w >= 0.0 else w + TWO_PI)
            cw = max(cw, w if w <= 0.0 else w - TWO_PI)
    if rho == 1.0:  # slot 8: theta_i itself (u_r = 0, SPEC 1(c)-4)
        w = wrap_angle(def_heading_rad - heading_rad)
        ccw = min(ccw, w if w >= 0.0 else w + TWO_PI)
        cw = max(cw, w if w <= 0.0 else w - TWO_PI)
    return ccw, cw


@njit(cache=True)
def fill_candidates(
    ax: float,
    ay: float,
    dx: float,
    dy: float,
    def_heading_rad: float,
    def_speed_km_s: float,
    speed_km_s: float,
    threat_radius_km: float,
    threat_test: int,
    out: np.ndarray,
) -> int:
    """Write the valid candidates C_i of SPEC 1.5 into ``out`` (>= 9,); return their count.

    For tests and figures; the decision kernels enumerate slots without allocating.
    """
    phi, gamma, dist_km = los_angles(ax, ay, dx, dy, threat_radius_km)
    if dist_km < EPS_D_KM:
        return 0
    rho = def_speed_km_s / speed_km_s
    n = 0
    for slot in range(N_CANDIDATE_SLOTS):
        c, ok = candidate_heading(slot, phi, gamma, def_heading_rad, rho, threat_test)
        if ok:
            out[n] = c
            n += 1
    return n
