"""Threat set and rule selection of the velocity-obstacle evasion (Numba, ``cache=True``).

The threat set T of SPEC 1.6 (with the H1 hysteresis of 1(c)-6), the seed's rule for three
or more threats, and the goal heading with the H3 look-ahead. Units: km, km/s, rad.
"""

from __future__ import annotations

import math

import numpy as np

from uavintercept.compile.jit import njit
from uavintercept.rules.evasion.vo_geometry import (
    T_DVX,
    T_DVY,
    T_PX,
    T_PY,
    THREAT_RAY,
    clearance_below,
)
from uavintercept.rules.primitives import cos_sin, wrap_angle

DIST_TIE_TOL_KM = 1e-9  # nearest / farthest-pair ties: lowest index wins


@njit(cache=True)
def threat_mask_table(
    table: np.ndarray,
    heading: float,
    speed: float,
    known: np.ndarray,
    threat_test: int,
    horizon_s: float,
    clear_margin_rad: float,
    prev_threats: np.ndarray,
    out: np.ndarray,
    trig: np.ndarray,
) -> int:
    """Fill ``out`` (N,) with T of SPEC 1.6 over the known defenders (H1 hysteresis of
    1(c)-6 for the previous threats); return |T|. ``table``: their ``defender_table``;
    ``trig`` (3,): a ``geom.cos_sin`` memo (the attacker's, or NaN)."""
    c, s = cos_sin(heading, trig)
    vx = speed * c
    vy = speed * s
    count = 0
    for i in range(known.shape[0]):
        extra = clear_margin_rad if prev_threats[i] else 0.0  # H1 hysteresis, 1(c)-6
        out[i] = False
        if not known[i] or (
            threat_test == THREAT_RAY and extra <= 0.0 and _opening(vx, vy, table, i)
        ):
            continue
        out[i] = clearance_below(vx, vy, speed, table, i, threat_test, horizon_s, extra)
        if out[i]:
            count += 1
    return count


@njit(cache=True)
def _opening(vx: float, vy: float, table: np.ndarray, i: int) -> bool:
    """u_r . p < 0: under the ray test the clearance is then >= 0 (alpha >= pi/2 >= gamma,
    or one of the no-threat cases), so defender i is no threat; the full test is skipped."""
    urx = vx - table[i, T_DVX]
    ury = vy - table[i, T_DVY]
    return urx * table[i, T_PX] + ury * table[i, T_PY] < 0.0


@njit(cache=True)
def multi_threat_rule(
    ax: float,
    ay: float,
    heading: float,
    def_xy: np.ndarray,
    threats: np.ndarray,
    threat_radius: float,
    multi_factor: float,
) -> tuple[bool, int, float]:
    """The seed's |T| >= 3 rule (SPEC 1.6): returns (spread, nearest index, midpoint heading).

    All pairwise distances <= ``multi_factor * d`` (spread False): apply the one-threat rule
    to the nearest threat. Otherwise (spread True) theta* = atan2(m - x_a), m the midpoint of
    the farthest pair; a midpoint on the attacker itself holds the heading. Ties go to the
    lowest index (pair).
    """
    far_km = -1.0
    fi = -1
    fj = -1
    near_km = np.inf
    ni = -1
    n = threats.shape[0]
    for i in range(n):
        if not threats[i]:
            continue
        dist_km = math.hypot(def_xy[i, 0] - ax, def_xy[i, 1] - ay)
        if dist_km < near_km - DIST_TIE_TOL_KM:
            near_km = dist_km
            ni = i
        for j in range(i + 1, n):
            if not threats[j]:
                continue
            pair_km = math.hypot(def_xy[i, 0] - def_xy[j, 0], def_xy[i, 1] - def_xy[j, 1])
            if pair_km > far_km + DIST_TIE_TOL_KM:
                far_km = pair_km
                fi = i
                fj = j
    if far_km <= multi_factor * threat_radius:
        return False, ni, heading
    mx = 0.5 * (def_xy[fi, 0] + def_xy[fj, 0]) - ax
    my = 0.5 * (def_xy[fi, 1] + def_xy[fj, 1]) - ay
    if math.hypot(mx, my) < DIST_TIE_TOL_KM:
        return True, -1, wrap_angle(heading)
    return True, -1, wrap_angle(math.atan2(my, mx))


@njit(cache=True)
def goal_heading(
    table: np.ndarray,
    ax: float,
    ay: float,
    heading: float,
    speed: float,
    known: np.ndarray,
    threat_test: int,
    horizon_s: float,
    clear_margin_rad: float,
    prev_threats: np.ndarray,
    goal_x: float,
    goal_y: float,
    max_turn_step_rad: float,
    lookahead: bool,
    flags: np.ndarray,
    trig: np.ndarray,
) -> float:
    """|T| = 0: theta* = atan2(O - x_a) (SPEC 1.6), or hold the heading under H3 (1(c)-6).

    H3: if the heading reached after one turn-limited step toward the goal (§0 turn with
    ``max_turn_step_rad``) would make a known defender a threat, keep the current heading.
    ``table`` is the ``defender_table`` of the known defenders; ``flags`` (N,) bool scratch;
    ``trig``: the attacker's ``geom.cos_sin`` memo.
    """
    goal = wrap_angle(math.atan2(goal_y - ay, goal_x - ax))  # (-pi, pi]
    if not lookahead:
        return goal
    turn = min(max(wrap_angle(goal - heading), -max_turn_step_rad), max_turn_step_rad)
    n_next = threat_mask_table(
        table,
        heading + turn,
        speed,
        known,
        threat_test,
        horizon_s,
        clear_margin_rad,
        prev_threats,
        flags,
        trig,
    )
    if n_next > 0:
        return wrap_angle(heading)  # H3: the next step would re-enter a cone
    return goal
