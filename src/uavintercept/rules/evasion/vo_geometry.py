"""Velocity-obstacle geometry of SPEC §1.1-1.2 (Numba, ``cache=True``).

Scalar building blocks for the attacker's evasion: lines of sight and the threat test (1.2),
and the defender table that holds each defender's heading-independent terms. The tangent
headings and margins of 1.3-1.5 are in :mod:`uavintercept.rules.evasion.tangents`; the decision
rule of 1.6 lives in :mod:`uavintercept.rules.evasion.decide`.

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

from uavintercept.compile.jit import njit
from uavintercept.config.options import ThreatTest
from uavintercept.rules.primitives import cos_sin, cross2

THREAT_RAY = int(ThreatTest.RAY)  # forward-cone test, SPEC 1.2 (default)
THREAT_LINE = int(ThreatTest.LINE)  # the seed literally: d_min < d on the whole line, 1(c)-1
EPS_V_REL = 1e-9  # epsilon_v of SPEC 1.2, relative to the attacker speed
EPS_D_KM = 1e-9  # positions closer than this are coincident
N_CANDIDATE_SLOTS = 9  # 4 tangent rays x 2 roots + theta_i (SPEC 1.3, 1.5)
HALF_PI = 0.5 * math.pi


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

    The heading-dependent half of the threat test (SPEC 1.2), for callers that hold the
    defender's heading-independent terms (``defender_table``). Ray test: alpha =
    angle(u_r, p) in [0, pi]. Line test: min(alpha, pi - alpha), so "clearance < 0" is
    exactly d_min < d on the whole line (SPEC 1(c)-1). Returns +pi when the defender
    cannot be a threat: ``|u_r| <= eps_v``, or closest approach t* = (u_r . p) / |u_r|^2
    later than ``horizon_s`` (``np.inf`` = no horizon).
    """
    ur2 = urx * urx + ury * ury
    if math.sqrt(ur2) <= EPS_V_REL * speed_km_s:
        return math.pi  # SPEC 1.2: |u_r| > eps_v required
    dot = urx * px + ury * py
    if dot > horizon_s * ur2:
        return math.pi  # SPEC 1.2 option: t* > tau_max
    return _angle_clearance(urx, ury, px, py, dot, gamma_rad, threat_test)


@njit(cache=True)
def _angle_clearance(urx, ury, px, py, dot, gamma_rad, threat_test) -> float:
    """alpha - gamma (rad) of :func:`clearance_core` once it is known to be a finite test
    (``dot`` = u_r . p)."""
    alpha = math.atan2(abs(cross2(urx, ury, px, py)), dot)  # angle(u_r, p) in [0, pi]
    if threat_test == THREAT_LINE:
        alpha = min(alpha, math.pi - alpha)  # both halves of line l
    return alpha - gamma_rad


# Columns of a defender table (``defender_table``): the heading-independent terms of one
# attacker's view of each defender, computed once per decision instead of once per heading.
T_PX = 0  # line of sight p = x_i - x_a, km
T_PY = 1
T_DVX = 2  # defender velocity v_i e(theta_i), km/s
T_DVY = 3
T_PHI = 4  # phi_i, rad (SPEC 1.1)
T_GAMMA = 5  # gamma_i, rad (NaN until first needed: read it with gamma_of)
T_DIST = 6  # D_i, km
T_RHO = 7  # rho = v_i / v_a
T_HEADING = 8  # theta_i, rad
T_SIN_GAMMA = 9  # sin(gamma_i) = d / D_i (1 inside the threat circle)
TABLE_COLS = 10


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
    def_trig: np.ndarray,
) -> None:
    """Fill rows ``members`` of ``table`` (N, TABLE_COLS) with the T_* terms (SPEC 1.1).

    ``def_trig`` (N, 3): each defender's ``geom.cos_sin`` memo (NaN rows: none).

    The same operations as :func:`los_angles`, so every consumer of the table sees one set
    of values per decision. phi_i is only needed for the escape (tangent candidates): it is
    left NaN here and filled by :func:`fill_phi` for the rows that need it. gamma_i =
    arcsin(d / D_i) is computed on first use (:func:`gamma_of`): the threat test usually
    decides from sin(gamma_i) alone (:func:`clearance_below`).
    """
    for i in range(def_heading.shape[0]):
        if not members[i]:
            continue
        px = def_xy[i, 0] - ax
        py = def_xy[i, 1] - ay
        dist_km = math.hypot(px, py)  # los_angles without its atan2
        inside = dist_km <= threat_radius_km
        table[i, T_PX] = px
        table[i, T_PY] = py
        c, s = cos_sin(def_heading[i], def_trig[i])
        table[i, T_DVX] = def_speed[i] * c
        table[i, T_DVY] = def_speed[i] * s
        table[i, T_PHI] = np.nan
        table[i, T_GAMMA] = HALF_PI if inside else np.nan
        table[i, T_SIN_GAMMA] = 1.0 if inside else threat_radius_km / dist_km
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
    """Signed clearance alpha - gamma (rad; negative: a threat) of defender row ``i`` for the
    attacker velocity (vx, vy), km/s (+pi for a coincident defender).

    (vx, vy) = v_a e(theta) is shared by every defender at one heading theta.
    """
    if table[i, T_DIST] < EPS_D_KM:
        return math.pi  # coincident: documented as no threat
    return clearance_core(
        vx - table[i, T_DVX],
        vy - table[i, T_DVY],
        table[i, T_PX],
        table[i, T_PY],
        gamma_of(table, i),
        speed_km_s,
        threat_test,
        horizon_s,
    )


@njit(cache=True)
def gamma_of(table: np.ndarray, i: int) -> float:
    """gamma_i of row ``i`` (rad): arcsin(d / D_i), computed once per decision, then kept."""
    gamma = table[i, T_GAMMA]
    if math.isnan(gamma):
        gamma = math.asin(table[i, T_SIN_GAMMA])  # (d / D_i exactly as los_angles divides)
        table[i, T_GAMMA] = gamma
    return gamma


SURE_GAP = 1e-9  # relative gap in sin(alpha) - sin(gamma) that rounding cannot close
NEAR_GAP = 1e-12  # sin(alpha) at least this close below sin(gamma) (relative) ...
NEAR_COS2 = 1e-4  # ... with cos(gamma)^2 at least this: alpha - gamma > -1.1e-10 rad
NEAR_LIMIT_RAD = -1e-9  # limits at or below this are decided by the two above


@njit(cache=True)
def clearance_below(
    vx: float,
    vy: float,
    speed_km_s: float,
    table: np.ndarray,
    i: int,
    threat_test: int,
    horizon_s: float,
    limit_rad: float,
) -> bool:
    """``clearance_row(...) < limit_rad``, exactly, mostly without its atan2 and arcsin.

    Where alpha and gamma both lie in [0, pi/2] (the line test, or the ray test with
    u_r . p >= 0), alpha < gamma exactly when sin(alpha) < sin(gamma), that is
    |u_r x p| < |u_r| D sin(gamma). When the two sides differ by more than ``SURE_GAP``
    |u_r| D (some 1e6 times what rounding can move them), alpha - gamma is at least 1e-9
    rad from zero, so its computed value has that sign too, and so the comparison with a
    limit of at most 0 is known (below 0 only for a limit of exactly 0). For a limit of at
    most ``NEAR_LIMIT_RAD`` (the escape's tangent check, -1e-9), a sine at most ``NEAR_GAP``
    below sin(gamma) with cos(gamma) >= 0.01 puts alpha above gamma - 1.1e-10 rad (the
    sine's slope is cos(gamma) or more on [alpha, gamma]), so alpha - gamma is not below
    the limit either. Every other case is computed as :func:`clearance_row` computes it.
    """
    if limit_rad <= 0.0 and table[i, T_DIST] >= EPS_D_KM:
        urx = vx - table[i, T_DVX]
        ury = vy - table[i, T_DVY]
        ur2 = urx * urx + ury * ury
        ur = math.sqrt(ur2)
        px = table[i, T_PX]
        py = table[i, T_PY]
        dot = urx * px + ury * py
        if (
            ur > EPS_V_REL * speed_km_s
            and not dot > horizon_s * ur2
            and (dot >= 0.0 or threat_test == THREAT_LINE)
        ):
            scale = ur * table[i, T_DIST]
            sin_g = table[i, T_SIN_GAMMA]
            gap = abs(cross2(urx, ury, px, py)) - scale * sin_g
            if gap > SURE_GAP * scale:
                return False  # alpha - gamma > 0 >= limit
            if gap < -SURE_GAP * scale and limit_rad == 0.0:
                return True  # alpha - gamma < 0
            if (
                limit_rad <= NEAR_LIMIT_RAD
                and gap >= -NEAR_GAP * scale
                and 1.0 - sin_g * sin_g >= NEAR_COS2
            ):
                return False  # alpha - gamma > -1.1e-10 > limit
            # clearance_core's checks have passed (the same expressions): its last part
            c = _angle_clearance(urx, ury, px, py, dot, gamma_of(table, i), threat_test)
            return c < limit_rad
    return clearance_row(vx, vy, speed_km_s, table, i, threat_test, horizon_s) < limit_rad
