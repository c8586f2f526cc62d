"""Attacker ``cell-centroid``: Pierson et al.'s greedy evader (SPEC §3(b)), to test defenders.

With at least one known defender as a Voronoi neighbour, the attacker heads for the centroid
of its own cell; with known defenders but none a neighbour, it flies straight away from the
nearest; knowing none, it flies at the protected area (the study's default intent). Cells use
the attacker's own knowledge: its known defenders and the other attackers as generators.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import ClassVar

import numpy as np
from numba import njit, prange

from uavintercept.kernels.polygon import area_centroid
from uavintercept.kernels.voronoi import attacker_cells_batch
from uavintercept.params import GameParams
from uavintercept.scenario import Scenario
from uavintercept.sensing import AttackerView
from uavintercept.strategies.base import Memory, StrategyBase, bearing

MIN_EDGE_KM = 1e-6


@njit(cache=True, parallel=True)
def centroids_batch(cells: np.ndarray, counts: np.ndarray) -> np.ndarray:
    """Centroids (B, M, 2) of padded cells (B, M, K, 2) with vertex counts (B, M); nan if empty."""
    B, M = counts.shape
    out = np.full((B, M, 2), np.nan)
    for b in prange(B):
        for j in range(M):
            if counts[b, j] > 0:
                _, cx, cy = area_centroid(cells[b, j], counts[b, j])
                out[b, j, 0] = cx
                out[b, j, 1] = cy
    return out


@dataclass(frozen=True)
class CellCentroidAttacker(StrategyBase):
    """Pierson's evader heuristic; records ``neighbours`` (known neighbouring defenders)."""

    team: ClassVar[str] = "attackers"
    record: ClassVar[tuple[str, ...]] = ("neighbours",)

    @classmethod
    def from_scenario(cls, scenario: Scenario) -> CellCentroidAttacker:
        """No parameters."""
        return cls()

    def act(self, params: GameParams, view: AttackerView, memory: Memory):
        """Centroid of the own cell, else away from the nearest known defender, else at O."""
        own = view.own
        B, M = own.active.shape
        heading = bearing(own.pos, params.center)
        neighbours = np.zeros((B, M), np.int64)
        for j in range(M):  # attacker j's cell from j's own estimates of the defenders
            cells, counts, _, length, _, _ = attacker_cells_batch(
                own.pos,
                own.active,
                view.threat_pos[:, j],
                view.known[:, j],
                params.region,
                params.center,
                MIN_EDGE_KM,
                view.done,
            )
            centroid = centroids_batch(cells, counts)[:, j]
            has_nb = (length[:, j] > 0).any(axis=1)
            rel = view.threat_pos[:, j] - own.pos[:, j, None, :]
            dist = np.where(view.known[:, j], np.linalg.norm(rel, axis=-1), np.inf)
            nearest = np.take_along_axis(rel, dist.argmin(axis=1)[:, None, None], axis=1)[:, 0]
            away = np.arctan2(-nearest[:, 1], -nearest[:, 0])
            to_centroid = bearing(own.pos[:, j], centroid)
            any_known = view.known[:, j].any(axis=1)
            heading[:, j] = np.where(has_nb, to_centroid, np.where(any_known, away, heading[:, j]))
            neighbours[:, j] = (length[:, j] > 0).sum(axis=1)
        memory["neighbours"] = neighbours
        return heading, memory

    def init_memory(self, params: GameParams, state, rngs) -> Memory:
        """The neighbour count record."""
        return {"neighbours": np.zeros(state.attackers.active.shape, np.int64)}
