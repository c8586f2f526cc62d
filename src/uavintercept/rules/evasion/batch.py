"""The velocity-obstacle decision for every attacker of every episode (``prange`` over B),
and the per-episode threat counters of protocol P1 (SPEC 6(c)-3)."""

from __future__ import annotations

import math

import numpy as np
from numba import njit, prange

from uavintercept.jit import PRANGE_ONLY
from uavintercept.rules.evasion.decide import NOT_DECIDED, _decide
from uavintercept.rules.evasion.fallback import WORK_ROWS
from uavintercept.rules.evasion.geometry import TABLE_COLS


@njit(cache=True, parallel=PRANGE_ONLY)
def vo_decide_batch(
    att_pos: np.ndarray,
    att_heading: np.ndarray,
    att_speed: np.ndarray,
    att_active: np.ndarray,
    def_pos: np.ndarray,
    def_heading: np.ndarray,
    def_speed: np.ndarray,
    known: np.ndarray,
    goal_xy: np.ndarray,
    threat_radius: float,
    max_turn_step_rad: np.ndarray,
    threat_test: int,
    horizon_s: float,
    multi_mode: int,
    multi_factor: float,
    clear_margin_rad: float,
    side_switch_rad: float,
    lookahead: bool,
    avoid_all_known: bool,
    prev_side: np.ndarray,
    prev_threats: np.ndarray,
    skip: np.ndarray,
):
    """:func:`vo_decide` for every attacker of every episode, ``prange`` over episodes.

    Shapes: ``att_pos`` (B, M, 2), ``att_heading`` (B, M), ``att_speed`` (M,), ``att_active``
    (B, M); attacker j's estimates of defender i: ``def_pos`` (B, M, N, 2), ``def_heading``
    (B, M, N), ``known`` (B, M, N); ``def_speed`` (N,); ``goal_xy`` (2,);
    ``max_turn_step_rad`` (M,); ``prev_side`` (B, M) int64; ``prev_threats`` (B, M, N) bool;
    ``skip`` (B,) bool.

    Returns:
        (heading (B, M), case (B, M) int64, threats (B, M, N) bool, dplus (B, M),
        dminus (B, M), side (B, M) int64). Skipped episodes and inactive attackers keep their
        heading, case NOT_DECIDED (-1), no threats, NaN margins and their ``prev_side``.
    """
    n_batch, n_att = att_heading.shape
    n_def = def_speed.shape[0]
    heading = att_heading.copy()
    case = np.full((n_batch, n_att), NOT_DECIDED, dtype=np.int64)
    threats = np.zeros((n_batch, n_att, n_def), dtype=np.bool_)
    dplus = np.full((n_batch, n_att), np.nan)
    dminus = np.full((n_batch, n_att), np.nan)
    side = prev_side.copy()
    tables = np.empty((n_batch, n_def, TABLE_COLS))
    works = np.empty((n_batch, WORK_ROWS, max(n_def, 2)))
    all_flags = np.empty((n_batch, n_def), np.bool_)
    att_trig = np.full((n_batch, n_att, 3), np.nan)  # (the loop keeps no memo)
    def_trig = np.full((n_batch, n_def, 3), np.nan)
    for pb in prange(n_batch):
        b = np.int64(pb)  # (prange's index is uint64 in the gufunc: one helper signature)
        if not skip[b]:
            vo_episode(
                b, att_pos, att_heading, att_speed, att_active, def_pos, def_heading,
                def_speed, known, goal_xy, threat_radius, max_turn_step_rad, threat_test,
                horizon_s, multi_mode, multi_factor, clear_margin_rad, side_switch_rad,
                lookahead, avoid_all_known, prev_side, prev_threats, tables[b], works[b],
                all_flags[b], heading, case, threats, dplus, dminus, side, att_trig, def_trig,
            )  # fmt: skip
    return heading, case, threats, dplus, dminus, side


@njit(cache=True, _nrt=False, forceinline=True)
def vo_episode(
    b, att_pos, att_heading, att_speed, att_active, def_pos, def_heading, def_speed, known,
    goal_xy, threat_radius, max_turn_step_rad, threat_test, horizon_s, multi_mode,
    multi_factor, clear_margin_rad, side_switch_rad, lookahead, avoid_all_known, prev_side,
    prev_threats, table, work, flags, heading, case, threats, dplus, dminus, side, att_trig,
    def_trig,
) -> None:  # fmt: skip
    """Row ``b`` of :func:`vo_decide_batch`, written into its outputs (reset first).

    Scratch (shared by the attackers, decided one after the other): ``table`` (N,
    TABLE_COLS), ``work`` (``vo_fallback.work_array``), ``flags``
    (N,) bool; ``threats`` must not be ``prev_threats``. ``att_trig`` (B, M, 3) and
    ``def_trig`` (B, N, 3): ``geom.cos_sin`` memos of the headings (NaN: none).
    """
    for j in range(att_heading.shape[1]):
        heading[b, j] = att_heading[b, j]
        case[b, j] = NOT_DECIDED
        dplus[b, j] = np.nan
        dminus[b, j] = np.nan
        side[b, j] = prev_side[b, j]
        for i in range(def_speed.shape[0]):
            threats[b, j, i] = False
        if not att_active[b, j]:
            continue
        h, c, dp, dm, s = _decide(
            table, work, flags, att_pos[b, j, 0], att_pos[b, j, 1], att_heading[b, j],
            att_speed[j], def_pos[b, j], def_heading[b, j], def_speed, known[b, j], threat_radius,
            goal_xy[0], goal_xy[1], max_turn_step_rad[j], threat_test, horizon_s,
            multi_mode, multi_factor, clear_margin_rad, side_switch_rad, lookahead,
            avoid_all_known, prev_side[b, j], prev_threats[b, j], threats[b, j], att_trig[b, j],
            def_trig[b],
        )  # fmt: skip
        heading[b, j] = h
        case[b, j] = c
        dplus[b, j] = dp
        dminus[b, j] = dm
        side[b, j] = s


@njit(cache=True)
def count_threats_batch(
    threats: np.ndarray,
    time_s: np.ndarray,
    steps_1: np.ndarray,
    steps_2: np.ndarray,
    steps_3: np.ndarray,
    first_evasion_s: np.ndarray,
) -> None:
    """Per-episode threat counters (SPEC 6(c)-3), updated in place.

    Args:
        threats: (B, M, N) bool, this step's threat sets T.
        time_s: (B,) the time of the step, s.
        steps_1, steps_2, steps_3: (B,) int64, steps in which some attacker had at least
            1, 2 and 3 threats.
        first_evasion_s: (B,) first time some attacker had a threat (nan: not yet).
    """
    for b in range(threats.shape[0]):
        count_threats_episode(b, threats, time_s[b], steps_1, steps_2, steps_3, first_evasion_s)


@njit(cache=True, _nrt=False, forceinline=True)
def count_threats_episode(
    b: int,
    threats: np.ndarray,
    time_s: float,
    steps_1: np.ndarray,
    steps_2: np.ndarray,
    steps_3: np.ndarray,
    first_evasion_s: np.ndarray,
) -> None:
    """Row ``b`` of :func:`count_threats_batch` (``time_s``: the episode's time, s)."""
    M, N = threats.shape[1], threats.shape[2]
    most = 0
    for j in range(M):
        n = 0
        for i in range(N):
            n += threats[b, j, i]
        most = max(most, n)
    steps_1[b] += most >= 1
    steps_2[b] += most >= 2
    steps_3[b] += most >= 3
    if math.isnan(first_evasion_s[b]) and most >= 1:
        first_evasion_s[b] = time_s
