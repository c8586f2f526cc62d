"""Slow, obviously-correct oracle for the velocity-obstacle evasion (SPEC 1.8).

Plain numpy, no shared code with the kernels: sample K headings, mark each one safe or unsafe
with a direct threat test (SPEC 1.2, written from the definitions: the angle between u_r and
the line of sight, or d_min for the line test), find the safe/unsafe transitions, and pick
the sampled safe heading with the smallest |Delta theta|.

Shapes: G geometries, n defenders per geometry, K sampled headings. Units: km, km/s, rad.
"""

from __future__ import annotations

import numpy as np

EPS_V_REL = 1e-9  # epsilon_v of SPEC 1.2, relative to the attacker speed


def sample_deltas(n_samples: int) -> np.ndarray:
    """(K,) heading changes -pi + (k + 1) 2 pi / K, i.e. K points of (-pi, pi]."""
    return -np.pi + (np.arange(n_samples) + 1.0) * (2.0 * np.pi / n_samples)


def threat_grid(
    attacker_xy: np.ndarray,
    headings_rad: np.ndarray,
    speed_km_s: np.ndarray,
    def_xy: np.ndarray,
    def_heading_rad: np.ndarray,
    def_speed_km_s: np.ndarray,
    threat_radius_km: float,
    *,
    line: bool = False,
    horizon_s: float = np.inf,
) -> np.ndarray:
    """(G, K) bool: is one defender a threat for each sampled attacker heading?

    attacker_xy (G, 2), headings_rad (G, K), speed_km_s (G,), def_xy (G, 2),
    def_heading_rad (G,), def_speed_km_s (G,).
    """
    px = (def_xy[:, 0] - attacker_xy[:, 0])[:, None]
    py = (def_xy[:, 1] - attacker_xy[:, 1])[:, None]
    dist = np.hypot(px, py)
    v = speed_km_s[:, None]
    urx = v * np.cos(headings_rad) - (def_speed_km_s * np.cos(def_heading_rad))[:, None]
    ury = v * np.sin(headings_rad) - (def_speed_km_s * np.sin(def_heading_rad))[:, None]
    ur = np.hypot(urx, ury)
    moving = ur > EPS_V_REL * v
    with np.errstate(invalid="ignore", divide="ignore"):
        if line:  # the seed: the line through the attacker along u_r cuts the circle
            d_min = np.abs(urx * py - ury * px) / ur
            hit = d_min < threat_radius_km
        else:  # forward cone: angle(u_r, p) < arcsin(min(1, d / D))
            gamma = np.arcsin(np.minimum(1.0, threat_radius_km / dist))
            alpha = np.arccos(np.clip((urx * px + ury * py) / (ur * dist), -1.0, 1.0))
            hit = alpha < gamma
        t_star = (urx * px + ury * py) / ur**2
    return moving & hit & (dist > 1e-9) & ~(t_star > horizon_s)


def unsafe_grid(
    attacker_xy: np.ndarray,
    headings_rad: np.ndarray,
    speed_km_s: np.ndarray,
    def_xy: np.ndarray,
    def_heading_rad: np.ndarray,
    def_speed_km_s: np.ndarray,
    threat_radius_km: float,
    *,
    line: bool = False,
) -> np.ndarray:
    """(G, K) bool: is any of n defenders a threat? def_* have a defender axis: (G, n, ...)."""
    unsafe = np.zeros(headings_rad.shape, dtype=bool)
    for i in range(def_xy.shape[1]):
        unsafe |= threat_grid(
            attacker_xy,
            headings_rad,
            speed_km_s,
            def_xy[:, i],
            def_heading_rad[:, i],
            def_speed_km_s[:, i],
            threat_radius_km,
            line=line,
        )
    return unsafe


def transitions(unsafe: np.ndarray, headings_rad: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Safe/unsafe changes between sample k and k + 1 (cyclically).

    Returns (mask (G, K) bool, location (G, K) rad: the midpoint of the two samples).
    """
    mask = unsafe != np.roll(unsafe, -1, axis=1)
    step = 2.0 * np.pi / headings_rad.shape[1]
    return mask, headings_rad + 0.5 * step


def minimal_safe_delta(unsafe: np.ndarray, deltas_rad: np.ndarray) -> np.ndarray:
    """(G,) the sampled safe Delta theta with the smallest |Delta theta| (NaN if none)."""
    cost = np.where(unsafe, np.inf, np.abs(deltas_rad)[None, :] - 1e-12 * (deltas_rad > 0))
    best = np.argmin(cost, axis=1)
    out = deltas_rad[best].astype(float)
    out[~np.isfinite(cost[np.arange(cost.shape[0]), best])] = np.nan
    return out


def angular_distance(a_rad: np.ndarray, b_rad: np.ndarray) -> np.ndarray:
    """|wrap(a - b)| in [0, pi]."""
    return np.abs((np.asarray(a_rad) - np.asarray(b_rad) + np.pi) % (2.0 * np.pi) - np.pi)
