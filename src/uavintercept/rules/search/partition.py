"""Search region, anchored area partition and parallel sweep paths (SPEC 4.1-4.4).

Plain numpy, run once per scenario. Polygons are (K, 2) float64 CCW vertex arrays in km;
bearings are degrees counter-clockwise from +x.
"""

from __future__ import annotations

import math

import numpy as np

from uavintercept.compile.jit import njit
from uavintercept.config.polygons import check_convex_polygon, check_points, check_positive
from uavintercept.rules.primitives import closest_point_on_boundary
from uavintercept.rules.voronoi.polygon import area_centroid, clip_halfplane

ON_BOUNDARY_KM = 1e-6  # SPEC 4.2: an anchor must lie this close to the boundary
AREA_RTOL = 1e-9  # shares must sum to the region's area to this relative tolerance


def polygon_area(P: np.ndarray) -> float:
    return area_centroid(np.ascontiguousarray(P), len(P))[0]


def clip_polygon(P: np.ndarray, a: np.ndarray, c: float) -> np.ndarray:
    out = np.zeros((P.shape[0] + 1, 2))
    n = clip_halfplane(np.ascontiguousarray(P), P.shape[0], a[0], a[1], c, out)
    return out[:n]


def unit_vector(deg: float) -> np.ndarray:
    return np.array([math.cos(math.radians(deg)), math.sin(math.radians(deg))])


def _check_bearings(lo: float, hi: float) -> None:
    if not (math.isfinite(lo) and math.isfinite(hi) and 0.0 < hi - lo < 180.0):
        raise ValueError(
            f"bearing_lo_deg={lo!r}, bearing_hi_deg={hi!r}: need 0 < hi - lo < 180 (degrees)"
        )


def search_region(
    region_vertices: object,
    center_xy: object,
    radius_km: float,
    bearing_lo_deg: float,
    bearing_hi_deg: float,
) -> np.ndarray:
    """SPEC 4.1 convex search sector S = D ∩ bearing wedge from O ∩ beyond the chord C_lo-C_hi.

    Args:
        region_vertices: (K, 2) convex CCW region D (km).
        center_xy: (2,) centre O of the protected area (km).
        radius_km: radius R_E (km); C_beta = O + R_E e(beta).
        bearing_lo_deg, bearing_hi_deg: wedge bearings (deg CCW from +x), 0 < hi - lo < 180.

    Returns:
        (K', 2) CCW vertices of S, starting at C_lo when C_lo lies in D.
    """
    D = check_convex_polygon(region_vertices, "region_vertices")
    O = check_points(center_xy, "center_xy", (2,))
    R = check_positive(radius_km, "radius_km")
    _check_bearings(bearing_lo_deg, bearing_hi_deg)
    e_lo, e_hi = unit_vector(bearing_lo_deg), unit_vector(bearing_hi_deg)
    e_mid = unit_vector(0.5 * (bearing_lo_deg + bearing_hi_deg))
    c_lo = O + R * e_lo
    S = clip_polygon(
        D, np.array([e_lo[1], -e_lo[0]]), e_lo[1] * O[0] - e_lo[0] * O[1]
    )  # left of ray lo
    S = clip_polygon(
        S, np.array([-e_hi[1], e_hi[0]]), -e_hi[1] * O[0] + e_hi[0] * O[1]
    )  # right of hi
    S = clip_polygon(S, -e_mid, float(-e_mid @ c_lo))  # beyond the chord C_lo-C_hi
    if S.shape[0] < 3 or polygon_area(S) <= 0.0:
        raise ValueError("search_region: the sector beyond the chord does not meet region_vertices")
    first = int(np.argmin(np.hypot(*(S - c_lo).T)))
    return np.roll(S, -first, axis=0)


def chord_anchors(
    center_xy: object, radius_km: float, bearing_lo_deg: float, bearing_hi_deg: float, count: int
) -> np.ndarray:
    """SPEC 4.2 default anchors: fractions (2i+1)/(2 count) along the chord from C_lo to C_hi.

    Returns:
        (count, 2) anchor positions (km), the first nearest C_lo.
    """
    O = check_points(center_xy, "center_xy", (2,))
    R = check_positive(radius_km, "radius_km")
    _check_bearings(bearing_lo_deg, bearing_hi_deg)
    if not isinstance(count, int | np.integer) or count < 1:
        raise ValueError(f"count must be an integer >= 1, got {count!r}")
    c_lo, c_hi = O + R * unit_vector(bearing_lo_deg), O + R * unit_vector(bearing_hi_deg)
    f = (2.0 * np.arange(count) + 1.0) / (2.0 * count)
    return c_lo + f[:, None] * (c_hi - c_lo)


def project_to_boundary(region_vertices: object, points_xy: object) -> np.ndarray:
    """Nearest point of the region's boundary to each point (SPEC 4.2 interior starts).

    Args:
        region_vertices: (K, 2) convex CCW region (km).
        points_xy: (P, 2) points (km).

    Returns:
        (P, 2) boundary points (km).
    """
    D = check_convex_polygon(region_vertices, "region_vertices")
    pts = check_points(points_xy, "points_xy", (None, 2))
    return np.array([closest_point_on_boundary(x, y, D) for x, y in pts]).reshape(-1, 2)


# SPEC 4.3 DIVIDE. A boundary position t = k + f is the point at fraction f of edge k
# (k = 0..K-1), unrolled past one lap (t in [0, 2K)); vertex k sits at every t = k (mod K).


def _at(P: np.ndarray, t: float) -> np.ndarray:
    k = math.floor(t)
    return P[k % len(P)] + (t - k) * (P[(k + 1) % len(P)] - P[k % len(P)])


@njit(cache=True)
def _params(P: np.ndarray, X: np.ndarray) -> np.ndarray:
    """The boundary positions t of the points X (n, 2) nearest the boundary of P, (n,): on
    each edge k the nearest point's fraction f, and the edge of the smallest distance (the
    first of equals)."""
    K = P.shape[0]
    out = np.empty(X.shape[0])
    for s in range(X.shape[0]):
        best, best_k, best_f = np.inf, 0, 0.0
        for k in range(K):
            ex, ey = P[(k + 1) % K, 0] - P[k, 0], P[(k + 1) % K, 1] - P[k, 1]
            f = ((X[s, 0] - P[k, 0]) * ex + (X[s, 1] - P[k, 1]) * ey) / (ex * ex + ey * ey)
            f = min(max(f, 0.0), 1.0)
            d = math.hypot(P[k, 0] + f * ex - X[s, 0], P[k, 1] + f * ey - X[s, 1])
            if d < best:
                best, best_k, best_f = d, k, f
        out[s] = (best_k + best_f) % K
    return out


def _arc(P: np.ndarray, ta: float, tb: float) -> np.ndarray:
    """Polygon of the CCW boundary arc ta -> tb closed by the chord (the region of F)."""
    ts = np.array([ta, *range(math.floor(ta) + 1, math.ceil(tb)), tb], dtype=float)
    k = np.floor(ts).astype(np.int64)
    start = P[k % len(P)]
    Q = start + (ts - k)[:, None] * (P[(k + 1) % len(P)] - start)  # _at of every t
    step = Q - np.concatenate([Q[-1:], Q[:-1]])
    keep = np.hypot(step[:, 0], step[:, 1]) > 1e-12 * (1.0 + np.abs(Q).max())
    return Q[keep] if keep.sum() >= 3 else Q


def _enclosed(P: np.ndarray, ta: float, tb: float) -> float:
    return polygon_area(_arc(P, ta, tb)) if tb > ta else 0.0


def _solve(P: np.ndarray, ta: float, lo: float, hi: float, req: float) -> float:
    """y in [lo, hi] with F(ta, y) = req; closed form, F is linear in y on one edge."""
    ts = [lo, *range(math.floor(lo) + 1, math.ceil(hi)), hi]
    F = [_enclosed(P, ta, t) for t in ts]
    for j in range(len(ts) - 1):
        if F[j + 1] >= req:
            frac = (req - F[j]) / (F[j + 1] - F[j]) if F[j + 1] > F[j] else 1.0
            return ts[j] + min(1.0, max(0.0, frac)) * (ts[j + 1] - ts[j])
    return hi


def _divide(P: np.ndarray, sites: np.ndarray, areas: np.ndarray) -> list[np.ndarray]:
    """The pieces of ``P`` for ``sites`` (in their order): SPEC 4.3's cuts, each cut leaving
    two smaller problems, solved one after the other from a stack (no recursion: a cut may
    carve out one site at a time)."""
    pieces: list[np.ndarray] = [P] * len(sites)
    todo = [(P, np.arange(len(sites)), np.asarray(areas, float))]
    while todo:
        poly, idx, share = todo.pop()
        for part, sub in _cut(poly, sites[idx], share):
            if len(sub) == 1:
                pieces[idx[sub[0]]] = part
            else:
                todo.append((part, idx[sub], share[sub]))
    return pieces


def _cut(
    P: np.ndarray, sites: np.ndarray, areas: np.ndarray
) -> list[tuple[np.ndarray, np.ndarray]]:
    """One cut of SPEC 4.3: the two parts of ``P`` and the indices of the sites of each."""
    n, K, total = len(sites), len(P), polygon_area(P)
    if n == 1:
        return [(P, np.arange(1))]
    params = _params(np.ascontiguousarray(P), np.ascontiguousarray(sites))
    order = np.argsort(params, kind="stable")  # CCW from vertex 0; s_1 = order[0]
    areas = areas.copy()
    areas[order[-1]] = total - areas[order[:-1]].sum()  # renormalise: kills round-off drift
    t, a = params[order], areas[order]
    if total - _enclosed(P, t[0], t[-1]) <= a[-1]:  # case A: cut from s_1
        k = next((k for k in range(1, n) if _enclosed(P, t[0], t[k]) >= a[:k].sum()), n - 1)
        y = _solve(P, t[0], t[k - 1], t[k], a[:k].sum())
        return [(_arc(P, t[0], y), order[:k]), (_arc(P, y, t[0] + K), order[k:])]
    z = _solve(P, t[-1], t[-1], t[0] + K, a[-1])  # case B: carve out the last site alone
    return [(_arc(P, t[-1], z), order[-1:]), (_arc(P, z, t[-1] + K), order[:-1])]


def _tidy(P: np.ndarray) -> np.ndarray:
    """Drop exactly collinear vertices (|sin| < 1e-12) so pieces are clean polygons."""
    e0 = P - np.roll(P, 1, axis=0)
    e1 = np.roll(P, -1, axis=0) - P
    cross = e0[:, 0] * e1[:, 1] - e0[:, 1] * e1[:, 0]
    keep = np.abs(cross) > 1e-12 * np.hypot(*e0.T) * np.hypot(*e1.T)
    return P[keep] if keep.sum() >= 3 else P


def anchored_partition(
    region_vertices: object, anchors_xy: object, areas: object
) -> list[np.ndarray]:
    """SPEC 4.3 anchored area partition of a convex polygon, sites on its boundary.

    Args:
        region_vertices: (K, 2) convex CCW polygon (km).
        anchors_xy: (n, 2) anchors on the boundary (within 1e-6 km; snapped onto it).
        areas: (n,) positive shares (km^2) summing to the polygon's area (1e-9 relative).

    Returns:
        n convex CCW pieces ((K_i, 2) arrays) in the anchors' order; piece i has area
        areas[i] and anchor i on its boundary.

    Raises:
        ValueError: naming the argument, for a bad polygon, an anchor off the boundary,
            a non-positive share or shares that do not add up.
    """
    P = check_convex_polygon(region_vertices, "region_vertices")
    sites = check_points(anchors_xy, "anchors_xy", (None, 2))
    a = check_points(areas, "areas", (len(sites),))
    if len(sites) == 0:
        raise ValueError("anchors_xy must hold at least one anchor")
    snapped = project_to_boundary(P, sites)
    for i, (s, q) in enumerate(zip(sites, snapped, strict=True)):
        dist = float(np.hypot(*(s - q)))
        if dist > ON_BOUNDARY_KM:
            raise ValueError(
                f"anchors_xy[{i}] = {s.tolist()} is {dist:.6g} km from the boundary of "
                f"region_vertices (allowed {ON_BOUNDARY_KM} km); use project_to_boundary()"
            )
    if np.any(a <= 0.0):
        i = int(np.argmin(a))
        raise ValueError(f"areas[{i}] = {a[i]!r} km^2; every share must be > 0")
    total = polygon_area(P)
    if abs(a.sum() - total) > AREA_RTOL * total:
        raise ValueError(
            f"areas sum to {a.sum()!r} km^2 but region_vertices has area {total!r} km^2 "
            f"(allowed relative difference {AREA_RTOL})"
        )
    return [_tidy(piece) for piece in _divide(P, snapped, a)]
