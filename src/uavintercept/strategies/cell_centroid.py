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

from uavintercept.config.params import GameParams
from uavintercept.config.scenario import Scenario
from uavintercept.rules.sensing.views import AttackerView
from uavintercept.rules.voronoi.cells import attacker_cells_batch
from uavintercept.rules.voronoi.polygon import area_centroid
from uavintercept.strategies.base import Memory, StrategyBase, bearing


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

    min_edge_km: float = 1e-6
    shared: bool = True  # attackers pool what they know: one cell computation serves all

    @classmethod
    def from_scenario(cls, scenario: Scenario) -> CellCentroidAttacker:
        """Read ``defense.min_edge_km`` (the Voronoi neighbour test) and the sharing switch."""
        return cls(
            min_edge_km=scenario.defense.min_edge_km, shared=scenario.attackers.share_knowledge
        )

    def act(self, params: GameParams, view: AttackerView, memory: Memory):
        """Centroid of the own cell, else away from the nearest known defender, else at O."""
        own = view.own
        heading = bearing(own.pos, params.center)
        neighbours = np.zeros(own.active.shape, np.int64)
        # with shared knowledge every attacker holds the same estimates: one pass serves all
        views = [0] if self.shared else range(own.active.shape[1])
        for k in views:
            cells, counts, _, length, _, _ = attacker_cells_batch(
                own.pos, own.active, view.threat_pos[:, k], view.known[:, k], params.region,
                params.center, self.min_edge_km, view.done,
            )  # fmt: skip
            centroid = centroids_batch(cells, counts)
            for j in range(own.active.shape[1]) if self.shared else [k]:
                heading[:, j] = self._heading(
                    own.pos[:, j], view, j, length[:, j], centroid[:, j], heading[:, j]
                )
                neighbours[:, j] = (length[:, j] > 0).sum(axis=1)
        memory["neighbours"] = neighbours
        return heading, memory

    @staticmethod
    def _heading(pos, view: AttackerView, j: int, length, centroid, toward_o) -> np.ndarray:
        """SPEC 3(b) for attacker j: (B,) headings."""
        known = view.known[:, j]
        rel = view.threat_pos[:, j] - pos[:, None, :]
        dist = np.where(known, np.linalg.norm(rel, axis=-1), np.inf)
        nearest = np.take_along_axis(rel, dist.argmin(axis=1)[:, None, None], axis=1)[:, 0]
        away = np.arctan2(-nearest[:, 1], -nearest[:, 0])
        has_nb = (length > 0).any(axis=1)
        return np.where(has_nb, bearing(pos, centroid), np.where(known.any(axis=1), away, toward_o))

    def init_memory(self, params: GameParams, state, rngs) -> Memory:
        """The neighbour count record."""
        return {"neighbours": np.zeros(state.attackers.active.shape, np.int64)}
