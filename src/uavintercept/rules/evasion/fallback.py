"""The sampled fallback of the velocity-obstacle decision (SPEC 1(c)-4, 1.8; Numba).

When no heading is safe from the threat set, the attacker takes the sampled heading that
maximises min_i (alpha_i - gamma_i), with exact shortcuts that skip samples which provably
cannot win. The set is T (``only < 0``) or the single defender ``only``. Units: km, km/s, rad.

The rule (every sample in order 0, +h, -h, +2h, ..., +pi; a sample replaces the best so far
only when it beats it by more than ``FALLBACK_TIE_TOL_RAD``) is decided from fewer samples:

- a sample that cannot beat the best so far changes nothing, so it need not be evaluated;
- nor need a sample whose value is provably below L - ``REPLAY_BAND_RAD``, where L is the
  best value of any sample evaluated so far, in any order. Let M be the largest sample value.
  Leaving out samples below M - B changes the winner only through chains of records that
  each beat the last by at most about one tolerance, since a larger step is a record with or
  without them; such a chain climbs at most one tolerance per sample. With B = 2 x 720
  tolerances, no chain of at most 720 samples climbs from below M - B to within a tolerance
  of M, where the winner lies. So the rule over the samples that are left picks the same
  sample.

``fallback_delta`` first probes ``PROBE_STRIDE``-spaced samples round the circle and refines
round the best of them (``_probe_low``), so L is near M before the ordered pass starts; the
ordered pass then skips the samples whose clearance bound (``clearance_slope``) stays below
L - B, most of the way up to the best heading.
"""

from __future__ import annotations

import math

import numpy as np

from uavintercept.compile.jit import njit
from uavintercept.rules.evasion.vo_geometry import EPS_D_KM, T_DIST, T_HEADING, T_RHO, clearance_row
from uavintercept.rules.primitives import TWO_PI

FALLBACK_SAMPLES = 720  # sampler of 1(c)-4 / 1.8: 0.5 degree steps
FALLBACK_TIE_TOL_RAD = 1e-12  # clearances this close tie: the smaller |Delta| wins
# exact sample skipping in the fallback (see fallback_delta): bounds hold far beyond rounding
SKIP_MARGIN_RAD = 1e-9
SLOPE_RHO_GAP = 1e-3  # no slope bound for 0 < |1 - rho| <= this (|u_r| can get tiny)
SINGULAR_RAD = 1e-3  # rho = 1: no bound across headings this close to theta_i (u_r = 0)
WORK_ROWS = 8  # rows of the decision's float scratch (fallback_delta's bookkeeping)
# samples below the best value seen minus this cannot change the pick (module docstring)
REPLAY_BAND_RAD = 2 * FALLBACK_SAMPLES * FALLBACK_TIE_TOL_RAD
PROBE_STRIDE = 120  # samples between the probes of _probe_low (6 round the circle)


@njit(cache=True)
def work_array(n_defenders: int) -> np.ndarray:
    """Float scratch (WORK_ROWS, max(N, 2)) for one decision (``fallback_delta``)."""
    return np.empty((WORK_ROWS, max(n_defenders, 2)))


@njit(cache=True)
def clearance_slope(rho: float) -> float:
    """A bound on |d(alpha - gamma)/d theta_a| for a defender with speed ratio rho (rad/rad).

    u_r = v_a e(theta) - v_i e(theta_i) turns at |d psi/d theta| = |1 - rho c| /
    (1 + rho^2 - 2 rho c), c = cos(theta - theta_i), which is monotone in c: at most
    1 / |1 - rho|, and exactly 1/2 for rho = 1 (away from theta = theta_i, where u_r = 0).
    alpha is the angle between u_r and the fixed line of sight, so it changes no faster.
    Returns inf where no useful bound holds (rho within 1e-3 of 1, but not 1).
    """
    if rho == 1.0:
        return 0.5
    if abs(1.0 - rho) > SLOPE_RHO_GAP:
        return 1.0 / abs(1.0 - rho)
    return np.inf


@njit(cache=True)
def _side_reach(table, slope, ref_h, ref_d, ref_c, side, level) -> float:
    """Largest |Delta| on ``side`` up to which no sample's value can exceed ``level`` (-1: none).

    Defender i's clearance at a sample |Delta| further on the side than its last evaluated
    one is at most ref_c + slope (|Delta| - ref_d); the sample cannot count while that plus
    the margin stays <= level. For rho = 1 the bound stops short of the headings within
    ``SINGULAR_RAD`` of theta_i, where u_r vanishes.
    """
    out = -1.0
    for i in range(slope.shape[0]):
        c_ref = ref_c[side, i]
        if slope[i] == np.inf or math.isnan(c_ref):
            continue
        room = level - SKIP_MARGIN_RAD - c_ref
        if room < 0.0:
            continue
        reach = ref_d[side, i] + room / slope[i]
        if table[i, T_RHO] == 1.0:  # stop before the path comes near theta_i
            gap = table[i, T_HEADING] - ref_h[side, i]
            if side == 0:  # the side's headings decrease
                gap = -gap
            gap = gap % TWO_PI
            if gap <= SINGULAR_RAD or gap >= TWO_PI - SINGULAR_RAD:
                continue  # already near it
            reach = min(reach, ref_d[side, i] + gap - SINGULAR_RAD)
        out = max(out, reach)
    return out


@njit(cache=True)
def _sample_value(table, heading, speed, threat_test, horizon_s, threats, only, m, floor):
    """min_i (alpha_i - gamma_i) over the set at sample m (Delta = m h, rad), as the ordered
    pass computes it; once it drops below ``floor``, the (smaller) value so far."""
    h = heading + m * (TWO_PI / FALLBACK_SAMPLES)
    vx = speed * math.cos(h)
    vy = speed * math.sin(h)
    worst = math.pi
    for i in range(threats.shape[0]):
        if threats[i] and (only < 0 or i == only):
            worst = min(worst, clearance_row(vx, vy, speed, table, i, threat_test, horizon_s))
            if worst < floor:
                break
    return worst


@njit(cache=True)
def _wrap_sample(m: int) -> int:
    """The sample number (-FALLBACK_SAMPLES/2, FALLBACK_SAMPLES/2] of the heading m h."""
    half = FALLBACK_SAMPLES // 2
    return (m + half - 1) % FALLBACK_SAMPLES - half + 1


@njit(cache=True)
def _probe_low(table, heading, speed, threat_test, horizon_s, threats, only) -> float:
    """L: the best value of a few samples, a lower bound on the best sample value (rad).

    Samples every ``PROBE_STRIDE`` round the circle, then halving steps round the best one
    (a local climb): each value is that of a true sample, so L never exceeds the best.
    """
    low = -np.inf
    at = 0
    half = FALLBACK_SAMPLES // 2
    for m in range(-half + 1, half + 1, PROBE_STRIDE):
        v = _sample_value(table, heading, speed, threat_test, horizon_s, threats, only, m, low)
        if v > low:
            low = v
            at = m
    d = PROBE_STRIDE // 2
    while d >= 1:
        for m in (_wrap_sample(at - d), _wrap_sample(at + d)):
            v = _sample_value(table, heading, speed, threat_test, horizon_s, threats, only, m, low)
            if v > low:
                low = v
                at = m
                break
        d //= 2
    return low


@njit(cache=True)
def fallback_delta(
    table: np.ndarray,
    heading: float,
    speed: float,
    threat_test: int,
    horizon_s: float,
    threats: np.ndarray,
    only: int,
    work: np.ndarray,
) -> float:
    """Sampled Delta (rad) maximising min_i (alpha_i - gamma_i) over the set (1(c)-4, 1.8).

    Samples 0, +h, -h, +2h, ... +pi with h = 2 pi / FALLBACK_SAMPLES; the first best wins
    (within ``FALLBACK_TIE_TOL_RAD``), so ties go to the smaller |Delta|, CCW first.

    Exact shortcuts (the result is that of evaluating every sample, module docstring): a
    sample stops being evaluated once one clearance shows it cannot count, that is cannot
    beat the best so far, or lies below L - ``REPLAY_BAND_RAD`` (L from ``_probe_low``,
    raised by every record); and, without a horizon, samples are skipped while the last
    clearance computed for some defender on the same side, plus ``clearance_slope`` times
    the heading gap and a ``SKIP_MARGIN_RAD`` margin far above rounding, still cannot count
    (``_side_reach``). ``work`` is (WORK_ROWS, max(N, 2)) float64 scratch (``work_array``).
    """
    n = threats.shape[0]
    step = TWO_PI / FALLBACK_SAMPLES
    slope = work[0, :n]  # (work may be wider than n)
    for i in range(n):
        slope[i] = np.inf
    if horizon_s == np.inf:  # a finite horizon makes the clearance jump: no bound
        for i in range(n):
            if threats[i] and (only < 0 or i == only) and table[i, T_DIST] >= EPS_D_KM:
                slope[i] = clearance_slope(table[i, T_RHO])
    # per side (0: Delta <= 0, 1: Delta > 0), each defender's last evaluated sample: its
    # heading, |Delta| and clearance; samples with |Delta| <= reach[side] cannot count
    ref_h = work[1:3, :n]
    ref_d = work[3:5, :n]
    ref_c = work[5:7, :n]
    for side in range(2):
        for i in range(n):
            ref_h[side, i] = 0.0
            ref_d[side, i] = 0.0
            ref_c[side, i] = np.nan
    reach = work[7, :2]  # (needs n >= 2: WORK_ROWS x max(N, 2))
    reach[0] = -1.0
    reach[1] = -1.0
    floor = _probe_low(table, heading, speed, threat_test, horizon_s, threats, only)
    floor -= REPLAY_BAND_RAD  # samples below this cannot change the pick
    best = -np.inf
    best_delta = 0.0
    for k in range(FALLBACK_SAMPLES):
        m = (k + 1) // 2
        delta = m * step if k % 2 == 1 else -m * step
        side = k % 2
        if abs(delta) <= reach[side]:
            continue
        h = heading + delta
        vx = speed * math.cos(h)
        vy = speed * math.sin(h)
        worst = math.pi
        for i in range(n):
            if threats[i] and (only < 0 or i == only):
                c = clearance_row(vx, vy, speed, table, i, threat_test, horizon_s)
                ref_h[side, i] = h
                ref_d[side, i] = abs(delta)
                ref_c[side, i] = c
                worst = min(worst, c)
                if worst <= best + FALLBACK_TIE_TOL_RAD or worst < floor:
                    break  # worst only falls further: this sample cannot count
        if worst > best + FALLBACK_TIE_TOL_RAD and worst >= floor:
            best = worst
            best_delta = delta
            floor = max(floor, best - REPLAY_BAND_RAD)
            level = max(best + FALLBACK_TIE_TOL_RAD, floor)
            for other in range(2):  # a higher level reaches further on both sides
                reach[other] = max(
                    reach[other], _side_reach(table, slope, ref_h, ref_d, ref_c, other, level)
                )
        else:
            level = max(best + FALLBACK_TIE_TOL_RAD, floor)
            reach[side] = max(
                reach[side], _side_reach(table, slope, ref_h, ref_d, ref_c, side, level)
            )
    return best_delta
