"""Slow, obviously correct Voronoi cells: shapely's voronoi_polygons clipped to the region.

Also the random convex regions and interior sites the geometry tests draw from.
"""

from __future__ import annotations

import numpy as np
import shapely
from shapely.geometry import MultiPoint, Polygon
from shapely.geometry.polygon import orient


def voronoi_cells_oracle(sites: np.ndarray, region: np.ndarray) -> list[Polygon]:
    """Cell of every site (S, 2) of the Voronoi diagram of all sites, clipped to the region."""
    reg = Polygon(region)
    diagram = shapely.voronoi_polygons(MultiPoint(sites), extend_to=reg, ordered=True)
    return [cell.intersection(reg) for cell in diagram.geoms]


def random_convex_region(rng: np.random.Generator, scale: float = 100.0) -> np.ndarray:
    """Convex hull of 3-12 random points: a (K, 2) CCW polygon, K >= 3, in km."""
    while True:
        pts = rng.uniform(0.0, scale, (int(rng.integers(3, 13)), 2))
        hull = MultiPoint(pts).convex_hull
        if hull.geom_type == "Polygon" and hull.area > 0.05 * scale**2:
            return np.array(orient(hull, 1.0).exterior.coords)[:-1]


def random_interior_points(rng: np.random.Generator, region: np.ndarray, n: int) -> np.ndarray:
    """n (n, 2) uniform points strictly inside the region (rejection sampling)."""
    reg = Polygon(region)
    lo, hi = region.min(axis=0), region.max(axis=0)
    out: list[np.ndarray] = []
    while len(out) < n:
        p = rng.uniform(lo, hi)
        if reg.contains(shapely.Point(p)):
            out.append(p)
    return np.array(out)
