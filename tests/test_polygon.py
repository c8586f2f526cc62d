"""Padded-polygon kernels against shapely on random convex polygons (kernels/polygon.py)."""

from __future__ import annotations

import math

import numpy as np
from hypothesis import given, settings
from hypothesis import strategies as st
from shapely.geometry import LineString, Point, Polygon
from shapely.ops import nearest_points

from uavintercept.rules.primitives import point_in_convex
from uavintercept.rules.voronoi.polygon import (
    area_centroid,
    clip_halfplane,
    clip_segment_to_disk,
    closest_point_convex,
)

from reference.voronoi_oracle import random_convex_region


def _halfplane_polygon(a: np.ndarray, c: float, big: float = 1e4) -> Polygon:
    """{q : a.q <= c} as a huge square (obvious oracle for the clip)."""
    u = a / np.linalg.norm(a)
    t = np.array([-u[1], u[0]])
    base = u * (c / np.linalg.norm(a))
    return Polygon(
        [base + big * t, base + big * t - big * u, base - big * t - big * u, base - big * t]
    )


def _clip(P: np.ndarray, a: np.ndarray, c: float) -> np.ndarray:
    src = np.zeros((len(P) + 3, 2))  # padded buffers: rows past the count are junk
    src[: len(P)] = P
    src[len(P) :] = 999.0
    dst = np.full((len(P) + 3, 2), -999.0)
    n = clip_halfplane(src, len(P), a[0], a[1], c, dst)
    return dst[:n]


def test_clip_matches_shapely_on_random_convex_polygons():
    rng = np.random.default_rng(10)
    for _ in range(500):
        P = random_convex_region(rng)
        a = rng.normal(size=2) * rng.uniform(0.1, 10.0)
        c = float(a @ rng.uniform(P.min(axis=0) - 10, P.max(axis=0) + 10))
        got = _clip(P, a, c)
        want = Polygon(P).intersection(_halfplane_polygon(a, c))
        if want.area == 0.0:
            assert len(got) < 3 or abs(Polygon(got).area) < 1e-9
            continue
        assert len(got) <= len(P) + 1
        mine = Polygon(got)
        assert mine.is_valid
        assert abs(area_centroid(got, len(got))[0] - want.area) <= 1e-9 * Polygon(P).area
        assert mine.hausdorff_distance(want) <= 1e-9 * np.ptp(P, axis=0).max()


def test_clip_keeps_all_or_nothing():
    P = np.array([[0.0, 0.0], [2.0, 0.0], [2.0, 1.0], [0.0, 1.0]])
    assert len(_clip(P, np.array([1.0, 0.0]), 5.0)) == 4
    assert len(_clip(P, np.array([1.0, 0.0]), -1.0)) == 0
    np.testing.assert_array_equal(_clip(P, np.array([1.0, 0.0]), 2.0), P)  # edge on the line
    cut = _clip(P, np.array([1.0, 0.0]), 1.0)
    assert area_centroid(cut, len(cut))[0] == 1.0


@settings(max_examples=60, deadline=None)
@given(
    seed=st.integers(0, 2**31 - 1),
    angle=st.floats(0.0, 2 * math.pi),
    shift=st.floats(-60.0, 60.0),
)
def test_clip_and_its_complement_tile_the_polygon(seed, angle, shift):
    P = random_convex_region(np.random.default_rng(seed))
    a = np.array([math.cos(angle), math.sin(angle)])
    c = float(a @ P.mean(axis=0) + shift)
    inside, outside = _clip(P, a, c), _clip(P, -a, -c)
    total = area_centroid(P, len(P))[0]
    parts = area_centroid(inside, len(inside))[0] + area_centroid(outside, len(outside))[0]
    assert abs(parts - total) <= 1e-9 * total


def test_point_in_convex_matches_shapely():
    rng = np.random.default_rng(11)
    for _ in range(200):
        P = random_convex_region(rng)
        poly = Polygon(P)
        for q in rng.uniform(P.min(axis=0) - 5, P.max(axis=0) + 5, (20, 2)):
            if poly.exterior.distance(Point(q)) < 1e-9:
                continue  # boundary: either answer is acceptable
            assert point_in_convex(q[0], q[1], P, 0.0) == poly.contains(Point(q))


def test_area_and_centroid_match_shapely():
    rng = np.random.default_rng(12)
    for _ in range(300):
        P = random_convex_region(rng) + rng.uniform(-500, 500, 2)
        buf = np.vstack([P, np.full((4, 2), np.nan)])  # padding must not be read
        area, cx, cy = area_centroid(buf, len(P))
        poly = Polygon(P)
        assert abs(area - poly.area) <= 1e-12 * poly.area * 1e3
        assert math.hypot(cx - poly.centroid.x, cy - poly.centroid.y) <= 1e-9
    clockwise = P[::-1].copy()
    assert area_centroid(clockwise, len(P))[0] < 0.0


def test_closest_point_matches_shapely_nearest_point():
    rng = np.random.default_rng(13)
    for _ in range(200):
        P = random_convex_region(rng)
        buf = np.vstack([P, np.zeros((3, 2))])
        poly = Polygon(P)
        for q in rng.uniform(P.min(axis=0) - 30, P.max(axis=0) + 30, (10, 2)):
            x, y = closest_point_convex(q[0], q[1], buf, len(P))
            if poly.contains(Point(q)):
                assert (x, y) == (q[0], q[1])
            else:
                want = nearest_points(poly, Point(q))[0]
                assert math.hypot(x - want.x, y - want.y) <= 1e-9


def test_closest_point_degenerate_counts():
    buf = np.array([[1.0, 1.0], [3.0, 1.0], [0.0, 0.0]])
    assert np.isnan(closest_point_convex(0.0, 0.0, buf, 0)).all()
    assert closest_point_convex(0.0, 0.0, buf, 1) == (1.0, 1.0)
    assert closest_point_convex(2.0, 5.0, buf, 2) == (2.0, 1.0)


def test_segment_disk_clip_matches_shapely():
    rng = np.random.default_rng(14)
    hits = 0
    for _ in range(400):
        a, b, c = rng.uniform(0, 50, (3, 2))
        r = rng.uniform(1, 25)
        length, mx, my = clip_segment_to_disk(a[0], a[1], b[0], b[1], c[0], c[1], r)
        disk = Point(c).buffer(r, quad_segs=2048)  # polygonal disk: chord error ~1e-7 r
        want = LineString([a, b]).intersection(disk)
        if want.length == 0.0:
            assert length == 0.0 and (np.isnan(mx) or math.hypot(mx - c[0], my - c[1]) <= r)
            continue
        hits += 1
        assert abs(length - want.length) <= 1e-5 * r
        assert math.hypot(mx - want.centroid.x, my - want.centroid.y) <= 1e-5 * r
    assert hits > 100


def test_segment_disk_clip_cases():
    assert clip_segment_to_disk(-2.0, 0.0, 2.0, 0.0, 0.0, 0.0, 1.0) == (2.0, 0.0, 0.0)
    length, mx, my = clip_segment_to_disk(5.0, 0.0, 6.0, 0.0, 0.0, 0.0, 1.0)
    assert length == 0.0 and math.isnan(mx) and math.isnan(my)
    assert clip_segment_to_disk(0.0, 1.0, 0.0, 1.0, 0.0, 0.0, 1.0) == (0.0, 0.0, 1.0)
    length, mx, my = clip_segment_to_disk(0.0, 0.0, 4.0, 0.0, 0.0, 0.0, 1.0)  # from the centre
    assert (length, mx, my) == (1.0, 0.5, 0.0)
