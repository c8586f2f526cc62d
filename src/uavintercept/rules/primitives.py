"""Scalar geometry primitives shared by every kernel (Numba, ``cache=True``).

Conventions (SPEC §0): lengths in km, angles in radians, headings counter-clockwise
from +x, polygons as ``(K, 2)`` float64 vertex arrays in counter-clockwise order.
Every function here is a scalar building block meant to be called from other
``@njit`` kernels; none allocates more than a tuple.
"""

from __future__ import annotations

import math

import numpy as np

from uavintercept.compile.jit import njit

TWO_PI = 2.0 * math.pi


@njit(cache=True)
def wrap_angle(a: float) -> float:
    """Map an angle to (-pi, pi] (SPEC §0 ``wrap``).

    Exactly -pi maps to +pi, so a turn of exactly half a circle is always
    counter-clockwise (the explicit tie-break of DESIGN.md).
    """
    if -math.pi < a <= math.pi:
        return a
    x = a + math.pi
    if TWO_PI <= x < 2.0 * TWO_PI:
        x -= TWO_PI  # = x % TWO_PI: exact by Sterbenz's lemma, as fmod is
    elif -TWO_PI < x < 0.0:
        x += TWO_PI  # = x % TWO_PI (Python's modulo adds the divisor to fmod's x)
    else:
        x = x % TWO_PI  # Python-style modulo: result in [0, 2 pi)
    if x == 0.0:
        return math.pi
    return x - math.pi


@njit(cache=True)
def cos_sin(angle: float, memo: np.ndarray) -> tuple[float, float]:
    """(cos, sin) of ``angle`` (rad), read from ``memo`` (3,) when it holds that very angle.

    ``memo`` is (angle, cos, sin) of some angle, as ``kernels.motion.move_episode`` leaves
    for each agent's new heading, or NaN (never matches): the values returned are always
    ``math.cos(angle), math.sin(angle)``, bit for bit.
    """
    if memo[0] == angle:
        return memo[1], memo[2]
    return math.cos(angle), math.sin(angle)


@njit(cache=True)
def farther_than(dx: float, dy: float, limit_km: float) -> bool:
    """``math.hypot(dx, dy) > limit_km``, exactly, without the hypot where squares decide.

    Where |d|^2 is above 4 limit^2 or below limit^2 / 4 the answer cannot depend on
    rounding (a factor 4 against errors of a few ulps; limits under 1e-150 km, where the
    squares could underflow, always take the hypot).
    """
    d2 = dx * dx + dy * dy
    if limit_km > 1e-150:
        l2 = limit_km * limit_km
        if d2 > 4.0 * l2:
            return True
        if d2 < 0.25 * l2:
            return False
    return math.hypot(dx, dy) > limit_km


@njit(cache=True)
def cross2(ax: float, ay: float, bx: float, by: float) -> float:
    """2-D cross product a_x b_y - a_y b_x."""
    return ax * by - ay * bx


@njit(cache=True)
def point_in_convex(px: float, py: float, verts: np.ndarray, tol: float) -> bool:
    """True when (px, py) lies in the convex CCW polygon ``verts`` (K, 2), boundary included.

    ``tol`` (km) widens the polygon: a point at most ``tol`` outside an edge line counts as in.
    """
    n = verts.shape[0]
    for k in range(n):
        j = k + 1 if k + 1 < n else 0  # (k + 1) % n without a division
        ex = verts[j, 0] - verts[k, 0]
        ey = verts[j, 1] - verts[k, 1]
        length = math.hypot(ex, ey)
        if length == 0.0:
            continue
        # signed distance to the left of edge k -> j; negative means outside
        if cross2(ex, ey, px - verts[k, 0], py - verts[k, 1]) / length < -tol:
            return False
    return True


@njit(cache=True)
def closest_point_on_segment(
    px: float, py: float, ax: float, ay: float, bx: float, by: float
) -> tuple[float, float]:
    """Closest point to (px, py) on the segment a-b."""
    ex = bx - ax
    ey = by - ay
    ee = ex * ex + ey * ey
    if ee == 0.0:
        return ax, ay
    s = ((px - ax) * ex + (py - ay) * ey) / ee
    s = min(1.0, max(0.0, s))
    return ax + s * ex, ay + s * ey


@njit(cache=True)
def closest_point_on_boundary(px: float, py: float, verts: np.ndarray) -> tuple[float, float]:
    """Closest point to (px, py) on the boundary of the polygon ``verts`` (K, 2)."""
    n = verts.shape[0]
    best = np.inf
    bx = verts[0, 0]
    by = verts[0, 1]
    for k in range(n):
        j = k + 1 if k + 1 < n else 0  # (k + 1) % n without a division
        qx, qy = closest_point_on_segment(
            px, py, verts[k, 0], verts[k, 1], verts[j, 0], verts[j, 1]
        )
        dd = (qx - px) ** 2 + (qy - py) ** 2
        if dd < best:
            best = dd
            bx = qx
            by = qy
    return bx, by


@njit(cache=True)
def project_to_convex(px: float, py: float, verts: np.ndarray) -> tuple[float, float]:
    """Euclidean projection of (px, py) onto the convex CCW polygon ``verts`` (K, 2).

    Points inside are returned unchanged; points outside go to the nearest boundary point.
    """
    if point_in_convex(px, py, verts, 0.0):
        return px, py
    return closest_point_on_boundary(px, py, verts)


@njit(cache=True)
def bearing_to(px: float, py: float, tx: float, ty: float) -> float:
    """Heading (rad) from (px, py) to (tx, ty), km (``math.atan2``)."""
    return math.atan2(ty - py, tx - px)
