"""Several defenders: the hj defences beside the study's, in the study's Monte Carlo.

Each pairing of a defence and an attacker plays the same episodes (``simulate`` with one seed).
Besides the outcomes, an hj defence records per episode ``hj_first_inside_s``, the first time a
defender held a tracked attacker clearly inside its capture set (V below minus the grid's
resolution); :class:`Cell` counts what became of those holds.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass

import numpy as np

from uavintercept.config.scenario import Scenario

DEFENDERS = ("voronoi-defense", "hj-voronoi", "hj-pursuit", "pure-pursuit")
ATTACKERS = ("direct", "vo-evasion", "hj-evasion")


@dataclass(frozen=True)
class Cell:
    """One pairing's episodes.

    Attributes:
        defenders, attacker: the strategies.
        episodes, captured, breached: counts.
        held: episodes with a hold (None: the defence records none).
        held_captured: of those, the captures.
        held_breach_after_s: (min, max) time from the hold's start to a breach despite it, s
            (None: no such breach).
    """

    defenders: str
    attacker: str
    episodes: int
    captured: int
    breached: int
    held: int | None = None
    held_captured: int | None = None
    held_breach_after_s: tuple[float, float] | None = None

    @property
    def captured_without_hold(self) -> int | None:
        """Captures the 1v1 game did not predict (no defender held the attacker first)."""
        return None if self.held is None else self.captured - self.held_captured


def cell(defenders: str, attacker: str, episodes) -> Cell:
    """The counts of one run's ``episodes`` table."""
    outcome = episodes["outcome"].to_numpy()
    captured, breached = outcome == "captured", outcome == "breached"
    base = Cell(defenders, attacker, len(outcome), int(captured.sum()), int(breached.sum()))
    if "hj_first_inside_s" not in episodes:
        return base
    hold = episodes["hj_first_inside_s"].to_numpy(np.float64)
    held = np.isfinite(hold)
    lost = held & breached
    after = episodes["end_time_s"].to_numpy(np.float64)[lost] - hold[lost]
    return Cell(
        defenders, attacker, base.episodes, base.captured, base.breached,
        int(held.sum()), int((held & captured).sum()),
        (float(after.min()), float(after.max())) if lost.any() else None,
    )  # fmt: skip


def compare(
    scenario: Scenario,
    *,
    episodes: int,
    defenders: tuple[str, ...] = DEFENDERS,
    attackers: tuple[str, ...] = ATTACKERS,
    seed: int | None = None,
    on_cell: Callable[[Cell], None] | None = None,
) -> list[Cell]:
    """Play every pairing of ``defenders`` and ``attackers`` for ``episodes`` episodes.

    Raises:
        ScenarioError: a bad name, or an hj strategy without its extra or a cached table.
    """
    from uavintercept.game.simulate import simulate

    cells = []
    for d in defenders:
        for a in attackers:
            res = simulate(scenario, episodes=episodes, seed=seed, defenders=d, attacker=a,
                           record=0)  # fmt: skip
            cells.append(cell(d, a, res.episodes))
            if on_cell is not None:
                on_cell(cells[-1])
    return cells
