"""Padded convex-polygon kernels: half-plane clipping, area and centroid, projection, chords.

Conventions (SPEC §0): km, CCW vertices. A *padded* polygon is a ``(Kmax, 2)`` float64
buffer whose first ``n`` rows are the vertices; rows ``n:`` are ignored. Every function is
``@njit(cache=True)`` and meant to be called from other kernels (or from Python in tests).
"""

from __future__ import annotations

import math

import numpy as np

from uavintercept.compile.jit import njit
from uavintercept.rules.primitives import (
    closest_point_on_boundary,
    closest_point_on_segment,
    cross2,
    project_to_convex,
)

# A vertex closer than this (km) to a clip line counts as lying on it: it is kept and no
# intersection is created next to it, so the output has no near-duplicate vertices.
ON_LINE_KM = 1e-10


@njit(cache=True)
def project_into(px: float, py: float, verts: np.ndarray) -> tuple[float, float]:
    """``geom.project_to_convex``, with a cheap exact test for the common inside case first.

    A point with every edge cross product >= 0 is one ``point_in_convex`` accepts (the same
    products, before its division by the edge length), so it is returned as is. A point
    outside edge k by ``point_in_convex``'s own test of that edge (the product divided by
    the edge length, below zero) is one it rejects, so it goes straight to the nearest
    boundary point; any other point goes through ``project_to_convex`` unchanged.
    """
    n = verts.shape[0]
    for k in range(n):
        j = k + 1 if k + 1 < n else 0  # (k + 1) % n without a division
        ex = verts[j, 0] - verts[k, 0]
        ey = verts[j, 1] - verts[k, 1]
        c = cross2(ex, ey, px - verts[k, 0], py - verts[k, 1])
        if c < 0.0:
            length = math.hypot(ex, ey)
            if length != 0.0 and c / length < 0.0:
                return closest_point_on_boundary(px, py, verts)
            return project_to_convex(px, py, verts)
    return px, py


@njit(cache=True)
def clip_halfplane(src: np.ndarray, n: int, ax: float, ay: float, c: float, dst: np.ndarray) -> int:
    """Sutherland-Hodgman clip of a convex polygon by the half-plane {q : a.q <= c}.

    Args:
        src: (Kmax, 2) float64 padded CCW polygon; the first ``n`` rows are read.
        n: number of vertices of ``src``.
        ax, ay: half-plane normal a (any non-zero length; it points *out* of the kept side).
        c: offset, in the units of a.q.
        dst: (>= n + 1, 2) float64 output buffer (must not alias ``src``).

    Returns:
        The vertex count written to ``dst`` (0 when nothing is kept). Vertices within
        ``ON_LINE_KM`` of the line count as on it and are kept unchanged.
    """
    return clip_halfplane_norm(src, n, ax, ay, c, dst, math.hypot(ax, ay))


@njit(cache=True)
def clip_halfplane_norm(
    src: np.ndarray, n: int, ax: float, ay: float, c: float, dst: np.ndarray, norm: float
) -> int:
    """:func:`clip_halfplane` with ``norm = math.hypot(ax, ay)`` already computed."""
    if norm == 0.0:  # a = 0: the half-plane is everything (c >= 0) or nothing
        if c < 0.0:
            return 0
        for k in range(n):
            dst[k, 0] = src[k, 0]
            dst[k, 1] = src[k, 1]
        return n
    m = 0
    if n == 0:
        return 0
    s0 = (ax * src[0, 0] + ay * src[0, 1] - c) / norm  # signed distance, > 0 outside
    sq = s0
    for k in range(n):
        j = k + 1 if k + 1 < n else 0  # (k + 1) % n without a division
        px, py = src[k, 0], src[k, 1]
        qx, qy = src[j, 0], src[j, 1]
        sp = sq  # each vertex's distance is computed once
        sq = (ax * qx + ay * qy - c) / norm if j != 0 else s0
        if sp <= ON_LINE_KM:  # p inside or on the line: keep it
            dst[m, 0] = px
            dst[m, 1] = py
            m += 1
        if (sp < -ON_LINE_KM and sq > ON_LINE_KM) or (sp > ON_LINE_KM and sq < -ON_LINE_KM):
            t = sp / (sp - sq)  # edge p -> q strictly crosses the line
            dst[m, 0] = px + t * (qx - px)
            dst[m, 1] = py + t * (qy - py)
            m += 1
    return m


@njit(cache=True)
def area_centroid(verts: np.ndarray, n: int) -> tuple[float, float, float]:
    """Signed area (km^2, > 0 for CCW) and centroid (km) of a padded polygon.

    Args:
        verts: (Kmax, 2) float64 padded polygon.
        n: vertex count.

    Returns:
        ``(area, cx, cy)``. A degenerate polygon (zero area) gets the mean of its
        vertices as centroid; ``n == 0`` gives ``(0, nan, nan)``.
    """
    if n == 0:
        return 0.0, np.nan, np.nan
    ox, oy = verts[0, 0], verts[0, 1]  # shoelace relative to vertex 0, for accuracy
    s = 0.0
    sx = 0.0
    sy = 0.0
    for k in range(n):
        j = k + 1 if k + 1 < n else 0  # (k + 1) % n without a division
        x0, y0 = verts[k, 0] - ox, verts[k, 1] - oy
        x1, y1 = verts[j, 0] - ox, verts[j, 1] - oy
        w = x0 * y1 - x1 * y0
        s += w
        sx += (x0 + x1) * w
        sy += (y0 + y1) * w
    area = 0.5 * s
    if area == 0.0:
        mx = 0.0
        my = 0.0
        for k in range(n):
            mx += verts[k, 0]
            my += verts[k, 1]
        return 0.0, mx / n, my / n
    return area, ox + sx / (6.0 * area), oy + sy / (6.0 * area)


@njit(cache=True)
def closest_point_convex(px: float, py: float, verts: np.ndarray, n: int) -> tuple[float, float]:
    """Exact Euclidean projection of (px, py) onto a padded convex CCW polygon.

    Args:
        px, py: the point (km).
        verts: (Kmax, 2) float64 padded polygon.
        n: vertex count; ``n == 0`` gives ``(nan, nan)``, ``n <= 2`` a point or a segment.

    Returns:
        The point of the polygon nearest (px, py): the point itself when inside.
    """
    if n == 0:
        return np.nan, np.nan
    if n == 1:
        return verts[0, 0], verts[0, 1]
    if n == 2:
        return closest_point_on_segment(px, py, verts[0, 0], verts[0, 1], verts[1, 0], verts[1, 1])
    return project_into(px, py, verts[:n])  # SPEC 2.4: I* = argmin over V_a of |q - O|


@njit(cache=True)
def clip_segment_to_disk(
    ax: float, ay: float, bx: float, by: float, cx: float, cy: float, r: float
) -> tuple[float, float, float]:
    """Part of the segment a-b inside the closed disk (c, r): its length and midpoint.

    Used for SPEC 2.4's overlap mode (B_g ∩ E, its length L'_g and midpoint M'_g).

    Returns:
        ``(length, mx, my)`` in km; ``(0, nan, nan)`` when the segment misses the disk, and
        ``(0, x, y)`` when it only touches it (or a == b lies inside).
    """
    dx = bx - ax
    dy = by - ay
    fx = ax - cx
    fy = ay - cy
    aa = dx * dx + dy * dy
    if aa == 0.0:  # a point
        if fx * fx + fy * fy <= r * r:
            return 0.0, ax, ay
        return 0.0, np.nan, np.nan
    # |f + s d|^2 = r^2  ->  aa s^2 + 2 bb s + cc = 0
    bb = fx * dx + fy * dy
    cc = fx * fx + fy * fy - r * r
    disc = bb * bb - aa * cc
    if disc < 0.0:
        return 0.0, np.nan, np.nan
    root = math.sqrt(disc)
    s0 = max(0.0, (-bb - root) / aa)
    s1 = min(1.0, (-bb + root) / aa)
    if s1 < s0:
        return 0.0, np.nan, np.nan
    sm = 0.5 * (s0 + s1)
    return (s1 - s0) * math.sqrt(aa), ax + sm * dx, ay + sm * dy
