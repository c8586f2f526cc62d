"""Voronoi cells clipped to the convex region, by half-plane clipping (SPEC 2.1, 2.2, 2.7, 10.1).

V_a = D ∩ ⋂_i {q : (q - m_i).(x_i - x_a) <= 0}, m_i = (x_a + x_i)/2, built by successive
Sutherland-Hodgman clips of the region D (no scipy). A cell is a padded ``(K + P, 2)`` buffer
plus a vertex count (K region vertices, P other generators).

Shared edge with generator i: the cell vertices within ``ON_EDGE_KM`` of the bisector of
x_a and x_i; b1 and b2 are the extreme ones along t_i = perp(x_i - x_a) (b1 the smallest
t_i-coordinate, t_i the CCW rotation of x_i - x_a by 90 deg). L_i = |b2 - b1|,
M_i = (b1 + b2)/2; i is a Voronoi neighbour iff L_i > min_edge_km. Non-neighbours (and
coincident, inactive or skipped generators) get L_i = 0 and b1 = b2 = M_i = nan.
"""

from __future__ import annotations

import math

import numpy as np

from uavintercept.compile.jit import njit
from uavintercept.rules.primitives import project_to_convex
from uavintercept.rules.voronoi.polygon import (
    clip_halfplane_norm,
)

# SPEC 2.7: generators closer than this (km) to the site are skipped.
COINCIDENT_KM = 1e-9
# A cell vertex within this distance (km) of a bisector lies on that bisector (SPEC 2.1).
ON_EDGE_KM = 1e-9
# SPEC 0.5 geometry.min_edge_km: default neighbour threshold eps_len.
MIN_EDGE_KM = 1e-6


@njit(cache=True)
def clip_cell(
    sx: float, sy: float, gens: np.ndarray, gen_active: np.ndarray, region: np.ndarray
) -> tuple[np.ndarray, int]:
    """Voronoi cell of the site (sx, sy) w.r.t. the active generators, inside ``region``.

    The site is used as given (callers clamp it into the region first, SPEC 2.7).

    Args:
        sx, sy: site position (km).
        gens: (P, 2) float64 other generators.
        gen_active: (P,) bool; inactive generators are ignored.
        region: (K, 2) float64 convex CCW region.

    Returns:
        ``(cell, count)``: cell is a (K + P, 2) padded CCW polygon.
    """
    cap = region.shape[0] + gens.shape[0]
    bufs = np.zeros((2, cap, 2))
    dist = np.empty(gens.shape[0])
    k, n = clip_cell_into(sx, sy, gens, gen_active, region, bufs, dist)
    return bufs[k], n


@njit(cache=True)
def clip_cell_into(
    sx: float,
    sy: float,
    gens: np.ndarray,
    gen_active: np.ndarray,
    region: np.ndarray,
    bufs: np.ndarray,
    dist: np.ndarray,
) -> tuple[int, int]:
    """:func:`clip_cell` into the caller's buffers, without allocating.

    Args:
        bufs: (2, >= K + P, 2) float64 scratch; the cell is left in ``bufs[k]``.
        dist: (P,) float64, out: |g_i - s| of the active generators (for ``shared_edge``).

    Returns:
        ``(k, count)``.
    """
    K = region.shape[0]
    for v in range(K):  # (a loop: a slice copy compiles numba's shape-error formatting)
        bufs[0, v, 0] = region[v, 0]
        bufs[0, v, 1] = region[v, 1]
    n = K
    k = 0
    for i in range(gens.shape[0]):
        if not gen_active[i]:
            continue
        ax = gens[i, 0] - sx
        ay = gens[i, 1] - sy
        dist[i] = math.hypot(ax, ay)
        if dist[i] < COINCIDENT_KM:  # SPEC 2.7: skip that bisector
            continue
        c = ax * 0.5 * (sx + gens[i, 0]) + ay * 0.5 * (sy + gens[i, 1])  # a.m_i
        n = clip_halfplane_norm(bufs[k], n, ax, ay, c, bufs[1 - k], dist[i])
        k = 1 - k
    return k, n


@njit(cache=True)
def shared_edge(
    cell: np.ndarray, n: int, sx: float, sy: float, gx: float, gy: float
) -> tuple[float, float, float, float, float]:
    """Shared edge of the cell of (sx, sy) with the generator (gx, gy) (SPEC 2.1).

    Args:
        cell: (Kmax, 2) float64 padded cell of the site, count ``n``.
        sx, sy: the cell's site (km); gx, gy: the other generator (km).

    Returns:
        ``(b1x, b1y, b2x, b2y, length)``: extreme cell vertices on the bisector along
        t = perp(g - s); all nan with length 0 when no vertex lies on it or the generator
        coincides with the site. Length is not thresholded here.
    """
    return shared_edge_d(cell, n, sx, sy, gx, gy, math.hypot(gx - sx, gy - sy))


@njit(cache=True)
def shared_edge_d(
    cell: np.ndarray, n: int, sx: float, sy: float, gx: float, gy: float, d: float
) -> tuple[float, float, float, float, float]:
    """:func:`shared_edge` with ``d = |g - s|`` already computed (``math.hypot``)."""
    ax = gx - sx
    ay = gy - sy
    if d < COINCIDENT_KM or n == 0:
        return np.nan, np.nan, np.nan, np.nan, 0.0
    ux, uy = ax / d, ay / d
    mx, my = 0.5 * (sx + gx), 0.5 * (sy + gy)
    lo = np.inf
    hi = -np.inf
    for k in range(n):
        rx = cell[k, 0] - mx
        ry = cell[k, 1] - my
        if abs(ux * rx + uy * ry) <= ON_EDGE_KM:
            tau = -uy * rx + ux * ry  # coordinate along t = (-u_y, u_x)
            lo = min(lo, tau)
            hi = max(hi, tau)
    if lo > hi:
        return np.nan, np.nan, np.nan, np.nan, 0.0
    return mx - uy * lo, my + ux * lo, mx - uy * hi, my + ux * hi, hi - lo


@njit(cache=True)
def site_cell(
    site: np.ndarray,
    others: np.ndarray,
    others_active: np.ndarray,
    region: np.ndarray,
    min_edge_km: float,
) -> tuple[np.ndarray, int, np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
    """One site's clipped Voronoi cell and its shared edges (SPEC 2.1, 2.7).

    Args:
        site: (2,) float64 site (km); clamped into ``region`` first (SPEC 2.7).
        others: (P, 2) float64 other generators (km).
        others_active: (P,) bool mask of the generators that take part.
        region: (K, 2) float64 convex CCW region.
        min_edge_km: neighbour threshold eps_len (km), e.g. ``MIN_EDGE_KM``.

    Returns:
        ``(cell (K+P, 2), count, b1 (P, 2), b2 (P, 2), edge_len (P,), edge_mid (P, 2))``;
        non-neighbours have edge_len 0 and nan b1, b2, edge_mid.
    """
    sx, sy = project_to_convex(site[0], site[1], region)
    cell, n = clip_cell(sx, sy, others, others_active, region)
    P = others.shape[0]
    b1 = np.full((P, 2), np.nan)
    b2 = np.full((P, 2), np.nan)
    length = np.zeros(P)
    mid = np.full((P, 2), np.nan)
    for i in range(P):
        if not others_active[i]:
            continue
        e1x, e1y, e2x, e2y, L = shared_edge(cell, n, sx, sy, others[i, 0], others[i, 1])
        if min_edge_km < L:
            b1[i, 0], b1[i, 1], b2[i, 0], b2[i, 1] = e1x, e1y, e2x, e2y
            length[i] = L
            mid[i, 0], mid[i, 1] = 0.5 * (e1x + e2x), 0.5 * (e1y + e2y)
    return cell, n, b1, b2, length, mid


@njit(cache=True)
def area_gradients(
    site: np.ndarray, others: np.ndarray, edge_len: np.ndarray, edge_mid: np.ndarray
) -> tuple[np.ndarray, np.ndarray]:
    """SPEC 2.2: dA/dx_i for every generator i and dA/dx_a for the site.

    Args:
        site: (2,) float64 site x_a (km), as used for the cell (clamped).
        others: (P, 2) float64 generators x_i (km).
        edge_len: (P,) float64 shared-edge lengths L_i (0 for non-neighbours).
        edge_mid: (P, 2) float64 shared-edge midpoints M_i.

    Returns:
        ``(dA_dxi (P, 2), dA_dxa (2,))`` in km (km^2 per km).
        dA/dx_i = -(L_i/|x_i - x_a|)(M_i - x_i); dA/dx_a = sum_i (L_i/|x_i - x_a|)(M_i - x_a).
    """
    P = others.shape[0]
    d_i = np.zeros((P, 2))
    d_a = np.zeros(2)
    for i in range(P):
        if edge_len[i] <= 0.0:
            continue
        w = edge_len[i] / math.hypot(others[i, 0] - site[0], others[i, 1] - site[1])
        for k in range(2):
            d_i[i, k] = -w * (edge_mid[i, k] - others[i, k])
            d_a[k] += w * (edge_mid[i, k] - site[k])
    return d_i, d_a


@njit(cache=True)
def area_rate(
    site: np.ndarray,
    others: np.ndarray,
    u_site: np.ndarray,
    u_others: np.ndarray,
    edge_len: np.ndarray,
    edge_mid: np.ndarray,
) -> float:
    """SPEC 2.2: dA/dt = sum_i (L_i/|x_i - x_a|)[(M_i - x_a).u_a - (M_i - x_i).u_i] (km^2/s).

    Args:
        site: (2,) site x_a; others: (P, 2) generators x_i (km).
        u_site: (2,) site velocity u_a; u_others: (P, 2) velocities u_i (km/s).
        edge_len: (P,) L_i (0 for non-neighbours); edge_mid: (P, 2) M_i.
    """
    d_i, d_a = area_gradients(site, others, edge_len, edge_mid)
    rate = d_a[0] * u_site[0] + d_a[1] * u_site[1]
    for i in range(others.shape[0]):
        rate += d_i[i, 0] * u_others[i, 0] + d_i[i, 1] * u_others[i, 1]
    return rate
