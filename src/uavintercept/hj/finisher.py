"""``hj-voronoi``: ``voronoi-defense``, with the optimal 1v1 pursuit as a finisher.

Every defender plays ``voronoi-defense`` (search, then the roles of SPEC 2.6), except that a
defender holding a tracked attacker in its capture set (V <= 0 for the tracked attacker of
lowest value, ``decide.pursuit_batch``) switches to the optimal pursuit of it, while it holds
it. This is the second multi-defender rule of ``docs/optimal-play.md``: the roles keep the
attacker away from the protected area, and the HJ solution closes each capture it can force.

The ``voronoi-defense`` instance is built inside ``from_scenario`` (not imported at the top),
so that the strategy registry can import this module without an import cycle.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Any, ClassVar

import numpy as np

from uavintercept.config.params import GameParams
from uavintercept.config.scenario import Scenario
from uavintercept.game.state import GameState
from uavintercept.hj import decide as hd
from uavintercept.hj.strategies import Memory, find_table
from uavintercept.hj.table import ValueTable
from uavintercept.rules.sensing.views import DefenderView


@dataclass(frozen=True)
class HJVoronoiDefense:
    """``voronoi-defense`` whose defenders finish with the optimal pursuit inside the capture set.

    Recorded per step: ``voronoi-defense``'s ``role``, ``target`` and ``cell_area`` (the role
    the defence assigned, even where the finisher overrides it), and ``hj_mode`` (3 where the
    finisher flies, else 0). Per episode: ``voronoi-defense``'s columns and
    ``hj_first_inside_s`` (the first time a defender held a tracked attacker clearly inside its
    capture set: V below minus the grid's resolution).
    """

    team: ClassVar[str] = "defenders"
    record: ClassVar[tuple[str, ...]] = ("role", "target", "cell_area", "hj_mode")
    voronoi: Any = None
    table: ValueTable = field(repr=False, default=None)  # type: ignore[assignment]
    memo: dict = field(repr=False, compare=False, default_factory=dict)

    @classmethod
    def from_scenario(cls, scenario: Scenario) -> HJVoronoiDefense:
        """``voronoi-defense`` from the scenario and the cached table for its kinematics."""
        from uavintercept.strategies.voronoi_defense import VoronoiDefense

        table = find_table(scenario, "hj-voronoi", "defenders")
        return cls(voronoi=VoronoiDefense.from_scenario(scenario), table=table)

    def describe(self) -> dict:
        """``voronoi-defense``'s search plan."""
        return self.voronoi.describe()

    def initial_headings(self, params: GameParams, state: GameState) -> np.ndarray:
        """As ``voronoi-defense``: at the first waypoint."""
        return self.voronoi.initial_headings(params, state)

    def init_memory(self, params: GameParams, state: GameState, rngs) -> Memory:
        """``voronoi-defense``'s memory, the finisher's record and its first-inside time."""
        memory = self.voronoi.init_memory(params, state, rngs)
        memory["hj_mode"] = np.zeros(state.defenders.active.shape, np.int8)
        memory["first_inside_s"] = np.full(state.defenders.active.shape[0], np.nan)
        return memory

    def act(self, params: GameParams, view: DefenderView, memory: Memory):
        """The defence's headings, the optimal pursuit's where a defender holds its target."""
        heading, memory = self.voronoi.act(params, view, memory)
        own = view.own
        play = memory["engaged"][:, None] & own.active
        if "args" not in self.memo:
            self.memo["args"] = hd.kernel_args(self.table)
        optimal, mode, _, value = hd.pursuit_batch(
            *self.memo["args"], own.pos, own.heading, play, view.target_pos,
            view.target_heading, view.tracked, params.defenders.turn_step,
        )  # fmt: skip
        finish = mode == hd.MODE_INSIDE
        first = memory["first_inside_s"]
        held = (value < -self.table.spec.grid.resolution_km).any(axis=1)  # (nan: False)
        memory["first_inside_s"] = np.where(np.isnan(first) & held, view.time_s, first)
        memory["hj_mode"] = np.where(finish, hd.MODE_INSIDE, hd.MODE_IDLE).astype(np.int8)
        return np.where(finish, optimal, heading), memory

    def episode_columns(self, memory: Memory) -> dict[str, np.ndarray]:
        """``voronoi-defense``'s columns and ``hj_first_inside_s``."""
        return {
            **self.voronoi.episode_columns(memory),
            "hj_first_inside_s": memory["first_inside_s"],
        }
