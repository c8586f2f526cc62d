"""Parallel (boustrophedon) sweep paths over a convex piece, and their coverage (SPEC 4.4)."""

from __future__ import annotations

import math

import numpy as np

from uavintercept.config.options import TrackDirection
from uavintercept.config.polygons import check_convex_polygon, check_points, check_positive
from uavintercept.rules.search.partition import clip_polygon, unit_vector
from uavintercept.rules.voronoi.polygon import area_centroid


def _track_direction(Q: np.ndarray, mode: TrackDirection, axis_deg: float | None) -> np.ndarray:
    if mode is TrackDirection.MIN_WIDTH:  # SPEC 4.4: parallel to the edge of minimum width
        e = np.roll(Q, -1, axis=0) - Q
        u = e / np.hypot(*e.T)[:, None]
        widths = [np.max((Q - Q[k]) @ np.array([-u[k, 1], u[k, 0]])) for k in range(len(Q))]
        return u[int(np.argmin(widths))]
    if mode is TrackDirection.CROSS_THREAT_AXIS:  # perpendicular to the threat axis
        return unit_vector(axis_deg + 90.0)
    raise ValueError(f"unknown track direction {mode!r}")


def _track(Q: np.ndarray, nrm: np.ndarray, d: np.ndarray, level: float, W: float) -> np.ndarray:
    """Chord of Q on the line nrm.q = level, plus end legs along the boundary to the extreme
    points (along d) of Q within the swath strip |nrm.q - level| <= W/2, which puts every
    point of that strip within W/2 of the polyline."""
    g = Q @ nrm - level
    gn, Qn = np.roll(g, -1), np.roll(Q, -1, axis=0)
    cut = g * gn < 0.0
    t = g[cut] / (g[cut] - gn[cut])
    pts = np.concatenate([Q[g == 0.0], Q[cut] + t[:, None] * (Qn[cut] - Q[cut])])
    s = pts @ d
    chord = [pts[np.argmin(s)], pts[np.argmax(s)]]
    strip = clip_polygon(clip_polygon(Q, nrm, level + 0.5 * W), -nrm, -(level - 0.5 * W))
    ss, lat = strip @ d, np.abs(strip @ nrm - level)
    tol = 1e-9 * (1.0 + float(np.abs(Q).max()))
    first = strip[np.argmin(np.where(ss <= ss.min() + tol, lat, np.inf))]  # nearest the line
    last = strip[np.argmin(np.where(ss >= ss.max() - tol, lat, np.inf))]
    wps = chord.copy()
    if np.hypot(*(first - chord[0])) > tol:
        wps.insert(0, first)
    if np.hypot(*(last - chord[1])) > tol:
        wps.append(last)
    return np.array(wps)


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

    Tracks are chords of the piece at offsets W/2, 3W/2, ... from its supporting line (the
    last clamped to w - W/2; a piece narrower than W gets one track at w/2). Each chord gets
    short end legs along the boundary to the extreme points of its swath strip, so that
    slanted ends are covered. The path starts at the outer track end nearest the anchor.

    Args:
        piece_vertices: (K, 2) convex CCW piece (km).
        anchor_xy: (2,) the defender's anchor (km).
        swath_km: swath width W (km), > 0.
        direction: ``"min_width"`` (tracks parallel to the edge of minimum width) or
            ``"cross_threat_axis"`` (tracks perpendicular to the threat axis).
        center_xy: (2,) centre O (km); for ``cross_threat_axis`` the threat axis is the
            bearing from O to the piece's centroid.
        threat_axis_deg: explicit threat-axis bearing (deg), instead of ``center_xy``.

    Returns:
        (n_wp, 2) waypoints (km) in flying order; the caller flies the anchor to the first
        one, and after the last flies the pattern in reverse (SPEC 4.4 ordering).
    """
    Q = check_convex_polygon(piece_vertices, "piece_vertices")
    anchor = check_points(anchor_xy, "anchor_xy", (2,))
    W = check_positive(swath_km, "swath_km")
    try:
        mode = TrackDirection.parse(direction)
    except ValueError:
        valid = list(TrackDirection.configurable())
        raise ValueError(f"direction={direction!r} is not valid; choose one of {valid}") from None
    return piece_sweep(Q, anchor, W, mode, center_xy, threat_axis_deg)


def piece_sweep(
    Q: np.ndarray,
    anchor: np.ndarray,
    W: float,
    mode: TrackDirection,
    center_xy: object | None = None,
    threat_axis_deg: float | None = None,
) -> np.ndarray:
    """:func:`sweep_path` of a piece already checked (the search plan's pieces come from
    the partition): (K, 2) float64 CCW ``Q``, (2,) ``anchor``, ``W`` > 0 km, a parsed mode."""
    if mode is TrackDirection.CROSS_THREAT_AXIS:
        if (center_xy is None) == (threat_axis_deg is None):
            raise ValueError("cross_threat_axis needs exactly one of center_xy, threat_axis_deg")
        if threat_axis_deg is not None and not math.isfinite(threat_axis_deg):
            raise ValueError(f"threat_axis_deg must be a finite bearing, got {threat_axis_deg!r}")
        if threat_axis_deg is None:
            _, cx, cy = area_centroid(Q, len(Q))
            ox, oy = check_points(center_xy, "center_xy", (2,))
            threat_axis_deg = math.degrees(math.atan2(cy - oy, cx - ox))
    d = _track_direction(Q, mode, threat_axis_deg)
    nrm = np.array([-d[1], d[0]])
    h = Q @ nrm
    w = float(h.max() - h.min())
    n_tr = max(1, math.ceil(w / W - 1e-9))
    offsets = [0.5 * w] if n_tr == 1 else [min((k + 0.5) * W, w - 0.5 * W) for k in range(n_tr)]
    tracks = [_track(Q, nrm, d, h.min() + o, W) for o in offsets]
    ends = np.array([tracks[0][0], tracks[0][-1], tracks[-1][0], tracks[-1][-1]])
    first = int(np.argmin(np.hypot(*(ends - anchor).T)))  # SPEC 4.4: start nearest the anchor
    tracks = tracks if first < 2 else tracks[::-1]
    forward = first % 2 == 0
    wps = []
    for tr in tracks:  # boustrophedon: alternate the flying direction
        wps.append(tr if forward else tr[::-1])
        forward = not forward
    return np.concatenate(wps)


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
    path = check_points(path_xy, "path_xy", (None, 2))
    W = check_positive(swath_km, "swath_km")
    g = check_positive(grid_km, "grid_km")
    if len(path) == 0:
        raise ValueError("path_xy must hold at least one waypoint")
    return piece_coverage(Q, path, W, g)


def piece_coverage(Q: np.ndarray, path: np.ndarray, W: float, g: float) -> float:
    """:func:`coverage` of arguments already checked (the search plan's own pieces)."""
    lo, hi = Q.min(axis=0), Q.max(axis=0)
    gx, gy = np.meshgrid(np.arange(lo[0] + g / 2, hi[0], g), np.arange(lo[1] + g / 2, hi[1], g))
    pts = np.column_stack([gx.ravel(), gy.ravel()])
    e = np.roll(Q, -1, axis=0) - Q
    side = e[:, 0] * (pts[:, 1, None] - Q[:, 1]) - e[:, 1] * (pts[:, 0, None] - Q[:, 0])
    pts = pts[np.all(side >= 0.0, axis=1)]
    if len(pts) == 0:
        raise ValueError(f"grid_km={g!r} is too coarse: no grid point lies in the piece")
    a, b = path[:-1], path[1:]
    if len(path) == 1:
        a, b = path, path
    ab = b - a
    ll = np.maximum(np.sum(ab * ab, axis=1), 1e-300)
    s = np.clip(((pts[:, None, :] - a) * ab).sum(axis=2) / ll, 0.0, 1.0)
    dist = np.hypot(*(a + s[..., None] * ab - pts[:, None, :]).transpose(2, 0, 1)).min(axis=1)
    return float(np.mean(dist <= 0.5 * W * (1.0 + 1e-12)))
