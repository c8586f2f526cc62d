"""Velocity-obstacle decision of SPEC §1.6 for the attacker (Numba, ``cache=True``).

One attacker, its known defenders, one desired heading theta* *before* the turn limit (the
simulator applies the rate limit of §0). Geometry (threat test, tangents, margins) is in
:mod:`uavintercept.rules.evasion.vo_geometry`.

Options (all off by default, SPEC §0.5 / 1(c)):

- ``threat_test``: ``THREAT_RAY`` (0) or ``THREAT_LINE`` (1);
- ``horizon_s``: ``np.inf`` = no closest-approach horizon;
- ``multi_mode``: ``MULTI_FOUR_D`` (0, the seed) or ``MULTI_UNION`` (1); ``multi_factor``: 4;
- H1 ``clear_margin_rad``: 0 = off. A defender that was a threat (``prev_threats``) stays one
  until alpha >= gamma + margin; while it is kept only by the margin it contributes a
  zero-width arc, so the attacker holds its heading instead of turning back to the goal;
- H2 ``side_switch_rad``: 0 = off. While a defender of the escape set was already a threat,
  keep ``prev_side`` unless the other side is cheaper by at least this (``np.inf`` = never
  switch);
- H3 ``lookahead``: False = off; uses ``max_turn_step_rad``;
- ``avoid_all_known`` (1(c)-13): False = off.

Escape (SPEC 1.5-1.6): Delta+ = max_i Delta_i+, Delta- = min_i Delta_i- over the escape set,
then the smaller magnitude. Where a threat's threatened set is not one arc (rho > 1, SPEC
1.4, or the line test's two cones) a union end can fall inside another arc of the set; the
end is then moved on to the nearest candidate heading that is safe from the whole set
(for rho <= 1 and the ray test this never changes anything). Ties Delta+ == |Delta-| (within
``TIE_TOL_RAD``) keep ``prev_side``; ``prev_side == 0`` (first decision) turns CCW (SPEC
1(c)-9). When no heading is safe from the set, the escape falls back to the sampled heading
maximising min(alpha - gamma) (1(c)-4, 1.8) and reports Delta+/- = +pi/-pi.
"""

from __future__ import annotations

import math

import numpy as np

from uavintercept.compile.jit import njit
from uavintercept.config.options import MultiThreat
from uavintercept.rules.evasion.cases import VOCase
from uavintercept.rules.evasion.escape import choose_side, nearest_safe_extent, union_extents
from uavintercept.rules.evasion.fallback import fallback_delta, work_array
from uavintercept.rules.evasion.threats import (
    goal_heading,
    multi_threat_rule,
    threat_mask_table,
)
from uavintercept.rules.evasion.vo_geometry import (
    TABLE_COLS,
    THREAT_LINE,
    THREAT_RAY,
    defender_table,
    fill_phi,
)
from uavintercept.rules.primitives import wrap_angle

__all__ = [
    "MIDPOINT",
    "MULTI_FOUR_D",
    "MULTI_UNION",
    "NEAREST_OF_MANY",
    "NOT_DECIDED",
    "NO_THREAT",
    "ONE_THREAT",
    "THREAT_LINE",
    "THREAT_RAY",
    "TWO_THREATS",
    "UNION_MANY",
    "vo_decide",
]

# the VOCase and MultiThreat values the kernels use (plain ints: one Numba type)
NO_THREAT = int(VOCase.NO_THREAT)  # SPEC 1.6 |T| = 0: fly to the centre of E
ONE_THREAT = int(VOCase.ONE_THREAT)  # |T| = 1: minimal heading change
TWO_THREATS = int(VOCase.TWO_THREATS)  # |T| = 2: union rule
NEAREST_OF_MANY = int(VOCase.NEAREST_OF_MANY)  # |T| >= 3, all pairwise <= factor d: nearest
MIDPOINT = int(VOCase.MIDPOINT)  # |T| >= 3, spread: midpoint of the farthest pair
UNION_MANY = int(VOCase.UNION_MANY)  # |T| >= 3 in the robust union mode
NOT_DECIDED = int(VOCase.NOT_DECIDED)  # not evading (inactive attacker, ended episode)
MULTI_FOUR_D = int(MultiThreat.FOUR_D_RULE)  # evasion.multi_threat = four_d_rule (the seed)
MULTI_UNION = int(MultiThreat.UNION)  # evasion.multi_threat = union
# Arguments passed as typed values, not literals: a literal argument makes Numba compile a
# separate specialisation of the callee for each value (compile time, not results).
CCW = np.int64(1)
CW = np.int64(-1)
WHOLE_SET = np.int64(-1)  # ``only`` < 0: the whole set


@njit(cache=True)
def escape_heading(
    table: np.ndarray,
    heading: float,
    speed: float,
    known: np.ndarray,
    threat_test: int,
    horizon_s: float,
    side_switch_rad: float,
    avoid_all_known: bool,
    prev_side: int,
    prev_threats: np.ndarray,
    threats: np.ndarray,
    only: int,
    work: np.ndarray,
    clear_margin_rad: float,
    att_trig: np.ndarray,
) -> tuple[float, float, float, int]:
    """theta* = theta_a + (Delta+ if Delta+ <= |Delta-| else Delta-) over the set (SPEC 1.6).

    The set is T (``only < 0``) or the single defender ``only``; ``table`` is the
    ``defender_table`` of the known defenders; ``att_trig`` the attacker's ``geom.cos_sin``
    memo. Returns (heading, Delta+, Delta-, side) with Delta+/- the combined margins used
    (clipped to +-pi).
    """
    ccw, cw = union_extents(
        table, heading, speed, threat_test, horizon_s, threats, only, prev_threats,
        clear_margin_rad, att_trig,
    )  # fmt: skip
    # nearest headings beyond the union's ends that are safe from the whole set (SPEC 1.4:
    # for rho <= 1 and the ray test these are the ends themselves)
    cost_ccw = nearest_safe_extent(
        table, heading, speed, threats, only, threat_test, horizon_s, ccw, CCW
    )
    cost_cw = nearest_safe_extent(
        table, heading, speed, threats, only, threat_test, horizon_s, -cw, CW
    )
    hold = np.bool_(False)  # H2: a defender of the escape set was already a threat
    for i in range(threats.shape[0]):
        if threats[i] and (only < 0 or i == only) and prev_threats[i]:
            hold = True
    if cost_ccw == np.inf and cost_cw == np.inf:  # 1(c)-4: every heading threatened
        delta = fallback_delta(table, heading, speed, threat_test, horizon_s, threats, only, work)
        if delta != 0.0:
            side = 1 if delta > 0.0 else -1
        else:
            side = choose_side(0.0, 0.0, prev_side, hold, 0.0)  # (no H2: switch 0)
        return wrap_angle(heading + delta), math.pi, -math.pi, side
    if avoid_all_known:  # 1(c)-13: extend the escape until safe from every known defender
        ext_ccw = nearest_safe_extent(
            table, heading, speed, known, WHOLE_SET, threat_test, horizon_s, cost_ccw, CCW
        )
        ext_cw = nearest_safe_extent(
            table, heading, speed, known, WHOLE_SET, threat_test, horizon_s, cost_cw, CW
        )
        if ext_ccw < np.inf or ext_cw < np.inf:  # else no safe heading: faithful rule
            cost_ccw = ext_ccw
            cost_cw = ext_cw
    side = choose_side(cost_ccw, cost_cw, prev_side, hold, side_switch_rad)
    delta = cost_ccw if side > 0 else -cost_cw
    return wrap_angle(heading + delta), min(cost_ccw, math.pi), -min(cost_cw, math.pi), side


@njit(cache=True)
def vo_decide(
    ax: float,
    ay: float,
    heading: float,
    speed: float,
    def_xy: np.ndarray,
    def_heading: np.ndarray,
    def_speed: np.ndarray,
    known: np.ndarray,
    threat_radius: float,
    goal_x: float,
    goal_y: float,
    max_turn_step_rad: float,
    threat_test: int,
    horizon_s: float,
    multi_mode: int,
    multi_factor: float,
    clear_margin_rad: float,
    side_switch_rad: float,
    lookahead: bool,
    avoid_all_known: bool,
    prev_side: int,
    prev_threats: np.ndarray,
    out_threats: np.ndarray,
) -> tuple[float, int, float, float, int]:
    """Desired heading of one attacker by the velocity-obstacle rule (SPEC 1.6, 1.7).

    Args: attacker position (km), heading (rad), speed (km/s); its estimates of the N
    defenders: ``def_xy`` (N, 2) km, ``def_heading`` (N,) rad, ``def_speed`` (N,) km/s,
    ``known`` (N,) bool; threat radius d (km); goal (km); the options of the module docstring;
    ``prev_side`` (+1 CCW, -1 CW, 0 none yet) and ``prev_threats`` (N,) bool from the previous
    step; ``out_threats`` (N,) bool, filled with T.

    Returns:
        (theta* in (-pi, pi] before the turn limit, case code, Delta+, Delta- (rad, NaN when
        no margins were used: NO_THREAT, MIDPOINT), side: the side turned, or ``prev_side``
        when no side was chosen).
    """
    table = np.empty((def_heading.shape[0], TABLE_COLS))
    work = work_array(def_heading.shape[0])
    flags = np.empty(def_heading.shape[0], np.bool_)
    no_memo = np.full((def_heading.shape[0] + 1, 3), np.nan)
    return _decide(
        table, work, flags, ax, ay, heading, speed, def_xy, def_heading, def_speed, known,
        threat_radius, goal_x, goal_y, max_turn_step_rad, threat_test, horizon_s, multi_mode,
        multi_factor, clear_margin_rad, side_switch_rad, lookahead, avoid_all_known, prev_side,
        prev_threats, out_threats, no_memo[0], no_memo[1:],
    )  # fmt: skip


@njit(cache=True, _nrt=False, forceinline=True)
def _decide(
    table: np.ndarray,
    work: np.ndarray,
    flags: np.ndarray,
    ax: float,
    ay: float,
    heading: float,
    speed: float,
    def_xy: np.ndarray,
    def_heading: np.ndarray,
    def_speed: np.ndarray,
    known: np.ndarray,
    threat_radius: float,
    goal_x: float,
    goal_y: float,
    max_turn_step_rad: float,
    threat_test: int,
    horizon_s: float,
    multi_mode: int,
    multi_factor: float,
    clear_margin_rad: float,
    side_switch_rad: float,
    lookahead: bool,
    avoid_all_known: bool,
    prev_side: int,
    prev_threats: np.ndarray,
    out_threats: np.ndarray,
    att_trig: np.ndarray,
    def_trig: np.ndarray,
) -> tuple[float, int, float, float, int]:
    """:func:`vo_decide` with scratch: ``table`` (N, TABLE_COLS) for ``defender_table``,
    ``work`` (``vo_fallback.work_array``) and ``flags`` (N,) bool; it allocates nothing.
    ``att_trig`` (3,) and ``def_trig`` (N, 3) are ``geom.cos_sin`` memos of the attacker's
    and the defenders' headings (NaN: none; they change no value, only save the work)."""
    if threat_test != THREAT_RAY and threat_test != THREAT_LINE:
        raise ValueError("threat_test must be THREAT_RAY (0) or THREAT_LINE (1)")
    if multi_mode != MULTI_FOUR_D and multi_mode != MULTI_UNION:
        raise ValueError("multi_mode must be MULTI_FOUR_D (0) or MULTI_UNION (1)")
    defender_table(
        ax, ay, speed, def_xy, def_heading, def_speed, known, threat_radius, table, def_trig
    )
    n_threats = threat_mask_table(
        table, heading, speed, known, threat_test, horizon_s, clear_margin_rad, prev_threats,
        out_threats, att_trig,
    )  # fmt: skip
    if n_threats == 0:
        goal = goal_heading(
            table, ax, ay, heading, speed, known, threat_test, horizon_s, clear_margin_rad,
            prev_threats, goal_x, goal_y, max_turn_step_rad, lookahead, flags, att_trig,
        )  # fmt: skip
        return goal, NO_THREAT, np.nan, np.nan, prev_side
    fill_phi(table, known if avoid_all_known else out_threats)  # the escape's lines of sight
    case = ONE_THREAT if n_threats == 1 else TWO_THREATS
    only = -1
    if n_threats >= 3:
        if multi_mode == MULTI_UNION:
            case = UNION_MANY
        else:  # MULTI_FOUR_D
            spread, nearest, mid = multi_threat_rule(
                ax, ay, heading, def_xy, out_threats, threat_radius, multi_factor
            )
            if spread:
                return mid, MIDPOINT, np.nan, np.nan, prev_side
            case = NEAREST_OF_MANY
            only = nearest
    new_heading, dplus, dminus, side = escape_heading(
        table, heading, speed, known, threat_test, horizon_s, side_switch_rad, avoid_all_known,
        prev_side, prev_threats, out_threats, only, work, clear_margin_rad, att_trig,
    )  # fmt: skip
    return new_heading, case, dplus, dminus, side
