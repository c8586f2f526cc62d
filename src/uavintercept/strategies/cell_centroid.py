"""Attacker ``cell-centroid``: Pierson et al.'s greedy evader (SPEC §3(b)), to test defenders.

With at least one known defender as a Voronoi neighbour, the attacker heads for the centroid
of its own cell; with known defenders but none a neighbour, it flies straight away from the
nearest; knowing none, it flies at the protected area (the study's default intent). Cells use
the attacker's own knowledge: its known defenders and the other attackers as generators.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import ClassVar, NamedTuple

import numpy as np

from uavintercept.compile.jit import kernel
from uavintercept.config.params import GameParams
from uavintercept.config.scenario import Scenario
from uavintercept.rules.voronoi.cells import Cells, CellScratch, cells_episode
from uavintercept.rules.voronoi.polygon import area_centroid
from uavintercept.state import TeamState
from uavintercept.strategies.base import StrategyBase, StrategyKernel


class CentroidOptions(NamedTuple):
    """The Voronoi neighbour threshold eps_len (km), and whether the attackers pool what they
    know (then one cell computation serves all)."""

    min_edge_km: float
    shared: bool


class CentroidMemory(NamedTuple):
    """``neighbours`` (B, M) int64: the known defenders neighbouring each attacker's cell
    (recorded)."""

    neighbours: np.ndarray


class CentroidScratch(NamedTuple):
    """The attackers' cells on one attacker's knowledge, and the cells' scratch."""

    cells: Cells
    cell: CellScratch


def centroid_scratch(game: GameParams, batch: int) -> CentroidScratch:
    """Scratch for a batch of ``batch`` episodes of ``game``."""
    N, M, K = game.defenders.count, game.attackers.count, game.region.shape[0]
    return CentroidScratch(Cells.empty(batch, M, N, K), CellScratch.empty(M, N, K))


@kernel
def to_centroid(b, game, view, memory, options, scratch, heading):
    """Episode ``b``: each attacker's heading of SPEC 3(b)."""
    own = view.own
    M = own.heading.shape[1]
    N = view.known.shape[2]
    cells = scratch.cells
    for k in range(1 if options.shared else M):
        # attacker k's knowledge: its known defenders as generators, with the attackers
        known = TeamState(view.threat_pos[:, k], view.threat_heading[:, k], view.known[:, k])
        cells_episode(
            b, own.pos, own.active, known, game.region, game.center, options.min_edge_km,
            cells, scratch.cell,
        )  # fmt: skip
        for j in range(M) if options.shared else range(k, k + 1):
            x, y = own.pos[b, j, 0], own.pos[b, j, 1]
            neighbours, nearest, d_best = 0, -1, np.inf
            for i in range(N):
                neighbours += cells.edge_len[b, j, i] > 0.0
                if view.known[b, j, i]:
                    rx, ry = view.threat_pos[b, j, i, 0] - x, view.threat_pos[b, j, i, 1] - y
                    d = math.sqrt(rx * rx + ry * ry)
                    if d < d_best:
                        nearest, d_best = i, d
            memory.neighbours[b, j] = neighbours
            if neighbours > 0:  # SPEC 3(b): to the own cell's centroid
                _, cx, cy = area_centroid(cells.cells[b, j], cells.counts[b, j])
                heading[b, j] = math.atan2(cy - y, cx - x)
            elif nearest >= 0:  # straight away from the nearest known defender
                rx, ry = (
                    view.threat_pos[b, j, nearest, 0] - x,
                    view.threat_pos[b, j, nearest, 1] - y,
                )
                heading[b, j] = math.atan2(-ry, -rx)
            else:  # knowing none: at the protected area
                heading[b, j] = math.atan2(game.center[1] - y, game.center[0] - x)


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

    def kernel(self, game: GameParams) -> StrategyKernel:
        """:func:`to_centroid`."""
        options = CentroidOptions(float(self.min_edge_km), bool(self.shared))
        return StrategyKernel(to_centroid, options, centroid_scratch)

    def init_memory(self, game: GameParams, start, rngs) -> CentroidMemory:
        """The neighbour count record."""
        return CentroidMemory(np.zeros(start.attackers.active.shape, np.int64))
