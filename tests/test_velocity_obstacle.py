"""Velocity-obstacle evasion (SPEC §1): geometry, oracle agreement, rules, options, batch."""

from __future__ import annotations

import math

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from uavintercept.config.options import MultiThreat, ThreatTest
from uavintercept.rules.evasion import decide as vo
from uavintercept.rules.evasion.tangents import fill_candidates
from uavintercept.rules.evasion.vo import VOCase, vo_explain, vo_heading

from reference.batches import vo_decide_batch
from reference.vo_sampler import (
    angular_distance,
    minimal_safe_delta,
    sample_deltas,
    threat_grid,
    transitions,
    unsafe_grid,
)

V_KM_S = 0.3063
D_KM = 5.0
GOAL = np.array([40.0, 40.0])
K_SAMPLES = 3600
STEP_RAD = 2.0 * np.pi / K_SAMPLES


def explain(axy, heading, def_xy, def_heading, def_speed=V_KM_S, **opts):
    """vo_explain with the defaults of these tests (v = 0.3063 km/s, d = 5 km, goal O)."""
    return vo_explain(
        attacker_xy=np.asarray(axy, dtype=float),
        attacker_heading_rad=heading,
        attacker_speed=opts.pop("speed", V_KM_S),
        threats_xy=np.asarray(def_xy, dtype=float).reshape(-1, 2),
        threats_heading_rad=np.atleast_1d(np.asarray(def_heading, dtype=float)),
        threats_speed=def_speed,
        threat_radius=D_KM,
        goal_xy=opts.pop("goal_xy", GOAL),
        **opts,
    )


def collision_heading(axy, heading, dxy):
    """Equal-speed defender heading that makes u_r point straight at it (alpha = 0)."""
    phi = math.atan2(dxy[1] - axy[1], dxy[0] - axy[0])
    return 2.0 * phi - math.pi - heading


def random_geometries(rng, n, rho, dist_lo, dist_hi, n_def=1, toward=False):
    """Attacker (n, 2), heading (n,); defenders (n, n_def, 2), (n, n_def), speeds (n, n_def).

    Defenders lie mostly ahead; ``toward`` aims their headings roughly at the attacker.
    """
    axy = rng.uniform(0.0, 200.0, (n, 2))
    heading = rng.uniform(-np.pi, np.pi, n)
    dist = rng.uniform(dist_lo, dist_hi, (n, n_def))
    bearing = heading[:, None] + rng.normal(0.0, 0.5, (n, n_def))  # mostly ahead
    dxy = axy[:, None, :] + dist[..., None] * np.stack([np.cos(bearing), np.sin(bearing)], -1)
    dh = rng.uniform(-np.pi, np.pi, (n, n_def))
    if toward:
        dh = bearing + np.pi + rng.normal(0.0, 1.0, (n, n_def))
    return axy, heading, dxy, dh, np.full((n, n_def), rho * V_KM_S)


def decide_all(axy, heading, dxy, dh, ds, **opts):
    return [explain(axy[g], heading[g], dxy[g], dh[g], ds[g], **opts) for g in range(len(axy))]


def heading_grid(heading):
    return heading[:, None] + sample_deltas(K_SAMPLES)[None, :]


# --- SPEC 1.3: tangency --------------------------------------------------------------------


@pytest.mark.parametrize("rho", [0.5, 1.0, 1.5])
def test_corrected_relative_velocity_is_forward_tangent(rho):
    axy, heading, dxy, dh, ds = random_geometries(
        np.random.default_rng(1), 3000, rho, 6.0, 50.0, toward=True
    )
    checked = 0
    for g, res in enumerate(decide_all(axy, heading, dxy, dh, ds)):
        if res.case != VOCase.ONE_THREAT or (res.dplus_rad == np.pi and res.dminus_rad == -np.pi):
            continue  # no threat, or the sampled fallback (no tangent exists)
        p = dxy[g, 0] - axy[g]
        ur = V_KM_S * np.array([math.cos(res.heading_rad), math.sin(res.heading_rad)])
        ur -= ds[g, 0] * np.array([math.cos(dh[g, 0]), math.sin(dh[g, 0])])
        if np.hypot(*ur) < 1e-3 * V_KM_S:
            continue  # rho = 1 parallel-flight endpoint theta_i (u_r = 0): not a tangent
        d_min = abs(ur[0] * p[1] - ur[1] * p[0]) / np.hypot(*ur)
        assert abs(d_min - D_KM) <= 1e-9, (g, d_min)
        assert ur @ p > 0.0, g  # lambda > 0: the forward tangent
        checked += 1
    assert checked >= 600


# --- SPEC 1.8: closed-form endpoints against the sampler -----------------------------------


def _closed_form_candidates(axy, dxy, dh, ds, test):
    """(G, 9) all valid candidates C_i of SPEC 1.5, and (G, 9) the tangent ones only (NaN pad)."""
    n = len(axy)
    cand_all = np.full((n, 9), np.nan)
    cand_tan = np.full((n, 9), np.nan)
    buf = np.empty(9)
    for g in range(n):
        k = fill_candidates(*axy[g], *dxy[g], dh[g], ds[g], V_KM_S, D_KM, test, buf)
        cand_all[g, :k] = buf[:k]
        n_tan = k - 1 if ds[g] == V_KM_S else k  # rho == 1: theta_i is written last
        cand_tan[g, :n_tan] = buf[:n_tan]
    return cand_all, cand_tan


def _boundary_mismatches(rng, n, dist_lo, dist_hi, line):
    """Count sampled transitions far from every closed-form endpoint and vice versa."""
    axy, heading, dxy, dh, _ = random_geometries(rng, n, 1.0, dist_lo, dist_hi)
    dxy, dh = dxy[:, 0], dh[:, 0]
    ds = rng.choice([0.5, 1.0, 1.5], n) * V_KM_S
    test = vo.THREAT_LINE if line else vo.THREAT_RAY
    cand_all, cand_tan = _closed_form_candidates(axy, dxy, dh, ds, test)
    grid = heading_grid(heading)
    unsafe = threat_grid(axy, grid, np.full(n, V_KM_S), dxy, dh, ds, D_KM, line=line)
    mask, where = transitions(unsafe, grid)
    g_idx, k_idx = np.nonzero(mask)
    # (a) every sampled transition lies within one sample of a closed-form endpoint
    gap = np.nanmin(angular_distance(where[g_idx, k_idx][:, None], cand_all[g_idx]), axis=1)
    bad_a = int(np.sum(~(gap <= STEP_RAD)))
    # (b) every tangent endpoint is a sampled transition, unless two endpoints lie within two
    # samples of each other (the arc between them is narrower than the grid can resolve)
    n_trans = mask.sum(axis=1)
    trans = np.full((n, max(1, n_trans.max())), np.nan)
    order = np.argsort(~mask, axis=1, kind="stable")[:, : trans.shape[1]]
    trans[:] = np.where(np.arange(trans.shape[1]) < n_trans[:, None],
                        np.take_along_axis(where, order, axis=1), np.nan)  # fmt: skip
    pair = angular_distance(cand_tan[:, :, None], cand_all[:, None, :])
    crowded = np.nansum(pair <= 2.0 * STEP_RAD, axis=2) > 1  # itself plus another
    near = np.min(np.nan_to_num(angular_distance(cand_tan[:, :, None], trans[:, None, :]),
                                nan=np.inf), axis=2)  # fmt: skip
    checkable = ~np.isnan(cand_tan) & ~crowded
    bad_b = int(np.sum(checkable & ~(near <= STEP_RAD)))
    return bad_a, bad_b, int(np.sum(n_trans > 0)), int(checkable.sum())


def test_endpoints_coincide_with_sampled_transitions():
    """SPEC 1.8 on 10,000 ray-test geometries (rho in {0.5, 1, 1.5}, inside and outside d)."""
    rng = np.random.default_rng(2)
    totals = np.zeros(4, dtype=int)
    for _ in range(10):
        totals += _boundary_mismatches(rng, 1000, 0.5 * D_KM, 12.0 * D_KM, line=False)
    bad_a, bad_b, with_transitions, checked = totals
    assert bad_a == 0 and bad_b == 0, totals
    assert with_transitions >= 6000 and checked >= 12000, totals


def test_line_test_endpoints_coincide_with_sampled_transitions():
    """The line test's threatened set is bounded by the tangents of both halves of line l."""
    rng = np.random.default_rng(3)
    bad_a, bad_b, with_transitions, checked = _boundary_mismatches(
        rng, 2000, 1.05 * D_KM, 12.0 * D_KM, line=True
    )
    assert bad_a == 0 and bad_b == 0
    assert with_transitions >= 1500 and checked >= 4000


# --- SPEC 1.6: the smallest safe change ---------------------------------------------------


def _assert_minimal_and_safe(axy, heading, dxy, dh, ds, results):
    """The chosen heading is safe against T; no sampled heading with smaller |dtheta| is."""
    n = len(results)
    threats = np.array([r.threats for r in results])
    big = np.array([1e6, 1e6])
    dxy_t = np.where(threats[..., None], dxy, big)  # non-threats moved far away
    deltas = sample_deltas(K_SAMPLES)
    unsafe = unsafe_grid(axy, heading_grid(heading), np.full(n, V_KM_S), dxy_t, dh, ds, D_KM)
    best = minimal_safe_delta(unsafe, deltas)
    chosen = np.array([(r.heading_rad - h + np.pi) % (2 * np.pi) - np.pi
                       for r, h in zip(results, heading, strict=True)])  # fmt: skip
    has_safe = ~np.isnan(best)
    nudged = heading + chosen + 1e-7 * np.sign(chosen)  # just beyond the tangent
    unsafe_chosen = unsafe_grid(axy, nudged[:, None], np.full(n, V_KM_S), dxy_t, dh, ds, D_KM)
    assert not unsafe_chosen[has_safe, 0].any()
    assert np.all(np.abs(best[has_safe]) >= np.abs(chosen[has_safe]) - 1e-9)
    assert np.all(np.abs(chosen[has_safe]) <= np.abs(best[has_safe]) + STEP_RAD)
    return int(has_safe.sum())


def test_one_threat_choice_is_the_smallest_safe_change():
    rng = np.random.default_rng(4)
    for rho in (0.5, 1.0, 1.5):
        axy, heading, dxy, dh, ds = random_geometries(rng, 1500, rho, 0.5 * D_KM, 40.0, toward=True)
        results = decide_all(axy, heading, dxy, dh, ds)
        keep = np.array([r.case == VOCase.ONE_THREAT for r in results])
        args = (axy[keep], heading[keep], dxy[keep], dh[keep], ds[keep])
        assert (
            _assert_minimal_and_safe(*args, [r for r, k in zip(results, keep, strict=True) if k])
            >= 300
        )


def test_two_threat_union_is_the_smallest_safe_change():
    rng = np.random.default_rng(5)
    axy, heading, dxy, dh, ds = random_geometries(
        rng, 4000, 1.0, 0.8 * D_KM, 40.0, n_def=2, toward=True
    )
    ds[:, 1] *= rng.choice([0.5, 1.0, 1.5], 4000)
    results = decide_all(axy, heading, dxy, dh, ds)
    keep = np.array([r.case == VOCase.TWO_THREATS for r in results])
    args = (axy[keep], heading[keep], dxy[keep], dh[keep], ds[keep])
    assert (
        _assert_minimal_and_safe(*args, [r for r, k in zip(results, keep, strict=True) if k]) >= 400
    )


def test_two_threat_margins_are_the_seed_union_of_one_threat_margins():
    """SPEC 1.6: Delta+ = max_i Delta_i+, Delta- = min_i Delta_i- (same side: the larger
    change; opposite sides: each obstacle's far tangent, the smaller one wins)."""
    rng = np.random.default_rng(6)
    axy, heading, dxy, dh, ds = random_geometries(rng, 3000, 1.0, 6.0, 40.0, n_def=2, toward=True)
    ds[:, 1] *= rng.choice([0.5, 1.0], 3000)
    checked = 0
    for g in range(3000):
        both = explain(axy[g], heading[g], dxy[g], dh[g], ds[g])
        if both.case != VOCase.TWO_THREATS:
            continue
        one = [explain(axy[g], heading[g], dxy[g, i], dh[g, i], ds[g, i]) for i in range(2)]
        assert both.dplus_rad == max(r.dplus_rad for r in one)
        assert both.dminus_rad == min(r.dminus_rad for r in one)
        pick = both.dplus_rad if both.dplus_rad <= -both.dminus_rad else both.dminus_rad
        assert angular_distance(both.heading_rad, heading[g] + pick) < 1e-12
        checked += 1
    assert checked >= 300


# --- SPEC 1(c)-8: the worked example ------------------------------------------------------


def test_spec_example_minimal_escape_is_ccw():
    """Defender at the origin heading +x, attacker at (20, 0) heading 190 deg, d = 5 km."""
    res = explain([20.0, 0.0], math.radians(190.0), [0.0, 0.0], 0.0)
    assert res.case == VOCase.ONE_THREAT and res.side == 1
    assert math.degrees(res.dplus_rad) == pytest.approx(18.955, abs=5e-3)  # CCW +18.96
    assert math.degrees(res.dminus_rad) == pytest.approx(-38.955, abs=5e-3)  # CW -38.96
    # closed form of SPEC 1.3: theta = 2 psi + pi - theta_i with psi = pi +- arcsin(1/4)
    gamma = math.asin(0.25)
    # (wrapped: pi + 2 gamma and pi - 2 gamma), i.e. Delta = +-2 gamma - 10 deg
    assert math.degrees(res.dplus_rad) == pytest.approx(math.degrees(2 * gamma) - 10.0)
    assert math.degrees(res.dminus_rad) == pytest.approx(-math.degrees(2 * gamma) - 10.0)
    heading, case = vo_heading(
        attacker_xy=np.array([20.0, 0.0]), attacker_heading_rad=math.radians(190.0),
        attacker_speed=V_KM_S, threats_xy=np.zeros((1, 2)), threats_heading_rad=np.zeros(1),
        threats_speed=V_KM_S, threat_radius=D_KM, goal_xy=GOAL,
    )  # fmt: skip
    assert case == VOCase.ONE_THREAT
    assert math.degrees(heading) == pytest.approx(190.0 + 18.955 - 360.0, abs=5e-3)


# --- SPEC 1.6: three or more threats ------------------------------------------------------


def _on_collision(axy, heading, positions):
    """Equal-speed defenders at ``positions`` (n, 2), each heading so that alpha = 0."""
    positions = np.asarray(positions, dtype=float)
    return positions, np.array([collision_heading(axy, heading, p) for p in positions])


def test_many_threats_within_factor_d_avoid_the_nearest():
    axy, heading = np.zeros(2), 0.0
    pos, dh = _on_collision(axy, heading, [[30.0, 4.0], [22.0, -3.0], [35.0, -6.0]])
    res = explain(axy, heading, pos, dh)
    assert res.case == VOCase.NEAREST_OF_MANY and res.threats.all()
    nearest = explain(axy, heading, pos[1], dh[1])  # index 1 is the nearest
    assert nearest.case == VOCase.ONE_THREAT
    assert res.heading_rad == nearest.heading_rad
    assert (res.dplus_rad, res.dminus_rad) == (nearest.dplus_rad, nearest.dminus_rad)


def test_many_threats_beyond_factor_d_fly_to_the_farthest_pair_midpoint():
    axy, heading = np.array([10.0, 5.0]), 0.3
    pos, dh = _on_collision(axy, heading, [[40.0, 20.0], [70.0, 10.0], [45.0, 45.0]])
    res = explain(axy, heading, pos, dh)
    assert res.case == VOCase.MIDPOINT and res.threats.all()
    far = max((np.hypot(*(pos[i] - pos[j])), i, j) for i in range(3) for j in range(i + 1, 3))
    mid = 0.5 * (pos[far[1]] + pos[far[2]])
    assert res.heading_rad == pytest.approx(math.atan2(mid[1] - axy[1], mid[0] - axy[0]))
    assert np.isnan(res.dplus_rad) and np.isnan(res.dminus_rad)


def test_multi_factor_is_respected():
    axy, heading = np.zeros(2), 0.0
    pos, dh = _on_collision(axy, heading, [[30.0, 4.0], [22.0, -3.0], [40.0, -6.0]])
    spread_km = max(np.hypot(*(pos[i] - pos[j])) for i in range(3) for j in range(3))
    factor = spread_km / D_KM
    assert explain(axy, heading, pos, dh, multi_factor=factor * 1.01).case == (
        VOCase.NEAREST_OF_MANY
    )
    assert explain(axy, heading, pos, dh, multi_factor=factor * 0.99).case == VOCase.MIDPOINT
    assert explain(axy, heading, pos, dh).case == VOCase.NEAREST_OF_MANY  # 4d = 20 > 18.9


def test_farthest_pair_tie_goes_to_the_lowest_index_pair():
    axy, heading = np.array([20.0, -60.0]), math.pi / 2
    pos, dh = _on_collision(axy, heading, [[0.0, 0.0], [40.0, 0.0], [20.0, 40.0]])
    res = explain(axy, heading, pos, dh)  # |02| == |12| > |01|: pair (0, 2) wins
    assert res.case == VOCase.MIDPOINT
    assert res.heading_rad == pytest.approx(math.atan2(20.0 - axy[1], 10.0 - axy[0]))


def test_union_mode_escapes_every_threat_minimally():
    rng = np.random.default_rng(7)
    axy, heading, dxy, dh, ds = random_geometries(rng, 3000, 1.0, 6.0, 40.0, n_def=3, toward=True)
    results = decide_all(axy, heading, dxy, dh, ds, multi_threat=MultiThreat.UNION)
    keep = np.array([r.case == VOCase.UNION_MANY for r in results])
    assert all(r.case != VOCase.MIDPOINT and r.case != VOCase.NEAREST_OF_MANY for r in results)
    args = (axy[keep], heading[keep], dxy[keep], dh[keep], ds[keep])
    kept = [r for r, k in zip(results, keep, strict=True) if k]
    assert _assert_minimal_and_safe(*args, kept) >= 50


# --- degenerate geometry -----------------------------------------------------------------


def _relative(heading, def_heading, def_speed=V_KM_S):
    return V_KM_S * np.array([math.cos(heading), math.sin(heading)]) - def_speed * np.array(
        [math.cos(def_heading), math.sin(def_heading)]
    )


@pytest.mark.parametrize("def_xy", [[3.0, 1.0], [5.0, 0.0], [0.5, -2.0]])
def test_inside_the_threat_circle_escapes_perpendicular_to_the_line_of_sight(def_xy):
    """D <= d: gamma = pi/2; the escape makes u_r perpendicular to p (or zero), SPEC 1(c)-3."""
    res = explain([0.0, 0.0], 0.0, def_xy, math.pi / 2)
    assert res.case == VOCase.ONE_THREAT and np.isfinite(res.heading_rad)
    ur = _relative(res.heading_rad, math.pi / 2)
    p = np.asarray(def_xy)
    assert abs(ur @ p) <= 1e-9 * np.hypot(*p) * V_KM_S


def test_head_on_inside_the_circle_flies_parallel():
    """Equal speeds, head-on, D < d: no tangent is reachable; theta_i (u_r = 0) is the exit."""
    res = explain([0.0, 0.0], 0.0, [3.0, 0.0], math.pi)
    assert res.case == VOCase.ONE_THREAT
    assert angular_distance(res.heading_rad, math.pi) < 1e-9


def test_zero_relative_velocity_is_no_threat():
    res = explain([0.0, 0.0], 0.0, [10.0, 0.0], 0.0)
    assert res.case == VOCase.NO_THREAT and not res.threats.any()
    assert res.heading_rad == pytest.approx(math.atan2(40.0, 40.0))


def test_coincident_positions_are_no_threat():
    res = explain([7.0, 3.0], 0.4, [7.0, 3.0], math.pi)
    assert res.case == VOCase.NO_THREAT and not res.threats.any()
    assert res.heading_rad == pytest.approx(math.atan2(37.0, 33.0))


def test_defender_flying_away_bounds_the_arc_at_its_own_heading():
    """SPEC 1.3/1(c)-4: cos(psi+ - theta_i) > 0, so the CCW end is theta_i (parallel flight)."""
    heading, def_heading = math.radians(80.0), math.radians(100.0)
    res = explain([0.0, 0.0], heading, [20.0, 0.0], def_heading)
    gamma = math.asin(D_KM / 20.0)
    assert res.case == VOCase.ONE_THREAT and res.side == 1
    assert res.dplus_rad == pytest.approx(math.radians(20.0))
    assert res.dminus_rad == pytest.approx(-2.0 * gamma + math.radians(80.0 - 100.0 + 20.0) - 0)
    assert res.heading_rad == pytest.approx(def_heading, abs=1e-12)
    assert np.hypot(*_relative(res.heading_rad, def_heading)) < 1e-12


@pytest.mark.parametrize(("prev_side", "side"), [(0, 1), (1, 1), (-1, -1)])
def test_ties_keep_the_previous_side_and_start_ccw(prev_side, side):
    res = explain([0.0, 0.0], 0.0, [20.0, 0.0], math.pi, prev_side=prev_side)
    two_gamma = 2.0 * math.asin(D_KM / 20.0)
    assert res.dplus_rad == pytest.approx(-res.dminus_rad, abs=1e-14)
    assert res.side == side
    assert res.heading_rad == pytest.approx(side * two_gamma)


def test_faster_defender_threatening_every_heading_uses_the_sampled_fallback():
    """rho = 1.5, D = 6 km: u_r stays within 41.8 deg of the LOS < gamma = 56.4 deg."""
    res = explain([0.0, 0.0], 0.0, [6.0, 0.0], math.pi, def_speed=1.5 * V_KM_S)
    assert res.case == VOCase.ONE_THREAT
    assert (res.dplus_rad, res.dminus_rad) == (math.pi, -math.pi)
    deltas = sample_deltas(K_SAMPLES)
    ur_x = V_KM_S * np.cos(deltas) + 1.5 * V_KM_S
    alpha = np.abs(np.arctan2(V_KM_S * np.sin(deltas), ur_x))
    best = deltas[np.isclose(alpha, alpha.max(), atol=1e-12)]  # +-131.8 deg
    assert np.min(angular_distance(res.heading_rad, best)) <= 2 * np.pi / 720
    assert res.heading_rad > 0  # symmetric tie: CCW first


# --- options: threat test, horizon, H1, H2, H3, avoid_all_known ---------------------------


def test_line_threat_test_flags_a_defender_behind_and_clears_the_whole_line():
    axy, def_xy = [0.0, 0.0], np.array([-10.0, 1.0])  # fixed obstacle behind
    assert explain(axy, 0.0, def_xy, 0.0, def_speed=0.0).case == VOCase.NO_THREAT
    res = explain(axy, 0.0, def_xy, 0.0, def_speed=0.0, threat_test=ThreatTest.LINE)
    assert res.case == VOCase.ONE_THREAT
    phi, dist = math.atan2(1.0, -10.0), math.hypot(10.0, 1.0)
    gamma = math.asin(D_KM / dist)
    assert angular_distance(res.heading_rad, phi + gamma - math.pi) < 1e-12  # +24.1 deg
    e = np.array([math.cos(res.heading_rad), math.sin(res.heading_rad)])
    assert abs(e[0] * def_xy[1] - e[1] * def_xy[0]) >= D_KM - 1e-9  # d_min >= d


def test_horizon_ignores_late_closest_approach():
    t_star = 60.0 * 2 * V_KM_S / (2 * V_KM_S) ** 2  # head-on at 60 km: 97.9 s
    args = ([0.0, 0.0], 0.0, [60.0, 0.0], math.pi)
    assert explain(*args).case == VOCase.ONE_THREAT
    assert explain(*args, horizon_s=0.5 * t_star).case == VOCase.NO_THREAT
    assert explain(*args, horizon_s=1.5 * t_star).case == VOCase.ONE_THREAT


def _fixed_at(bearing_rad, dist_km=20.0):
    return [dist_km * math.cos(bearing_rad), dist_km * math.sin(bearing_rad)]


def test_h1_clear_margin_holds_heading_until_clear_by_the_margin():
    gamma = math.asin(D_KM / 20.0)
    near = _fixed_at(gamma + math.radians(0.5))  # just outside the cone
    opts = {"def_speed": 0.0, "goal_xy": np.array([0.0, 100.0])}
    assert explain([0, 0], 0.0, near, 0.0, **opts).case == VOCase.NO_THREAT
    held = explain([0, 0], 0.0, near, 0.0, prev_threats=[True],
                   clear_margin_rad=math.radians(1.0), **opts)  # fmt: skip
    assert held.case == VOCase.ONE_THREAT and held.threats.all() and held.heading_rad == 0.0
    fresh = explain([0, 0], 0.0, near, 0.0, prev_threats=[False],
                    clear_margin_rad=math.radians(1.0), **opts)  # fmt: skip
    assert fresh.case == VOCase.NO_THREAT  # the margin applies only to previous threats
    far = _fixed_at(gamma + math.radians(1.5))
    clear = explain([0, 0], 0.0, far, 0.0, prev_threats=[True],
                    clear_margin_rad=math.radians(1.0), **opts)  # fmt: skip
    assert clear.case == VOCase.NO_THREAT and clear.heading_rad == pytest.approx(math.pi / 2)


@pytest.mark.parametrize(
    ("switch_deg", "prev_threat", "side"),
    [(0.0, True, 1), (10.0, True, -1), (3.0, True, 1), (10.0, False, 1), (math.inf, True, -1)],
)
def test_h2_side_switch_keeps_the_previous_side(switch_deg, prev_threat, side):
    """CCW is 5 deg cheaper than CW; prev_side is CW."""
    gamma = math.asin(D_KM / 20.0)
    res = explain([0, 0], math.radians(2.5), _fixed_at(0.0), 0.0, def_speed=0.0, prev_side=-1,
                  prev_threats=[prev_threat], side_switch_rad=math.radians(switch_deg))  # fmt: skip
    assert res.side == side
    assert res.heading_rad == pytest.approx(side * gamma)


@pytest.mark.parametrize(("lookahead", "step_deg", "holds"), [(False, 5, False), (True, 5, True),
                                                              (True, 1, False)])  # fmt: skip
def test_h3_lookahead_holds_heading_before_reentering_a_cone(lookahead, step_deg, holds):
    gamma = math.asin(D_KM / 20.0)
    heading = gamma + math.radians(2.0)  # 2 deg outside the cone; goal straight south
    res = explain([0, 0], heading, _fixed_at(0.0), 0.0, def_speed=0.0,
                  goal_xy=np.array([0.0, -100.0]), lookahead=lookahead,
                  max_turn_step_rad=math.radians(step_deg))  # fmt: skip
    assert res.case == VOCase.NO_THREAT
    assert res.heading_rad == pytest.approx(heading if holds else -math.pi / 2)


def _unsafe_for(axy, heading, def_xy, def_speed):
    def_xy = np.asarray(def_xy, dtype=float).reshape(-1, 2)
    n = def_xy.shape[0]
    return [
        bool(threat_grid(np.asarray([axy], float), np.array([[heading]]), np.array([V_KM_S]),
                         def_xy[i : i + 1], np.zeros(1), np.full(1, def_speed), D_KM)[0, 0])
        for i in range(n)
    ]  # fmt: skip


def test_avoid_all_known_keeps_clear_of_non_threatening_cones():
    axy = [0.0, 0.0]
    pos = [_fixed_at(math.radians(1.0)), _fixed_at(math.radians(-25.0))]
    faithful = explain(axy, 0.0, pos, [0.0, 0.0], def_speed=0.0)
    assert faithful.threats.tolist() == [True, False] and faithful.side == -1
    nudged = faithful.heading_rad - 1e-7
    assert _unsafe_for(axy, nudged, pos, 0.0) == [False, True]  # escaped into the 2nd cone
    safe = explain(axy, 0.0, pos, [0.0, 0.0], def_speed=0.0, avoid_all_known=True)
    assert safe.side == 1
    assert safe.heading_rad == pytest.approx(math.radians(1.0) + math.asin(D_KM / 20.0))
    assert _unsafe_for(axy, safe.heading_rad + 1e-7, pos, 0.0) == [False, False]


def test_avoid_all_known_without_a_safe_heading_falls_back_to_the_faithful_rule():
    ring = [_fixed_at(k * math.pi / 4, 8.0) for k in range(8)]  # cones cover every heading
    faithful = explain([0, 0], 0.0, ring, np.zeros(8), def_speed=0.0)
    assert faithful.case == VOCase.ONE_THREAT
    safe = explain([0, 0], 0.0, ring, np.zeros(8), def_speed=0.0, avoid_all_known=True)
    assert (safe.heading_rad, safe.case, safe.side) == (
        faithful.heading_rad,
        faithful.case,
        faithful.side,
    )


# --- batch kernel == scalar path ------------------------------------------------------------


def _batch_case(rng, n_batch, n_att, n_def):
    att_pos = rng.uniform(20.0, 60.0, (n_batch, n_att, 2))
    att_heading = rng.uniform(-4.0, 4.0, (n_batch, n_att))
    ahead = (
        att_pos[:, :, None, :]
        + rng.uniform(3.0, 30.0, (n_batch, n_att, n_def, 1))
        * np.stack([np.cos(att_heading), np.sin(att_heading)], -1)[:, :, None, :]
    )
    def_pos = ahead + rng.normal(0.0, 4.0, ahead.shape)
    bearing = np.arctan2(def_pos[..., 1] - att_pos[:, :, None, 1],
                         def_pos[..., 0] - att_pos[:, :, None, 0])  # fmt: skip
    def_heading = bearing + np.pi + rng.normal(0.0, 0.7, bearing.shape)
    return {
        "att_pos": att_pos,
        "att_heading": att_heading,
        "att_speed": rng.uniform(0.25, 0.35, n_att),
        "att_active": rng.random((n_batch, n_att)) < 0.85,
        "def_pos": def_pos,
        "def_heading": def_heading,
        "def_speed": np.where(rng.random(n_def) < 0.5, 0.3, rng.uniform(0.1, 0.5, n_def)),
        "known": rng.random((n_batch, n_att, n_def)) < 0.85,
        "goal_xy": np.array([40.0, 40.0]),
        "max_turn_step_rad": np.full(n_att, math.radians(5.0)),
        "prev_side": rng.integers(-1, 2, (n_batch, n_att)).astype(np.int64),
        "prev_threats": rng.random((n_batch, n_att, n_def)) < 0.3,
        "skip": rng.random(n_batch) < 0.1,
    }


OPTION_SETS = [
    (vo.THREAT_RAY, np.inf, vo.MULTI_FOUR_D, 4.0, 0.0, 0.0, False, False),
    (vo.THREAT_LINE, 60.0, vo.MULTI_UNION, 4.0, 0.02, 0.17, True, True),
    (vo.THREAT_RAY, np.inf, vo.MULTI_FOUR_D, 1.0, 0.02, np.inf, True, True),
]


@pytest.mark.parametrize("options", OPTION_SETS)
def test_batch_kernel_equals_scalar_path(options):
    c = _batch_case(np.random.default_rng(8), 40, 3, 5)
    test, horizon, multi, factor, margin, switch, look, avoid = options
    out = vo_decide_batch(
        c["att_pos"], c["att_heading"], c["att_speed"], c["att_active"], c["def_pos"],
        c["def_heading"], c["def_speed"], c["known"], c["goal_xy"], D_KM,
        c["max_turn_step_rad"], test, horizon, multi, factor, margin, switch, look, avoid,
        c["prev_side"], c["prev_threats"], c["skip"],
    )  # fmt: skip
    heading, case, threats, dplus, dminus, side = out
    seen = set()
    for b in range(40):
        for j in range(3):
            if c["skip"][b] or not c["att_active"][b, j]:
                assert case[b, j] == vo.NOT_DECIDED and heading[b, j] == c["att_heading"][b, j]
                assert not threats[b, j].any() and side[b, j] == c["prev_side"][b, j]
                continue
            mask = np.zeros(5, dtype=np.bool_)
            ref = vo.vo_decide(
                c["att_pos"][b, j, 0], c["att_pos"][b, j, 1], c["att_heading"][b, j],
                c["att_speed"][j], c["def_pos"][b, j], c["def_heading"][b, j], c["def_speed"],
                c["known"][b, j], D_KM, 40.0, 40.0, math.radians(5.0), test, horizon, multi,
                factor, margin, switch, look, avoid, c["prev_side"][b, j],
                c["prev_threats"][b, j], mask,
            )  # fmt: skip
            got = (heading[b, j], case[b, j], dplus[b, j], dminus[b, j], side[b, j])
            np.testing.assert_array_equal(np.array(got, dtype=float), np.array(ref, dtype=float))
            np.testing.assert_array_equal(threats[b, j], mask)
            seen.add(int(case[b, j]))
    assert {vo.NO_THREAT, vo.ONE_THREAT, vo.TWO_THREATS} <= seen
    assert len(seen & {vo.NEAREST_OF_MANY, vo.MIDPOINT, vo.UNION_MANY}) >= 1


def test_kernel_rejects_unknown_mode_codes():
    args = [0.0, 0.0, 0.0, V_KM_S, np.array([[10.0, 0.0]]), np.array([math.pi]),
            np.array([V_KM_S]), np.ones(1, np.bool_), D_KM, 40.0, 40.0, 0.1, 0, np.inf, 0, 4.0,
            0.0, 0.0, False, False, 0, np.zeros(1, np.bool_), np.zeros(1, np.bool_)]  # fmt: skip
    bad_test = list(args)
    bad_test[12] = 2
    with pytest.raises(ValueError, match="threat_test"):
        vo.vo_decide(*bad_test)
    many = list(args)
    many[4] = np.array([[10.0, 0.0], [12.0, 0.5], [14.0, -0.5]])
    many[5], many[6] = np.full(3, math.pi), np.full(3, V_KM_S)
    many[7], many[21], many[22] = np.ones(3, np.bool_), np.zeros(3, np.bool_), np.zeros(3, np.bool_)
    many[14] = 7
    with pytest.raises(ValueError, match="multi_mode"):
        vo.vo_decide(*many)


# --- public wrapper: properties and validation ------------------------------------------------


@settings(max_examples=150, deadline=None)
@given(
    st.lists(st.tuples(st.floats(-30, 30), st.floats(-30, 30), st.floats(-7, 7),
                       st.sampled_from([0.0, 0.5, 1.0, 1.5])), min_size=0, max_size=5),
    st.floats(-7, 7), st.sampled_from(list(ThreatTest)), st.sampled_from(list(MultiThreat)),
    st.booleans(), st.integers(-1, 1),
)  # fmt: skip
def test_heading_is_always_a_finite_angle_in_the_half_open_interval(
    defenders, heading, test, multi, avoid, prev_side
):
    pos = np.array([[x, y] for x, y, _, _ in defenders]).reshape(-1, 2)
    res = explain([0.0, 0.0], heading, pos, [h for _, _, h, _ in defenders],
                  def_speed=np.array([r * V_KM_S for *_, r in defenders]), threat_test=test,
                  multi_threat=multi, avoid_all_known=avoid, prev_side=prev_side,
                  lookahead=True, max_turn_step_rad=0.1, clear_margin_rad=0.01,
                  prev_threats=np.ones(len(defenders), bool))  # fmt: skip
    assert np.isfinite(res.heading_rad) and -np.pi < res.heading_rad <= np.pi
    assert res.side in (-1, 1) or (res.side == prev_side and res.case in (0, 4))
    has_margins = res.case not in (VOCase.NO_THREAT, VOCase.MIDPOINT)
    assert np.isfinite(res.dplus_rad) == has_margins and np.isfinite(res.dminus_rad) == has_margins


GOOD = {
    "attacker_xy": np.array([0.0, 0.0]),
    "attacker_heading_rad": 0.0,
    "attacker_speed": V_KM_S,
    "threats_xy": np.array([[20.0, 0.0]]),
    "threats_heading_rad": np.array([math.pi]),
    "threats_speed": V_KM_S,
    "threat_radius": D_KM,
    "goal_xy": GOAL,
}


@pytest.mark.parametrize(
    ("name", "value", "message"),
    [
        ("attacker_xy", np.zeros(3), r"attacker_xy must have shape \(2\); got shape \(3,\)"),
        ("attacker_heading_rad", math.nan, "attacker_heading_rad must be a finite number"),
        ("attacker_speed", 0.0, "attacker_speed must be > 0.0; got 0.0"),
        ("attacker_speed", "fast", "attacker_speed must be a real number"),
        ("threats_xy", np.zeros((1, 3)), r"threats_xy must have shape \(N, 2\)"),
        ("threats_xy", [["a", "b"]], "threats_xy must be numeric"),
        ("multi_threat", True, "multi_threat must be one of"),
        ("threats_xy", [[math.inf, 0.0]], "threats_xy must be finite"),
        ("threats_heading_rad", np.zeros(2), r"threats_heading_rad must have shape \(1\)"),
        ("threats_speed", -0.1, "threats_speed must be >= 0 km/s"),
        ("threats_speed", np.ones(3), r"threats_speed must have shape \(1\)"),
        ("threat_radius", -5.0, "threat_radius must be > 0.0; got -5.0"),
        ("goal_xy", [math.nan, 0.0], "goal_xy must be finite"),
        ("multi_factor", 0.0, "multi_factor must be > 0.0"),
        ("threat_test", "cone", "threat_test must be one of 'ray', 'line'; got 'cone'"),
        ("multi_threat", 3, "multi_threat must be one of 'four_d_rule', 'union'"),
        ("horizon_s", 0.0, "horizon_s must be > 0.0"),
        ("horizon_s", -math.inf, "horizon_s must be a finite number or \\+inf"),
        ("clear_margin_rad", -0.1, "clear_margin_rad must be >= 0.0"),
        ("clear_margin_rad", 2.0, "clear_margin_rad must be < 1.57"),
        ("side_switch_rad", -1.0, "side_switch_rad must be >= 0.0"),
        ("lookahead", 1, "lookahead must be True or False; got 1"),
        ("avoid_all_known", "yes", "avoid_all_known must be True or False"),
        ("max_turn_step_rad", 4.0, "max_turn_step_rad must be <= pi"),
        ("prev_side", 2, "prev_side must be -1, 0 or \\+1; got 2"),
        ("prev_threats", [True, False], r"prev_threats must be a \(N,\) = \(1,\) bool mask"),
    ],
)
def test_vo_heading_rejects_bad_input_naming_the_argument(name, value, message):
    with pytest.raises(ValueError, match=message):
        vo_heading(**{**GOOD, name: value})


def test_lookahead_requires_the_turn_step():
    with pytest.raises(ValueError, match="max_turn_step_rad is required when lookahead=True"):
        vo_heading(**GOOD, lookahead=True)


def test_vo_heading_accepts_per_defender_speeds_and_no_defenders():
    heading, case = vo_heading(**{**GOOD, "threats_speed": np.array([V_KM_S])})
    assert case == VOCase.ONE_THREAT and isinstance(case, VOCase)
    assert heading == pytest.approx(2.0 * math.asin(D_KM / 20.0))
    empty = {**GOOD, "threats_xy": np.zeros((0, 2)), "threats_heading_rad": np.zeros(0)}
    heading, case = vo_heading(**empty)
    assert case == VOCase.NO_THREAT and heading == pytest.approx(math.pi / 4)


def test_clearance_below_is_the_clearance_comparison_bit_for_bit():
    """The sin-form shortcut never disagrees with alpha - gamma < limit, tangents included."""
    from uavintercept.rules.evasion import vo_geometry as vg

    rng = np.random.default_rng(11)
    checked = 0
    for _ in range(300):
        n = 4
        def_xy = rng.uniform(-30.0, 30.0, (n, 2))
        def_heading = rng.uniform(-math.pi, math.pi, n)
        def_speed = rng.uniform(0.05, 0.4, n)
        members = np.ones(n, np.bool_)
        speed, radius = 0.2, rng.uniform(1.0, 12.0)
        table = np.empty((n, vg.TABLE_COLS))
        memo = np.full((n, 3), np.nan)
        vg.defender_table(
            0.0, 0.0, speed, def_xy, def_heading, def_speed, members, radius, table, memo
        )
        vg.fill_phi(table, members)
        headings = list(rng.uniform(-math.pi, math.pi, 20))
        for i in range(n):  # the tangent candidates, where alpha = gamma
            for slot in range(vg.N_CANDIDATE_SLOTS):
                c, ok = _tangent_heading(table, i, slot)
                if ok:
                    headings += [c, np.nextafter(c, 10.0), np.nextafter(c, -10.0)]
                    # about where alpha - gamma crosses the tangent check's -1e-9
                    headings += [c + k * 1e-10 for k in (-40, -20, -12, -10, -9, 9, 10, 12, 20)]
        for h in headings:
            vx, vy = speed * math.cos(h), speed * math.sin(h)
            for i in range(n):
                for test in (vg.THREAT_RAY, vg.THREAT_LINE):
                    for horizon in (np.inf, 60.0):
                        exact = vg.clearance_row(vx, vy, speed, table, i, test, horizon)
                        for limit in (0.0, -1e-9, -1e-10, -1e-3, 0.02):
                            got = vg.clearance_below(vx, vy, speed, table, i, test, horizon, limit)
                            assert got == (exact < limit)
                            checked += 1
    assert checked > 100_000


def _tangent_heading(table, i, slot):
    """Candidate heading ``slot`` of row ``i`` (a tangent ray's root, or theta_i), and if any."""
    from uavintercept.rules.evasion import vo_geometry as vg
    from uavintercept.rules.evasion.tangents import candidate_heading

    return candidate_heading(
        slot,
        table[i, vg.T_PHI],
        vg.gamma_of(table, i),
        table[i, vg.T_HEADING],
        table[i, vg.T_RHO],
        vg.THREAT_RAY,
    )
