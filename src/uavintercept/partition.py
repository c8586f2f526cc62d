"""Search region, anchored area partition and parallel sweep paths (SPEC 4.1-4.4).

Plain numpy, run once per scenario. Polygons are (K, 2) float64 CCW vertex arrays in km;
bearings are degrees counter-clockwise from +x.
"""

from __future__ import annotations

import math
from enum import Enum

import numpy as np

from uavintercept.kernels.geom import closest_point_on_boundary
from uavintercept.kernels.polygon import clip_halfplane

ON_BOUNDARY_KM = 1e-6  # SPEC 4.2: an anchor must lie this close to the boundary
AREA_RTOL = 1e-9  # shares must sum to the region's area to this relative tolerance


class TrackDirection(str, Enum):
    """SPEC 4.4 sweep direction (`search.track_direction`)."""

    MIN_WIDTH = "min_width"
    CROSS_THREAT_AXIS = "cross_threat_axis"


def _area(P: np.ndarray) -> float:
    d = P - P[0]
    return 0.5 * float(np.sum(d[:, 0] * np.roll(d[:, 1], -1) - np.roll(d[:, 0], -1) * d[:, 1]))


def _points(value: object, name: str, shape: tuple[int | None, ...]) -> np.ndarray:
    arr = np.asarray(value, dtype=float)
    if arr.ndim != len(shape) or any(s is not None and s != a for s, a in zip(shape, arr.shape)):
        want = "(" + ", ".join("n" if s is None else str(s) for s in shape) + ")"
        raise ValueError(f"{name} must have shape {want}, got {arr.shape}")
    if not np.all(np.isfinite(arr)):
        raise ValueError(f"{name} must be finite, got {arr.tolist()}")
    return arr


def _positive(value: float, name: str) -> float:
    if not (math.isfinite(value) and value > 0.0):
        raise ValueError(f"{name} must be a finite number > 0, got {value!r}")
    return float(value)


def check_convex_polygon(vertices: object, name: str = "region_vertices") -> np.ndarray:
    """Validate a convex CCW polygon and return it as a (K, 2) float64 array.

    Raises:
        ValueError: naming ``name`` when the array is not (K >= 3, 2), not finite, has
            coincident consecutive vertices, zero area, clockwise order, or is not convex
            (collinear vertices are allowed).
    """
    P = _points(vertices, name, (None, 2))
    if P.shape[0] < 3:
        raise ValueError(f"{name} needs at least 3 vertices, got {P.shape[0]}")
    scale = float(np.max(np.abs(P - P.mean(axis=0)))) or 1.0
    e = np.roll(P, -1, axis=0) - P
    elen = np.hypot(e[:, 0], e[:, 1])
    if np.any(elen <= 1e-12 * scale):
        k = int(np.argmin(elen))
        raise ValueError(f"{name}: vertices {k} and {(k + 1) % len(P)} coincide (degenerate)")
    area = _area(P)
    if abs(area) <= 1e-12 * scale * scale:
        raise ValueError(f"{name} is degenerate: its area is {area:.3g} km^2")
    if area < 0.0:
        raise ValueError(f"{name} is clockwise; give the vertices counter-clockwise")
    en = np.roll(e, -1, axis=0)
    cross = e[:, 0] * en[:, 1] - e[:, 1] * en[:, 0]
    turn = np.arctan2(cross, np.sum(e * en, axis=1))
    if np.any(cross < -1e-12 * elen * np.roll(elen, -1)) or abs(turn.sum() - 2 * math.pi) > 1e-6:
        k = int(np.argmin(cross)) + 1
        raise ValueError(f"{name} is not convex (reflex or winding turn at vertex {k % len(P)})")
    return P


def _clip(P: np.ndarray, a: np.ndarray, c: float) -> np.ndarray:
    out = np.zeros((P.shape[0] + 1, 2))
    n = clip_halfplane(np.ascontiguousarray(P), P.shape[0], a[0], a[1], c, out)
    return out[:n]


def _unit(deg: float) -> np.ndarray:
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
    O = _points(center_xy, "center_xy", (2,))
    R = _positive(radius_km, "radius_km")
    _check_bearings(bearing_lo_deg, bearing_hi_deg)
    e_lo, e_hi = _unit(bearing_lo_deg), _unit(bearing_hi_deg)
    e_mid = _unit(0.5 * (bearing_lo_deg + bearing_hi_deg))
    c_lo = O + R * e_lo
    S = _clip(D, np.array([e_lo[1], -e_lo[0]]), e_lo[1] * O[0] - e_lo[0] * O[1])  # left of ray lo
    S = _clip(S, np.array([-e_hi[1], e_hi[0]]), -e_hi[1] * O[0] + e_hi[0] * O[1])  # right of hi
    S = _clip(S, -e_mid, float(-e_mid @ c_lo))  # beyond the chord C_lo-C_hi
    if S.shape[0] < 3 or _area(S) <= 0.0:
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
    O = _points(center_xy, "center_xy", (2,))
    R = _positive(radius_km, "radius_km")
    _check_bearings(bearing_lo_deg, bearing_hi_deg)
    if not isinstance(count, int | np.integer) or count < 1:
        raise ValueError(f"count must be an integer >= 1, got {count!r}")
    c_lo, c_hi = O + R * _unit(bearing_lo_deg), O + R * _unit(bearing_hi_deg)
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
    pts = _points(points_xy, "points_xy", (None, 2))
    return np.array([closest_point_on_boundary(x, y, D) for x, y in pts]).reshape(-1, 2)


# ---- SPEC 4.3 DIVIDE: boundary positions are arclength parameters t (unrolled past 1 lap)


def _arclength(P: np.ndarray) -> tuple[np.ndarray, float]:
    e = np.roll(P, -1, axis=0) - P
    cum = np.concatenate([[0.0], np.cumsum(np.hypot(e[:, 0], e[:, 1]))])
    return cum[:-1], float(cum[-1])


def _at(P: np.ndarray, cum: np.ndarray, per: float, t: float) -> np.ndarray:
    t = t % per
    k = min(int(np.searchsorted(cum, t, side="right")) - 1, len(P) - 1)
    q = P[(k + 1) % len(P)]
    nxt = cum[k + 1] if k + 1 < len(P) else per
    return P[k] + (t - cum[k]) / (nxt - cum[k]) * (q - P[k])


def _param(P: np.ndarray, cum: np.ndarray, per: float, x: np.ndarray) -> float:
    e = np.roll(P, -1, axis=0) - P
    s = np.clip(np.sum((x - P) * e, axis=1) / np.sum(e * e, axis=1), 0.0, 1.0)
    d = np.hypot(*(P + s[:, None] * e - x).T)
    k = int(np.argmin(d))
    return float(cum[k] + s[k] * (per - cum[k] if k + 1 == len(P) else cum[k + 1] - cum[k]))


def _vertex_params(cum: np.ndarray, per: float, ta: float, tb: float) -> np.ndarray:
    ts = np.concatenate([cum + j * per for j in range(int(ta // per), int(tb // per) + 1)])
    return ts[(ts > ta) & (ts < tb)]


def _arc_polygon(P: np.ndarray, cum: np.ndarray, per: float, ta: float, tb: float) -> np.ndarray:
    """Polygon of the CCW boundary arc ta -> tb closed by the chord (the region of F)."""
    ts = np.concatenate([[ta], _vertex_params(cum, per, ta, tb), [tb]])
    Q = np.array([_at(P, cum, per, t) for t in ts])
    keep = np.hypot(*(Q - np.roll(Q, 1, axis=0)).T) > 1e-12 * (1.0 + np.abs(Q).max())
    return Q[keep] if keep.sum() >= 3 else Q


def _solve(P: np.ndarray, cum: np.ndarray, per: float, ta: float, lo: float, hi: float, req: float):
    """Closed form for F(ta, y) = req, y in [lo, hi]: F is linear in y on each edge (SPEC 4.3)."""
    ts = np.concatenate([[lo], _vertex_params(cum, per, lo, hi), [hi]])
    F = [_area(_arc_polygon(P, cum, per, ta, t)) if t > ta else 0.0 for t in ts]
    for j in range(len(ts) - 1):
        if F[j + 1] >= req:
            frac = (req - F[j]) / (F[j + 1] - F[j]) if F[j + 1] > F[j] else 1.0
            return ts[j] + min(1.0, max(0.0, frac)) * (ts[j + 1] - ts[j])
    return hi


def _divide(P: np.ndarray, sites: np.ndarray, areas: np.ndarray) -> list[np.ndarray]:
    n = len(sites)
    if n == 1:
        return [P]
    cum, per = _arclength(P)
    order = np.argsort([_param(P, cum, per, s) for s in sites], kind="stable")
    t = np.array([_param(P, cum, per, s) for s in sites[order]])
    a = areas[order].copy()
    a[-1] = _area(P) - a[:-1].sum()  # renormalise: kills round-off drift
    rest = _area(P) - (_area(_arc_polygon(P, cum, per, t[0], t[-1])) if t[-1] > t[0] else 0.0)
    if rest <= a[-1]:  # case A: cut from s_1
        for k in range(1, n):
            req = a[:k].sum()
            if t[k] > t[0] and _area(_arc_polygon(P, cum, per, t[0], t[k])) >= req:
                y = _solve(P, cum, per, t[0], t[k - 1], t[k], req)
                right = _arc_polygon(P, cum, per, t[0], y)
                left = _arc_polygon(P, cum, per, y, t[0] + per)
                split = (np.arange(k), np.arange(k, n))
                break
        else:
            raise AssertionError("DIVIDE case A found no root")  # unreachable (SPEC 4.3 proof)
    else:  # case B: carve out the last site alone
        z = _solve(P, cum, per, t[-1], t[-1], t[0] + per, a[-1])
        right = _arc_polygon(P, cum, per, t[-1], z)
        left = _arc_polygon(P, cum, per, z, t[-1] + per)
        split = (np.array([n - 1]), np.arange(n - 1))
    pieces: list[np.ndarray] = [P] * n
    for poly, idx in zip((right, left), split):
        for j, piece in zip(idx, _divide(poly, sites[order][idx], a[idx])):
            pieces[order[j]] = piece
    return pieces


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
    sites = _points(anchors_xy, "anchors_xy", (None, 2))
    a = _points(areas, "areas", (len(sites),))
    if len(sites) == 0:
        raise ValueError("anchors_xy must hold at least one anchor")
    snapped = project_to_boundary(P, sites)
    for i, (s, q) in enumerate(zip(sites, snapped)):
        dist = float(np.hypot(*(s - q)))
        if dist > ON_BOUNDARY_KM:
            raise ValueError(
                f"anchors_xy[{i}] = {s.tolist()} is {dist:.6g} km from the boundary of "
                f"region_vertices (allowed {ON_BOUNDARY_KM} km); use project_to_boundary()"
            )
    if np.any(a <= 0.0):
        i = int(np.argmin(a))
        raise ValueError(f"areas[{i}] = {a[i]!r} km^2; every share must be > 0")
    total = _area(P)
    if abs(a.sum() - total) > AREA_RTOL * total:
        raise ValueError(
            f"areas sum to {a.sum()!r} km^2 but region_vertices has area {total!r} km^2 "
            f"(allowed relative difference {AREA_RTOL})"
        )
    return [_tidy(piece) for piece in _divide(P, snapped, a)]


def _track_direction(Q: np.ndarray, mode: TrackDirection, axis_deg: float | None) -> np.ndarray:
    if mode is TrackDirection.MIN_WIDTH:  # SPEC 4.4: parallel to the edge of minimum width
        e = np.roll(Q, -1, axis=0) - Q
        u = e / np.hypot(*e.T)[:, None]
        widths = [np.max((Q - Q[k]) @ np.array([-u[k, 1], u[k, 0]])) for k in range(len(Q))]
        return u[int(np.argmin(widths))]
    if mode is TrackDirection.CROSS_THREAT_AXIS:  # perpendicular to the threat axis
        return _unit(axis_deg + 90.0)
    raise ValueError(f"unknown track direction {mode!r}")


def _chord(Q: np.ndarray, nrm: np.ndarray, d: np.ndarray, level: float) -> np.ndarray:
    g = Q @ nrm - level
    gn, Qn = np.roll(g, -1), np.roll(Q, -1, axis=0)
    pts = [Q[g == 0.0]]
    cut = g * gn < 0.0
    t = g[cut] / (g[cut] - gn[cut])
    pts.append(Q[cut] + t[:, None] * (Qn[cut] - Q[cut]))
    pts = np.concatenate(pts)
    s = pts @ d
    return np.array([pts[np.argmin(s)], pts[np.argmax(s)]])


def sweep_path(
    piece_vertices: object,
    anchor_xy: object,
    swath_km: float,
    direction: TrackDirection | str = TrackDirection.MIN_WIDTH,
    *,
    center_xy: object | None = None,
    threat_axis_deg: float | None = None,
) -> np.ndarray:
    """SPEC 4.4 boustrophedon waypoints covering a convex piece.

    Tracks are chords of the piece at offsets W/2, 3W/2, ... from its supporting line
    (the last clamped to w - W/2; a piece narrower than W gets one track at w/2). The
    first track is the outermost one with the endpoint nearest the anchor, entered there.

    Args:
        piece_vertices: (K, 2) convex CCW piece (km).
        anchor_xy: (2,) the defender's anchor (km).
        swath_km: swath width W (km), > 0.
        direction: ``"min_width"`` (tracks parallel to the edge of minimum width) or
            ``"cross_threat_axis"`` (tracks perpendicular to the threat axis).
        center_xy: (2,) centre O (km); for ``cross_threat_axis`` the axis is the bearing
            from O to the piece's centroid.
        threat_axis_deg: explicit threat-axis bearing (deg), instead of ``center_xy``.

    Returns:
        (2 n_tracks, 2) waypoints (km): entry and exit of each track in flying order.
    """
    Q = check_convex_polygon(piece_vertices, "piece_vertices")
    anchor = _points(anchor_xy, "anchor_xy", (2,))
    W = _positive(swath_km, "swath_km")
    try:
        mode = TrackDirection(direction)
    except ValueError:
        valid = [m.value for m in TrackDirection]
        raise ValueError(f"direction={direction!r} is not valid; choose one of {valid}") from None
    if mode is TrackDirection.CROSS_THREAT_AXIS:
        if (center_xy is None) == (threat_axis_deg is None):
            raise ValueError("cross_threat_axis needs exactly one of center_xy, threat_axis_deg")
        if threat_axis_deg is None:
            dx, dy = _centroid(Q) - _points(center_xy, "center_xy", (2,))
            threat_axis_deg = math.degrees(math.atan2(dy, dx))
    d = _track_direction(Q, mode, threat_axis_deg)
    nrm = np.array([-d[1], d[0]])
    h = Q @ nrm
    w = float(h.max() - h.min())
    n_tr = max(1, math.ceil(w / W - 1e-9))
    offsets = [0.5 * w] if n_tr == 1 else [min((k + 0.5) * W, w - 0.5 * W) for k in range(n_tr)]
    tracks = [_chord(Q, nrm, d, h.min() + o) for o in offsets]
    ends = np.array([tracks[0], tracks[-1]])  # (2 tracks, 2 ends, 2)
    first, side = np.unravel_index(np.argmin(np.hypot(*(ends - anchor).T).T), (2, 2))
    if first == 1:
        tracks = tracks[::-1]
    wps = []
    for tr in tracks:
        wps += [tr[side], tr[1 - side]]
        side = 1 - side
    return np.array(wps)


def _centroid(Q: np.ndarray) -> np.ndarray:
    Qn = np.roll(Q, -1, axis=0)
    w = Q[:, 0] * Qn[:, 1] - Qn[:, 0] * Q[:, 1]
    return np.sum((Q + Qn) * w[:, None], axis=0) / (3.0 * w.sum())


def coverage(piece_vertices: object, path_xy: object, swath_km: float, grid_km: float) -> float:
    """Fraction of the piece's grid points within swath/2 of the path polyline (SPEC 4.4).

    Args:
        piece_vertices: (K, 2) convex CCW piece (km).
        path_xy: (n, 2) waypoints (km), n >= 1.
        swath_km: swath width W (km).
        grid_km: spacing of the square sample grid (km), cell-centred on the bounding box.

    Returns:
        Covered fraction in [0, 1].
    """
    Q = check_convex_polygon(piece_vertices, "piece_vertices")
    path = _points(path_xy, "path_xy", (None, 2))
    W = _positive(swath_km, "swath_km")
    g = _positive(grid_km, "grid_km")
    if len(path) == 0:
        raise ValueError("path_xy must hold at least one waypoint")
    lo, hi = Q.min(axis=0), Q.max(axis=0)
    gx, gy = np.meshgrid(np.arange(lo[0] + g / 2, hi[0], g), np.arange(lo[1] + g / 2, hi[1], g))
    pts = np.column_stack([gx.ravel(), gy.ravel()])
    e = np.roll(Q, -1, axis=0) - Q
    side = e[:, 0] * (pts[:, 1, None] - Q[:, 1]) - e[:, 1] * (pts[:, 0, None] - Q[:, 0])
    pts = pts[np.all(side >= 0.0, axis=1)]
    if len(pts) == 0:
        raise ValueError(f"grid_km={grid_km!r} is too coarse: no grid point lies in the piece")
    a, b = path[:-1], path[1:]
    if len(path) == 1:
        a, b = path, path
    ab = b - a
    ll = np.maximum(np.sum(ab * ab, axis=1), 1e-300)
    s = np.clip(((pts[:, None, :] - a) * ab).sum(axis=2) / ll, 0.0, 1.0)
    dist = np.hypot(*(a + s[..., None] * ab - pts[:, None, :]).transpose(2, 0, 1)).min(axis=1)
    return float(np.mean(dist <= 0.5 * W * (1.0 + 1e-12)))
