"""Checks of the points and polygons a user gives (a scenario's region, the one-shot geometry
functions' arguments): plain NumPy, each raising ``ValueError`` that names the argument, the
value and what is allowed. Polygons are (K, 2) float64 vertex arrays in km, counter-clockwise."""

from __future__ import annotations

import math

import numpy as np

from uavintercept.libm import arctan2


def signed_area(P: np.ndarray) -> float:
    """The shoelace area of a polygon (K, 2), km^2: positive counter-clockwise."""
    x, y = P[:, 0], P[:, 1]
    return 0.5 * float(np.sum(x * np.roll(y, -1) - np.roll(x, -1) * y))


def check_points(value: object, name: str, shape: tuple[int | None, ...]) -> np.ndarray:
    """Return ``value`` as a finite float64 array of ``shape`` (None = any length).

    Raises:
        ValueError: naming ``name``, the shape or values found and the shape expected.
    """
    arr = np.ascontiguousarray(value, dtype=float)
    if arr.ndim != len(shape) or any(
        s is not None and s != a for s, a in zip(shape, arr.shape, strict=True)
    ):
        want = "(" + ", ".join("n" if s is None else str(s) for s in shape) + ")"
        raise ValueError(f"{name} must have shape {want}, got {arr.shape}")
    if not np.all(np.isfinite(arr)):
        raise ValueError(f"{name} must be finite, got {arr.tolist()}")
    return arr


def check_positive(value: float, name: str) -> float:
    """``value`` as a float, if it is a finite number > 0 (else ValueError naming ``name``)."""
    if not (isinstance(value, int | float | np.number) and math.isfinite(value) and value > 0.0):
        raise ValueError(f"{name} must be a finite number > 0, got {value!r}")
    return float(value)


def check_convex_polygon(vertices: object, name: str = "region_vertices") -> np.ndarray:
    """Validate a convex CCW polygon and return it as a (K, 2) float64 array.

    Raises:
        ValueError: naming ``name`` when the array is not (K >= 3, 2), not finite, has
            coincident consecutive vertices, zero area, clockwise order, or is not convex
            (collinear vertices are allowed).
    """
    P = check_points(vertices, name, (None, 2))
    if P.shape[0] < 3:
        raise ValueError(f"{name} needs at least 3 vertices, got {P.shape[0]}")
    scale = float(np.max(np.abs(P - P.mean(axis=0)))) or 1.0
    e = np.roll(P, -1, axis=0) - P
    elen = np.hypot(e[:, 0], e[:, 1])
    if np.any(elen <= 1e-12 * scale):
        k = int(np.argmin(elen))
        raise ValueError(f"{name}: vertices {k} and {(k + 1) % len(P)} coincide (degenerate)")
    area = signed_area(P)
    if abs(area) <= 1e-12 * scale * scale:
        raise ValueError(f"{name} is degenerate: its area is {area:.3g} km^2")
    if area < 0.0:
        raise ValueError(f"{name} is clockwise; give the vertices counter-clockwise")
    en = np.roll(e, -1, axis=0)
    cross = e[:, 0] * en[:, 1] - e[:, 1] * en[:, 0]
    turn = arctan2(cross, np.sum(e * en, axis=1))
    if np.any(cross < -1e-12 * elen * np.roll(elen, -1)) or abs(turn.sum() - 2 * math.pi) > 1e-6:
        k = int(np.argmin(cross)) + 1
        raise ValueError(f"{name} is not convex (reflex or winding turn at vertex {k % len(P)})")
    return P
