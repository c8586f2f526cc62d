"""Public one-shot geometry: validated wrappers around the kernels (SPEC 2.1, 4.1-4.4).

Polygons are (K, 2) float64 counter-clockwise vertex arrays in km; every function checks
its inputs and raises ``ValueError`` naming the argument, the value and what is allowed.
The kernels for the hot loop live beside each rule in ``uavintercept.rules``.
"""

from __future__ import annotations

import numpy as np

from uavintercept.config.options import TrackDirection
from uavintercept.config.polygons import check_convex_polygon, check_points
from uavintercept.rules.search.partition import (
    anchored_partition,
    chord_anchors,
    project_to_boundary,
    search_region,
)
from uavintercept.rules.search.sweep import coverage, sweep_path
from uavintercept.rules.voronoi.cell import MIN_EDGE_KM, site_cell


def _site_cell_call() -> tuple:
    """``site_cell`` and the argument types :func:`voronoi_cell` calls it with (so that a
    first compilation can hand it to ``compile.helper`` ahead of its use)."""
    from numba import types

    f1, f2 = types.float64[::1], types.float64[:, ::1]
    return site_cell, (f1, f2, types.bool_[::1], f2, types.float64)


SITE_CELL_CALL = _site_cell_call()

__all__ = [
    "TrackDirection",
    "anchored_partition",
    "chord_anchors",
    "coverage",
    "project_to_boundary",
    "search_region",
    "sweep_path",
    "voronoi_cell",
]


def voronoi_cell(site_xy: object, other_xy: object, region_vertices: object) -> np.ndarray:
    """Voronoi cell of one site among other generators, clipped to a convex region (SPEC 2.1).

    A site outside the region is first clamped to its nearest point in it (SPEC 2.7);
    generators within 1e-9 km of the site are ignored.

    Args:
        site_xy: (2,) the site (km).
        other_xy: (P, 2) the other generators (km); P may be 0 (the cell is the region).
        region_vertices: (K, 2) convex CCW region (km).

    Returns:
        (n, 2) float64 CCW vertices of the cell, n <= K + P.

    Raises:
        ValueError: for a malformed site, generator array or region.
    """
    region = np.ascontiguousarray(check_convex_polygon(region_vertices, "region_vertices"))
    site = check_points(site_xy, "site_xy", (2,))
    others = np.asarray(other_xy, dtype=float)
    others = check_points(
        others.reshape(0, 2) if others.size == 0 else others, "other_xy", (None, 2)
    )
    active = np.ones(len(others), dtype=np.bool_)
    cell, n, *_ = site_cell(site, np.ascontiguousarray(others), active, region, MIN_EDGE_KM)
    return cell[:n].copy()
