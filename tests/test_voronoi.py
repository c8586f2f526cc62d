"""Voronoi kernels (SPEC 2.1, 2.2, 2.7, 10.1) against shapely and finite differences."""

from __future__ import annotations

import math

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from shapely.geometry import Polygon

from uavintercept.rules.checked_geometry import voronoi_cell
from uavintercept.rules.primitives import point_in_convex, project_to_convex
from uavintercept.rules.voronoi.cell import MIN_EDGE_KM, area_gradients, area_rate, site_cell
from uavintercept.rules.voronoi.cells import attacker_cells_batch
from uavintercept.rules.voronoi.polygon import area_centroid, closest_point_convex
from uavintercept.state import TeamState

from reference.voronoi_oracle import (
    random_convex_region,
    random_interior_points,
    voronoi_cells_oracle,
)


def team(pos, active) -> TeamState:
    """Defenders as generators: positions and which are active (headings do not matter)."""
    pos = np.asarray(pos, float)
    return TeamState(pos, np.zeros(pos.shape[:2]), np.asarray(active, bool))


def _cell(site, others, region, active=None):
    active = np.ones(len(others), np.bool_) if active is None else active
    return site_cell(site, others, active, region, MIN_EDGE_KM)


def _area(site, others, region):
    cell, n, *_ = _cell(site, others, region)
    return area_centroid(cell, n)[0]


def _case(rng, lo=2, hi=9):
    region = random_convex_region(rng, scale=rng.uniform(5.0, 300.0))
    return region, random_interior_points(rng, region, int(rng.integers(lo, hi)))


def test_cells_match_shapely_tile_the_region_and_contain_their_site():
    rng = np.random.default_rng(20)
    for _ in range(1000):
        region, sites = _case(rng)
        oracle = voronoi_cells_oracle(sites, region)
        region_area = Polygon(region).area
        scale = np.ptp(region, axis=0).max()
        total = 0.0
        for s, want in enumerate(oracle):
            others = np.delete(sites, s, axis=0)
            cell, n, *_ = _cell(sites[s], others, region)
            area = area_centroid(cell, n)[0]
            assert abs(area - want.area) <= 1e-9 * want.area
            # same shape: GEOS overlays of near-identical polygons are unreliable, so compare
            # vertex-to-boundary (discrete Hausdorff) distances instead of a symmetric difference
            assert Polygon(cell[:n]).hausdorff_distance(want) <= 1e-9 * scale
            assert point_in_convex(sites[s, 0], sites[s, 1], cell[:n], 1e-9)
            total += area
        assert abs(total - region_area) <= 1e-9 * region_area


def test_public_voronoi_cell_and_single_site():
    region = np.array([[0.0, 0.0], [4.0, 0.0], [4.0, 4.0], [0.0, 4.0]])
    cell = voronoi_cell([1.0, 1.0], [[3.0, 1.0]], region)
    np.testing.assert_allclose(cell, [[0, 0], [2, 0], [2, 4], [0, 4]])
    np.testing.assert_array_equal(voronoi_cell([1.0, 1.0], np.zeros((0, 2)), region), region)
    with pytest.raises(ValueError, match="site_xy must have shape"):
        voronoi_cell([1.0, 1.0, 1.0], [[3.0, 1.0]], region)
    with pytest.raises(ValueError, match="other_xy must be finite"):
        voronoi_cell([1.0, 1.0], [[np.nan, 1.0]], region)
    with pytest.raises(ValueError, match="region_vertices is clockwise"):
        voronoi_cell([1.0, 1.0], [[3.0, 1.0]], region[::-1])


def test_shared_edges_and_degeneracies():
    region = np.array([[0.0, 0.0], [4.0, 0.0], [4.0, 4.0], [0.0, 4.0]])
    others = np.array([[3.0, 1.0], [1.0, 1.0 + 1e-12], [1.0, 3.5], [3.9, 3.9]])
    cell, n, b1, b2, length, mid = _cell(np.array([1.0, 1.0]), others, region)
    # bisector x = 2 from y = 0 up to the bisector with (1, 3.5) at y = 2.25
    np.testing.assert_allclose(b1[0], [2.0, 0.0])  # b1: smallest along perp(x_i - x_a)
    np.testing.assert_allclose(b2[0], [2.0, 2.25])
    assert length[0] == pytest.approx(2.25) and mid[0] == pytest.approx([2.0, 1.125])
    assert length[1] == 0.0 and np.isnan(mid[1]).all()  # coincident: skipped (SPEC 2.7)
    assert length[2] == pytest.approx(math.hypot(2.0, 0.0)) and length[3] == 0.0  # far: none
    assert np.isnan(b1[3]).all() and np.isnan(mid[3]).all()
    outside = _cell(np.array([-3.0, 1.0]), others[:1], region)  # clamped to (0, 1) first
    np.testing.assert_allclose(outside[0][: outside[1]], [[0, 0], [1.5, 0], [1.5, 4], [0, 4]])


def _batch_case(rng, B=40):
    region = random_convex_region(rng)
    M, N = int(rng.integers(1, 4)), int(rng.integers(1, 7))
    pts = np.stack([random_interior_points(rng, region, M + N) for _ in range(B)])
    att, dfn = pts[:, :M].copy(), pts[:, M:].copy()
    att[0, 0] = region.max(axis=0) + 7.0  # outside: clamped (SPEC 2.7)
    dfn[1, 0] = att[1, 0]  # a defender on top of the attacker: skipped
    att_active = rng.random((B, M)) < 0.8
    def_active = rng.random((B, N)) < 0.8
    att_active[:2, 0] = True
    skip = rng.random(B) < 0.2
    skip[:2] = False
    return att, att_active, dfn, def_active, region, rng.uniform(0, 100, 2), skip


def test_batch_kernel_equals_per_site_calls():
    rng = np.random.default_rng(21)
    for _ in range(5):
        att, aa, dfn, da, region, center, skip = _batch_case(rng)
        cells, counts, mid, length, area, crit = attacker_cells_batch(
            att, aa, team(dfn, da), region, center, MIN_EDGE_KM, skip
        )
        B, M, N = len(att), att.shape[1], dfn.shape[1]
        assert cells.shape == (B, M, len(region) + N + M, 2) and counts.dtype == np.int64
        for b in range(B):
            for m in range(M):
                if skip[b] or not aa[b, m]:
                    assert counts[b, m] == 0 and area[b, m] == 0.0 and (length[b, m] == 0).all()
                    assert np.isnan(crit[b, m]).all() and np.isnan(mid[b, m]).all()
                    continue
                clamped = [project_to_convex(x, y, region) for x, y in att[b]]
                gens = np.vstack([dfn[b], np.array(clamped)])
                active = np.concatenate([da[b], aa[b]])
                active[N + m] = False
                cell, n, _, _, L, Mi = site_cell(att[b, m], gens, active, region, MIN_EDGE_KM)
                assert counts[b, m] == n
                np.testing.assert_array_equal(cells[b, m, :n], cell[:n])
                np.testing.assert_array_equal(length[b, m], L[:N])
                np.testing.assert_array_equal(mid[b, m], Mi[:N])
                assert area[b, m] == area_centroid(cell, n)[0]
                want = closest_point_convex(center[0], center[1], cell, n)
                assert tuple(crit[b, m]) == want
        assert length[1, 0, 0] == 0.0  # the coincident defender has no edge


def test_critical_point_is_center_when_inside():
    region = np.array([[0.0, 0.0], [200.0, 0.0], [200.0, 200.0], [0.0, 200.0]])
    att = np.array([[[50.0, 50.0]]])
    dfn = np.array([[[150.0, 150.0]]])
    t = np.ones((1, 1), np.bool_)
    out = attacker_cells_batch(
        att, t, team(dfn, t), region, np.array([40.0, 40.0]), 1e-6, np.zeros(1, bool)
    )
    np.testing.assert_array_equal(out[5][0, 0], [40.0, 40.0])
    out = attacker_cells_batch(
        att, t, team(dfn, t), region, np.array([180.0, 180.0]), 1e-6, np.zeros(1, bool)
    )
    np.testing.assert_allclose(out[5][0, 0], [100.0, 100.0])  # nearest point of V_a


def test_area_gradient_matches_central_finite_difference():
    rng = np.random.default_rng(22)
    checked = 0
    for _ in range(200):
        region, pts = _case(rng, 3, 8)
        site, others = pts[0], pts[1:]
        _, _, _, _, L, Mi = _cell(site, others, region)
        d_i, d_a = area_gradients(site, others, L, Mi)
        scale = np.ptp(region, axis=0).max()
        h = 1e-6 * scale
        for i in range(len(others)):
            for k in range(2):
                plus, minus = others.copy(), others.copy()
                plus[i, k] += h
                minus[i, k] -= h
                fd = (_area(site, plus, region) - _area(site, minus, region)) / (2 * h)
                assert abs(fd - d_i[i, k]) <= 1e-5 * scale, (i, k, fd, d_i[i, k])
                checked += 1
        for k in range(2):
            e = np.zeros(2)
            e[k] = h
            fd = (_area(site + e, others, region) - _area(site - e, others, region)) / (2 * h)
            assert abs(fd - d_a[k]) <= 1e-5 * scale
    assert checked > 500


def test_area_rate_matches_finite_difference_of_a_joint_motion():
    rng = np.random.default_rng(23)
    for _ in range(100):
        region, pts = _case(rng, 3, 7)
        site, others = pts[0], pts[1:]
        u_a, u_i = rng.normal(size=2), rng.normal(size=others.shape)
        _, _, _, _, L, Mi = _cell(site, others, region)
        dt = 1e-6 * np.ptp(region, axis=0).max()
        fd = (
            _area(site + dt * u_a, others + dt * u_i, region)
            - _area(site - dt * u_a, others - dt * u_i, region)
        ) / (2 * dt)
        assert abs(fd - area_rate(site, others, u_a, u_i, L, Mi)) <= 1e-5 * np.ptp(region)


def test_area_never_grows_when_neighbours_head_for_edge_midpoints():
    rng = np.random.default_rng(24)
    v = 0.3063
    for _ in range(500):
        region, pts = _case(rng, 2, 8)
        site, others = project_to_convex(*pts[0], region), pts[1:]
        site = np.array(site)
        _, _, _, _, L, Mi = _cell(site, others, region)
        u_i = rng.normal(size=others.shape)  # non-neighbours: any motion
        nb = L > 0.0
        r = Mi[nb] - others[nb]
        u_i[nb] = v * r / np.linalg.norm(r, axis=1)[:, None]  # SPEC 2.3: toward M_i at speed v
        u_a = rng.normal(size=2)
        u_a *= v * rng.uniform(0.0, 1.0) ** 0.25 / np.linalg.norm(u_a)  # any |u_a| <= v
        if rng.random() < 0.2:  # the attacker's best reply: straight at one edge midpoint
            j = int(rng.choice(np.flatnonzero(nb)))
            u_a = v * (Mi[j] - site) / np.linalg.norm(Mi[j] - site)
        assert area_rate(site, others, u_a, u_i, L, Mi) <= 1e-12 * np.ptp(region) ** 2


@settings(max_examples=40, deadline=None)
@given(seed=st.integers(0, 2**31 - 1), angle=st.floats(-math.pi, math.pi))
def test_rotating_the_world_rotates_the_cells(seed, angle):
    rng = np.random.default_rng(seed)
    region, sites = _case(rng, 2, 6)
    c, s = math.cos(angle), math.sin(angle)
    rot = np.array([[c, -s], [s, c]])
    for k in range(len(sites)):
        others = np.delete(sites, k, axis=0)
        cell, n, *_ = _cell(sites[k], others, region)
        cell_r, n_r, *_ = _cell(rot @ sites[k], others @ rot.T, region @ rot.T)
        scale = np.ptp(region, axis=0).max()
        assert Polygon(cell_r[:n_r]).hausdorff_distance(Polygon(cell[:n] @ rot.T)) <= 1e-9 * scale
