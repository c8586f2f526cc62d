"""Every attacker's Voronoi cell, its neighbours and its critical point (SPEC 2.1, 2.4, 10.1).

The cells the defence works from, for one episode (``cells_episode``) or every episode of a
batch (``attacker_cells_batch``): built with :mod:`uavintercept.rules.voronoi.cell` on the
defenders' tracks of the attackers.
"""

from __future__ import annotations

import math
from typing import NamedTuple

import numpy as np

from uavintercept.compile.jit import kernel, njit
from uavintercept.rules.voronoi.cell import clip_cell_into, shared_edge_d
from uavintercept.rules.voronoi.polygon import area_centroid, closest_point_convex, project_into
from uavintercept.state import TeamState


@njit(cache=True)
def edge_normal(b: int, i: int, j: int, def_pos: np.ndarray, tgt_pos: np.ndarray):
    """(n_x, n_y, |n|), n = x_i - x_j: the normal of defender i's shared edge with attacker j
    (the edge runs along the bisector, direction perp(n) / |n|), km."""
    nx = def_pos[b, i, 0] - tgt_pos[b, j, 0]
    ny = def_pos[b, i, 1] - tgt_pos[b, j, 1]
    return nx, ny, math.hypot(nx, ny)


class Cells(NamedTuple):
    """Every attacker's Voronoi cell and what the defence reads from it, (B, M, ...) each.

    Attributes:
        cells: (B, M, K + N + M, 2) padded cell vertices, km (the first ``counts`` rows).
        counts: (B, M) int64 vertex counts (0: inactive attacker or skipped episode).
        edge_mid: (B, M, N, 2) midpoint of defender i's shared edge with attacker j, km
            (nan: not a neighbour).
        edge_len: (B, M, N) its length, km (0: not a neighbour).
        area: (B, M) cell area, km^2.
        critical: (B, M, 2) I* = argmin over V_j of |q - O|, km (O itself when O lies in
            V_j; nan for an inactive attacker).
    """

    cells: np.ndarray
    counts: np.ndarray
    edge_mid: np.ndarray
    edge_len: np.ndarray
    area: np.ndarray
    critical: np.ndarray

    @classmethod
    def empty(cls, B: int, M: int, N: int, K: int) -> Cells:
        """Cells of nothing yet (count 0, area 0, critical nan, no shared edge)."""
        return cls(
            np.zeros((B, M, K + N + M, 2)),
            np.zeros((B, M), dtype=np.int64),
            np.full((B, M, N, 2), np.nan),
            np.zeros((B, M, N)),
            np.zeros((B, M)),
            np.full((B, M, 2), np.nan),
        )


class CellScratch(NamedTuple):
    """Scratch of :func:`cells_episode`: ``gens`` (N + M, 2), ``gen_active`` (N + M,) bool,
    ``bufs`` (2, K + N + M, 2), ``dist`` (N + M,)."""

    gens: np.ndarray
    gen_active: np.ndarray
    bufs: np.ndarray
    dist: np.ndarray

    @classmethod
    def empty(cls, M: int, N: int, K: int) -> CellScratch:
        """Scratch for M sites, N defenders and a K-vertex region."""
        return cls(
            np.empty((N + M, 2)),
            np.empty(N + M, np.bool_),
            np.empty((2, K + N + M, 2)),
            np.empty(N + M),
        )


@njit(cache=True)  # (serial: a parallel region cannot take NamedTuples of arrays)
def attacker_cells_batch(
    att_pos: np.ndarray,
    att_active: np.ndarray,
    defenders: TeamState,
    region: np.ndarray,
    center: np.ndarray,
    min_edge_km: float,
    skip: np.ndarray,
) -> Cells:
    """Every active attacker's cell, shared edges with defenders, area and I* (SPEC 2.1, 2.4,
    10.1), for every episode: :func:`cells_episode` over the batch.

    Args:
        att_pos: (B, M, 2) float64 attacker positions (km), e.g. the defenders' tracks.
        att_active: (B, M) bool, e.g. which attackers are tracked.
        defenders: the defenders' TeamState (positions km, active).
        region: (K, 2) float64 convex CCW region D.
        center: (2,) float64 centre O of the protected area (km).
        min_edge_km: neighbour threshold eps_len (km).
        skip: (B,) bool; episodes to leave untouched (e.g. finished ones).

    Returns:
        Cells (B, M, ...); inactive attackers and skipped episodes: count 0, zero cell,
        area 0, critical nan, edge_len 0, edge_mid nan.
    """
    B, M = att_active.shape
    N = defenders.active.shape[1]
    K = region.shape[0]
    out = Cells(
        np.zeros((B, M, K + N + M, 2)),
        np.zeros((B, M), dtype=np.int64),
        np.full((B, M, N, 2), np.nan),
        np.zeros((B, M, N)),
        np.zeros((B, M)),
        np.full((B, M, 2), np.nan),
    )
    all_gens = np.empty((B, N + M, 2))  # per-episode scratch, allocated once
    all_active = np.empty((B, N + M), dtype=np.bool_)
    all_bufs = np.empty((B, 2, K + N + M, 2))
    all_dist = np.empty((B, N + M))
    for b in range(B):
        if not skip[b]:
            scratch = CellScratch(all_gens[b], all_active[b], all_bufs[b], all_dist[b])
            cells_episode(
                b, att_pos, att_active, defenders, region, center, min_edge_km, out, scratch
            )
    return out


@kernel
def cells_episode(
    b: int,
    att_pos: np.ndarray,
    att_active: np.ndarray,
    defenders: TeamState,
    region: np.ndarray,
    center: np.ndarray,
    min_edge_km: float,
    out: Cells,
    scratch: CellScratch,
) -> None:
    """Row ``b`` of :func:`attacker_cells_batch`, written into ``out``.

    Generators of attacker m: all active defenders and all other active attackers. Every
    attacker is clamped into the region first (SPEC 2.7), as a site and as a generator.
    The row's counts, areas, critical points and shared edges are reset first (count 0,
    area 0, critical nan, edge_len 0, edge_mid nan), so the arrays can be reused across
    steps; the cell vertices beyond each count are left as they are.
    """
    cells, counts, edge_mid, edge_len, area, critical = out
    gens, gen_active, bufs, dist = scratch
    def_pos, def_active = defenders.pos, defenders.active
    M = att_active.shape[1]
    N = def_active.shape[1]
    for m in range(M):
        counts[b, m] = 0
        area[b, m] = 0.0
        critical[b, m, 0] = np.nan
        critical[b, m, 1] = np.nan
        for i in range(N):
            edge_len[b, m, i] = 0.0
            edge_mid[b, m, i, 0] = np.nan
            edge_mid[b, m, i, 1] = np.nan
    for i in range(N):  # (explicit loops: slice copies compile slowly)
        gens[i, 0] = def_pos[b, i, 0]
        gens[i, 1] = def_pos[b, i, 1]
        gen_active[i] = def_active[b, i]
    for j in range(M):  # SPEC 2.7: attackers clamped into D, as sites and as generators
        gens[N + j, 0], gens[N + j, 1] = project_into(att_pos[b, j, 0], att_pos[b, j, 1], region)
    for m in range(M):
        if not att_active[b, m]:
            continue
        for j in range(M):
            gen_active[N + j] = att_active[b, j] and j != m  # not its own generator
        sx, sy = gens[N + m, 0], gens[N + m, 1]
        buf, n = clip_cell_into(sx, sy, gens, gen_active, region, bufs, dist)
        cell = bufs[buf]
        for k in range(n):
            cells[b, m, k, 0] = cell[k, 0]
            cells[b, m, k, 1] = cell[k, 1]
        counts[b, m] = n
        area[b, m] = area_centroid(cell, n)[0]
        critical[b, m, 0], critical[b, m, 1] = closest_point_convex(center[0], center[1], cell, n)
        for i in range(N):
            if not def_active[b, i]:
                continue
            e1x, e1y, e2x, e2y, L = shared_edge_d(cell, n, sx, sy, gens[i, 0], gens[i, 1], dist[i])
            if min_edge_km < L:
                edge_len[b, m, i] = L
                edge_mid[b, m, i, 0] = 0.5 * (e1x + e2x)
                edge_mid[b, m, i, 1] = 0.5 * (e1y + e2y)
