"""Search region, anchored partition and sweep paths (SPEC 4.1-4.4)."""

from __future__ import annotations

import math

import numpy as np
import pytest
import shapely
from shapely.geometry import Point, Polygon

from uavintercept.config.polygons import check_convex_polygon
from uavintercept.rules.checked_geometry import (
    anchored_partition,
    chord_anchors,
    coverage,
    project_to_boundary,
    search_region,
    sweep_path,
)
from uavintercept.rules.primitives import point_in_convex

from reference.voronoi_oracle import random_convex_region

SQUARE = np.array([[0.0, 0.0], [200.0, 0.0], [200.0, 200.0], [0.0, 200.0]])
O, R_E, W = (40.0, 40.0), 25.0, 34.64


def _default_pieces():
    S = search_region(SQUARE, O, R_E, 15.0, 75.0)
    anchors = chord_anchors(O, R_E, 15.0, 75.0, 4)
    return S, anchors, anchored_partition(S, anchors, [Polygon(S).area / 4] * 4)


def _cross(a, b):
    return a[0] * b[1] - a[1] * b[0]


def _boundary_points(rng, P, n):
    e = np.roll(P, -1, axis=0) - P
    cum = np.concatenate([[0.0], np.cumsum(np.hypot(*e.T))])
    mode = rng.random()
    if mode < 0.2:  # all on one edge, like SPEC 4.2's chord
        k = np.full(n, rng.integers(len(P)))
        f = rng.uniform(0, 1, n)
    else:
        u = rng.uniform(0, cum[-1], n)
        k = np.searchsorted(cum, u, side="right") - 1
        f = (u - cum[k]) / (cum[k + 1] - cum[k])
    if mode > 0.85:  # some anchors exactly on vertices
        f[rng.random(n) < 0.5] = 0.0
    return P[k] + f[:, None] * e[k]


def test_default_search_region_matches_spec_4_1():
    S = search_region(SQUARE, O, R_E, 15.0, 75.0)
    want = [[64.148, 46.470], [200, 82.872], [200, 200], [82.872, 200], [46.470, 64.148]]
    np.testing.assert_allclose(S, want, atol=1e-3)
    assert Polygon(S).area == pytest.approx(18470.0, abs=0.5)


def test_default_anchors_match_spec_4_2():
    want = [[61.94, 48.68], [57.52, 53.10], [53.10, 57.52], [48.68, 61.94]]  # from C15 to C75
    np.testing.assert_allclose(chord_anchors(O, R_E, 15.0, 75.0, 4), want, atol=5e-3)
    S, anchors, pieces = _default_pieces()
    assert [Polygon(p).area for p in pieces] == pytest.approx([4617.47] * 4, abs=0.01)


def _check_partition(P, anchors, areas, pieces):
    region = Polygon(P)
    assert len(pieces) == len(anchors)
    for piece, anchor, share in zip(pieces, anchors, areas, strict=True):
        check_convex_polygon(piece, "piece")  # convex, CCW, not degenerate
        poly = Polygon(piece)
        assert abs(poly.area - share) <= 1e-9 * share
        assert poly.exterior.distance(Point(anchor)) <= 1e-7
        assert poly.convex_hull.area - poly.area <= 1e-9 * region.area
    union = shapely.union_all([Polygon(p) for p in pieces], grid_size=None)
    assert abs(union.area - region.area) <= 1e-9 * region.area
    for i in range(len(pieces)):
        for j in range(i):
            assert Polygon(pieces[i]).intersection(Polygon(pieces[j])).area <= 1e-9 * region.area


def _check_tiling_by_sampling(rng, P, pieces):
    """Obvious check independent of GEOS overlays: a point lies in exactly one piece."""
    lo, hi = P.min(axis=0), P.max(axis=0)
    for q in rng.uniform(lo, hi, (200, 2)):
        if not point_in_convex(q[0], q[1], P, -1e-7):  # skip points on the boundary
            continue
        inside = [point_in_convex(q[0], q[1], p, 1e-9) for p in pieces]
        strictly = [point_in_convex(q[0], q[1], p, -1e-7) for p in pieces]
        assert sum(inside) >= 1 and sum(strictly) <= 1


def test_random_partitions_have_exact_areas_and_tile_the_region():
    rng = np.random.default_rng(30)
    for _ in range(300):
        P = random_convex_region(rng, scale=rng.uniform(1.0, 500.0))
        n = int(rng.integers(2, 9))
        anchors = _boundary_points(rng, P, n)
        w = rng.uniform(0.05, 1.0, n)
        areas = w / w.sum() * Polygon(P).area
        pieces = anchored_partition(P, anchors, areas)
        _check_partition(P, anchors, areas, pieces)
        _check_tiling_by_sampling(rng, P, pieces)


def test_single_anchor_returns_the_region_and_interior_starts_can_be_projected():
    P = np.array([[0.0, 0.0], [4.0, 0.0], [4.0, 3.0], [0.0, 3.0]])
    np.testing.assert_array_equal(anchored_partition(P, [[2.0, 0.0]], [12.0])[0], P)
    starts = np.array([[1.0, 1.0], [3.5, 2.0]])
    snapped = project_to_boundary(P, starts)
    np.testing.assert_allclose(snapped, [[1.0, 0.0], [4.0, 2.0]])
    _check_partition(P, snapped, [5.0, 7.0], anchored_partition(P, snapped, [5.0, 7.0]))


@pytest.mark.parametrize("direction", ["min_width", "cross_threat_axis"])
def test_default_pieces_are_covered(direction):
    _, anchors, pieces = _default_pieces()
    for piece, anchor in zip(pieces, anchors, strict=True):
        extra = {"center_xy": O} if direction == "cross_threat_axis" else {}
        path = sweep_path(piece, anchor, W, direction, **extra)
        assert coverage(piece, path, W, 0.5) >= 0.99
        assert all(point_in_convex(x, y, piece, 1e-9) for x, y in path)


def test_default_tracks_follow_spec_4_4():
    _, anchors, pieces = _default_pieces()
    path = sweep_path(pieces[0], anchors[0], W)
    np.testing.assert_allclose(path[0], anchors[0], atol=1e-9)  # starts at the anchor corner
    e = np.roll(pieces[0], -1, axis=0) - pieces[0]
    widths = [
        max(abs(_cross(ek, q - p)) / np.linalg.norm(ek) for q in pieces[0])
        for ek, p in zip(e, pieces[0], strict=True)
    ]
    track = path[2] - path[1]  # the first chord is parallel to the edge of minimum width
    k = int(np.argmin(widths))
    assert abs(_cross(track, e[k])) <= 1e-9 * np.linalg.norm(track) * np.linalg.norm(e[k])
    axis = sweep_path(pieces[0], anchors[0], W, "cross_threat_axis", threat_axis_deg=30.0)
    chord = axis[2] - axis[1]
    assert abs(chord @ [math.cos(math.radians(30)), math.sin(math.radians(30))]) <= 1e-9 * 200


def test_random_pieces_are_covered():
    rng = np.random.default_rng(31)
    for _ in range(40):
        P = random_convex_region(rng, scale=100.0)
        n = int(rng.integers(2, 6))
        anchors = _boundary_points(rng, P, n)
        pieces = anchored_partition(P, anchors, [Polygon(P).area / n] * n)
        for piece, anchor in zip(pieces, anchors, strict=True):
            swath = rng.uniform(2.0, 40.0)
            path = sweep_path(piece, anchor, swath)
            assert coverage(piece, path, swath, min(swath / 6, 1.0)) >= 0.99


def test_coverage_counts_only_points_within_half_a_swath():
    piece = np.array([[0.0, 0.0], [10.0, 0.0], [10.0, 4.0], [0.0, 4.0]])
    line = np.array([[0.0, 1.0], [10.0, 1.0]])
    assert coverage(piece, line, 2.0, 0.1) == pytest.approx(0.5)
    assert coverage(piece, line[:1], 2.0, 0.1) < 0.05  # a single waypoint covers a disk


BAD = [
    (
        lambda: anchored_partition(SQUARE, [[0, 0], [50, 50]], [2e4, 2e4]),
        r"anchors_xy\[1\] = \[50.0, 50.0\] is 50 km",
    ),
    (lambda: anchored_partition(SQUARE, [[0, 0], [0, 9]], [1e4, 2e4]), "areas sum to"),
    (lambda: anchored_partition(SQUARE, [[0, 0], [0, 9]], [-1, 40001]), r"areas\[0\]"),
    (lambda: anchored_partition(SQUARE, [[0, 0]], [1.0, 2.0]), "areas must have shape"),
    (lambda: anchored_partition(SQUARE[::-1], [[0, 0]], [4e4]), "clockwise"),
    (lambda: anchored_partition([[0, 0], [1, 1], [2, 2]], [[0, 0]], [1]), "degenerate"),
    (lambda: anchored_partition([[0, 0], [4, 0], [1, 1], [0, 4]], [[0, 0]], [1]), "not convex"),
    (lambda: anchored_partition([[0, 0], [4, 0]], [[0, 0]], [1]), "at least 3 vertices"),
    (lambda: anchored_partition(SQUARE, [[0, np.nan]], [4e4]), "anchors_xy must be finite"),
    (lambda: sweep_path(SQUARE, [0, 0], 0.0), "swath_km must be a finite number > 0"),
    (lambda: sweep_path(SQUARE, [0, 0], 5.0, "diagonal"), "direction='diagonal' is not valid"),
    (lambda: sweep_path(SQUARE, [0, 0], 5.0, "cross_threat_axis"), "exactly one of"),
    (lambda: search_region(SQUARE, O, R_E, 75.0, 15.0), "bearing_lo_deg=75.0"),
    (lambda: search_region(SQUARE, O, -1.0, 15.0, 75.0), "radius_km must be"),
    (lambda: search_region(SQUARE, (500, 500), R_E, 15.0, 75.0), "does not meet"),
    (lambda: chord_anchors(O, R_E, 15.0, 75.0, 0), "count must be an integer >= 1"),
    (lambda: coverage(SQUARE, [[0, 0]], 5.0, 500.0), "too coarse"),
    (lambda: project_to_boundary(SQUARE, [1.0, 2.0]), r"points_xy must have shape \(n, 2\)"),
]


@pytest.mark.parametrize(("call", "message"), BAD)
def test_bad_inputs_raise_clear_errors(call, message):
    with pytest.raises(ValueError, match=message):
        call()
