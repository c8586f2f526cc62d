"""Shared test helpers: random convex regions and small scenarios."""

from __future__ import annotations

import numpy as np
import pytest

from uavintercept.scenario import load_scenario


def random_convex_polygon(rng: np.random.Generator, k: int, scale: float = 100.0) -> np.ndarray:
    """A random strictly convex CCW polygon with about ``k`` vertices (K, 2), km.

    Points on a randomly stretched and rotated ellipse at sorted random angles.
    """
    while True:
        ang = np.sort(rng.uniform(0, 2 * np.pi, k))
        if np.diff(np.concatenate([ang, ang[:1] + 2 * np.pi])).max() > np.pi * 0.9:
            continue
        ax, ay = scale * rng.uniform(0.4, 1.0, 2)
        rot = rng.uniform(0, 2 * np.pi)
        x, y = ax * np.cos(ang), ay * np.sin(ang)
        c, s = np.cos(rot), np.sin(rot)
        pts = np.stack([c * x - s * y, s * x + c * y], axis=1) + rng.uniform(-20, 20, 2)
        e = np.roll(pts, -1, axis=0) - pts
        turn = e[:, 0] * np.roll(e, -1, axis=0)[:, 1] - e[:, 1] * np.roll(e, -1, axis=0)[:, 0]
        if (turn > 1e-6 * scale**2).all():
            return pts


@pytest.fixture
def fig8():
    """The seed-fig8 preset."""
    return load_scenario("seed-fig8")


@pytest.fixture
def montecarlo():
    """The seed-montecarlo preset."""
    return load_scenario("seed-montecarlo")
