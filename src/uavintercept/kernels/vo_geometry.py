"""Velocity-obstacle geometry of SPEC §1.1-1.5 (Numba, ``cache=True``).

Scalar building blocks for the attacker's evasion: the threat test (1.2), the tangent
headings in closed form for any speed ratio (1.3), and the one-sided escape margins (1.5).
The decision rule of 1.6 lives in :mod:`uavintercept.kernels.velocity_obstacle`.

Conventions (SPEC §0): lengths in km, speeds in km/s, angles in radians, headings CCW from
+x. ``(ax, ay)`` is the attacker, ``(dx, dy)`` one defender, ``rho = v_i / v_a``.

Degenerate geometry, as documented for the package:

- coincident positions (distance < ``EPS_D_KM``): no threat (the line of sight is undefined
  and the capture test of §0 has already ended that engagement);
- ``|u_r| <= EPS_V_REL * v_a`` (e.g. flying parallel at equal speed): no threat (SPEC 1.2);
- inside the threat circle (D <= d): gamma = pi/2 (SPEC 1(c)-3).
"""

from __future__ import annotations

import math

import numpy as np
from numba import njit

from uavintercept.kernels.geom import TWO_PI, cross2, wrap_angle

THREAT_RAY = 0  # forward-cone test, SPEC 1.2 (default)
THREAT_LINE = 1  # the seed literally: d_min < d on the whole line, SPEC 1(c)-1
EPS_V_REL = 1e-9  # epsilon_v of SPEC 1.2, relative to the attacker speed
EPS_D_KM = 1e-9  # positions closer than this are coincident
N_CANDIDATE_SLOTS = 9  # 4 tangent rays x 2 roots + theta_i (SPEC 1.3, 1.5)
HALF_PI = 0.5 * math.pi


@njit(cache=True)
def relative_velocity(
    heading_rad: float, speed_km_s: float, def_heading_rad: float, def_speed_km_s: float
) -> tuple[float, float]:
    """u_r = u_a - u_i in km/s (SPEC 1.1)."""
    urx = speed_km_s * math.cos(heading_rad) - def_speed_km_s * math.cos(def_heading_rad)
    ury = speed_km_s * math.sin(heading_rad) - def_speed_km_s * math.sin(def_heading_rad)
    return urx, ury


@njit(cache=True)
def los_angles(
    ax: float, ay: float, dx: float, dy: float, threat_radius_km: float
) -> tuple[float, float, float]:
    """Line of sight: (phi_i, gamma_i, D_i) of SPEC 1.1 (rad, rad, km).

    gamma = arcsin(min(1, d / D)); gamma = pi/2 when D <= d (SPEC 1(c)-3).
    """
    px = dx - ax
    py = dy - ay
    dist_km = math.hypot(px, py)
    phi = math.atan2(py, px)
    if dist_km <= threat_radius_km:
        return phi, HALF_PI, dist_km
    return phi, math.asin(threat_radius_km / dist_km), dist_km


@njit(cache=True)
def clearance_core(
    urx: float,
    ury: float,
    px: float,
    py: float,
    gamma_rad: float,
    speed_km_s: float,
    threat_test: int,
    horizon_s: float,
) -> float:
    """alpha - gamma (rad) from the relative velocity u_r and the line of sight p = x_i - x_a.

    The heading-dependent half of :func:`clearance_rad` (SPEC 1.2), for callers that hold
    the defender's heading-independent terms (``defender_table``).
    """
    ur2 = urx * urx + ury * ury
    if math.sqrt(ur2) <= EPS_V_REL * speed_km_s:
        return math.pi  # SPEC 1.2: |u_r| > eps_v required
    dot = urx * px + ury * py
    if dot > horizon_s * ur2:
        return math.pi  # SPEC 1.2 option: t* > tau_max
    alpha = math.atan2(abs(cross2(urx, ury, px, py)), dot)  # angle(u_r, p) in [0, pi]
    if threat_test == THREAT_LINE:
        alpha = min(alpha, math.pi - alpha)  # both halves of line l
    return alpha - gamma_rad


@njit(cache=True)
def clearance_rad(
    ax: float,
    ay: float,
    heading_rad: float,
    speed_km_s: float,
    dx: float,
    dy: float,
    def_heading_rad: float,
    def_speed_km_s: float,
    threat_radius_km: float,
    threat_test: int,
    horizon_s: float,
) -> float:
    """Signed angular clearance alpha - gamma (rad) of one defender; negative means threat.

    Ray test: alpha = angle(u_r, p) in [0, pi] (SPEC 1.2). Line test: min(alpha, pi - alpha),
    so "clearance < 0" is exactly d_min < d on the whole line (SPEC 1(c)-1). Returns +pi when
    the defender cannot be a threat: coincident, ``|u_r| <= eps_v``, or closest approach
    t* = (u_r . p) / |u_r|^2 later than ``horizon_s`` (``np.inf`` = no horizon).
    """
    px = dx - ax
    py = dy - ay
    if math.hypot(px, py) < EPS_D_KM:
        return math.pi  # coincident: documented as no threat
    urx, ury = relative_velocity(heading_rad, speed_km_s, def_heading_rad, def_speed_km_s)
    _, gamma, _ = los_angles(ax, ay, dx, dy, threat_radius_km)
    return clearance_core(urx, ury, px, py, gamma, speed_km_s, threat_test, horizon_s)


# Columns of a defender table (``defender_table``): the heading-independent terms of one
# attacker's view of each defender, computed once per decision instead of once per heading.
T_PX = 0  # line of sight p = x_i - x_a, km
T_PY = 1
T_DVX = 2  # defender velocity v_i e(theta_i), km/s
T_DVY = 3
T_PHI = 4  # phi_i, rad (SPEC 1.1)
T_GAMMA = 5  # gamma_i, rad
T_DIST = 6  # D_i, km
T_RHO = 7  # rho = v_i / v_a
T_HEADING = 8  # theta_i, rad
TABLE_COLS = 9


@njit(cache=True)
def defender_table(
    ax: float,
    ay: float,
    speed_km_s: float,
    def_xy: np.ndarray,
    def_heading: np.ndarray,
    def_speed: np.ndarray,
    members: np.ndarray,
    threat_radius_km: float,
    table: np.ndarray,
) -> None:
    """Fill rows ``members`` of ``table`` (N, TABLE_COLS) with the T_* terms (SPEC 1.1).

    The same operations as :func:`clearance_rad` and :func:`los_angles`, so a clearance from
    the table (:func:`clearance_row`) is bit-identical to ``clearance_rad``. phi_i is only
    needed for the escape (tangent candidates): it is left NaN here and filled by
    :func:`fill_phi` for the rows that need it.
    """
    for i in range(def_heading.shape[0]):
        if not members[i]:
            continue
        px = def_xy[i, 0] - ax
        py = def_xy[i, 1] - ay
        dist_km = math.hypot(px, py)  # los_angles without its atan2
        gamma = HALF_PI if dist_km <= threat_radius_km else math.asin(threat_radius_km / dist_km)
        table[i, T_PX] = px
        table[i, T_PY] = py
        table[i, T_DVX] = def_speed[i] * math.cos(def_heading[i])
        table[i, T_DVY] = def_speed[i] * math.sin(def_heading[i])
        table[i, T_PHI] = np.nan
        table[i, T_GAMMA] = gamma
        table[i, T_DIST] = dist_km
        table[i, T_RHO] = def_speed[i] / speed_km_s
        table[i, T_HEADING] = def_heading[i]


@njit(cache=True)
def fill_phi(table: np.ndarray, members: np.ndarray) -> None:
    """phi_i = atan2(p_y, p_x) of rows ``members`` of a ``defender_table`` (as ``los_angles``)."""
    for i in range(members.shape[0]):
        if members[i]:
            table[i, T_PHI] = math.atan2(table[i, T_PY], table[i, T_PX])


@njit(cache=True)
def clearance_row(
    vx: float,
    vy: float,
    speed_km_s: float,
    table: np.ndarray,
    i: int,
    threat_test: int,
    horizon_s: float,
) -> float:
    """:func:`clearance_rad` of defender row ``i`` for the attacker velocity (vx, vy), km/s.

    (vx, vy) = v_a e(theta) is shared by every defender at one heading theta.
    """
    if table[i, T_DIST] < EPS_D_KM:
        return math.pi  # coincident: documented as no threat
    return clearance_core(
        vx - table[i, T_DVX],
        vy - table[i, T_DVY],
        table[i, T_PX],
        table[i, T_PY],
        table[i, T_GAMMA],
        speed_km_s,
        threat_test,
        horizon_s,
    )


@njit(cache=True)
def threat(
    ax: float,
    ay: float,
    heading_rad: float,
    speed_km_s: float,
    dx: float,
    dy: float,
    def_heading_rad: float,
    def_speed_km_s: float,
    threat_radius_km: float,
    threat_test: int,
    horizon_s: float,
    extra_rad: float,
) -> bool:
    """Threat test of SPEC 1.2: |u_r| > eps_v and alpha < gamma + ``extra_rad``.

    ``extra_rad`` is 0 for the plain test, the H1 margin for a defender that was a threat at
    the previous step (SPEC 1(c)-6), or a small negative tolerance for safety checks.
    """
    c = clearance_rad(
        ax,
        ay,
        heading_rad,
        speed_km_s,
        dx,
        dy,
        def_heading_rad,
        def_speed_km_s,
        threat_radius_km,
        threat_test,
        horizon_s,
    )
    return c < extra_rad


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
    exactly Delta+ / Delta- of SPEC 1.5 (:func:`margins`). The candidates are those of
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
def margins(
    heading_rad: float,
    phi_rad: float,
    gamma_rad: float,
    def_heading_rad: float,
    rho: float,
    threat_test: int,
) -> tuple[float, float]:
    """Delta+ = min{wrap(c - theta_a) >= 0} (+pi if none), Delta- likewise (SPEC 1.5)."""
    ccw, cw = one_sided_extents(heading_rad, phi_rad, gamma_rad, def_heading_rad, rho, threat_test)
    return min(ccw, math.pi), max(cw, -math.pi)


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
