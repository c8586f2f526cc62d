"""``hj-voronoi``: ``voronoi-defense``, with the optimal 1v1 pursuit as a finisher.

Every defender plays ``voronoi-defense`` (search, then the roles of SPEC 2.6), except that a
defender holding a tracked attacker in its capture set (V <= 0 for the tracked attacker of
lowest value, ``kernels.pursue_episode``) switches to the optimal pursuit of it, while it
holds it. This is the second multi-defender rule of ``docs/optimal-play.md``: the roles keep
the attacker away from the protected area, and the HJ solution closes each capture it can
force.

The kernel is composed: ``voronoi-defense``'s own kernel (``voronoi_kernels.decide_assigned``,
with its memory, options and scratch nested in this strategy's), then the pursuit of
``hj.kernels`` over the defence's headings.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from typing import ClassVar, NamedTuple

import numpy as np

from uavintercept.compile.jit import kernel
from uavintercept.config.options import Assignment
from uavintercept.config.params import GameParams
from uavintercept.config.scenario import Scenario
from uavintercept.hj import kernels as hk
from uavintercept.hj.strategies import table_summary
from uavintercept.hj.table import ValueTable
from uavintercept.hj.tables import find_table
from uavintercept.state import GameState
from uavintercept.strategies.base import StrategyBase, StrategyKernel
from uavintercept.strategies.own_picture import load_picture
from uavintercept.strategies.voronoi_defense import (
    VoronoiDefense,
    VoronoiMemory,
    VoronoiOptions,
    VoronoiScratch,
    voronoi_scratch,
)
from uavintercept.strategies.voronoi_kernels import decide_assigned as voronoi_decide

ROLES = int(Assignment.ROLES)


class FinisherOptions(NamedTuple):
    """The defence's options, the table and the hold threshold (km, the grid's resolution)."""

    voronoi: VoronoiOptions
    table: hk.TableArrays
    hold_km: float


class FinisherScratch(NamedTuple):
    """The defence's scratch, the interpolation's, and the pursuit's decision (B, N) each:
    ``optimal`` headings (rad), ``mode``, ``target`` and ``value``."""

    voronoi: VoronoiScratch
    hj: hk.HJScratch
    optimal: np.ndarray
    mode: np.ndarray
    target: np.ndarray
    value: np.ndarray


def finisher_scratch(game: GameParams, batch: int, method: int = 0) -> FinisherScratch:
    """Scratch for a batch of ``batch`` episodes of ``game`` (assignment ``method``)."""
    N = game.defenders.count
    return FinisherScratch(
        voronoi_scratch(game, batch, method),
        hk.HJScratch.empty(),
        np.empty((batch, N)),
        np.empty((batch, N), np.int8),
        np.empty((batch, N), np.int64),
        np.empty((batch, N)),
    )


class FinisherMemory(NamedTuple):
    """``voronoi-defense``'s memory, ``hj_mode`` (B, N) int8 (3 where the finisher flies, else
    0; recorded) and ``first_inside_s`` (B,) s (nan: never). ``role``, ``target`` and
    ``cell_area`` are the defence's (recorded)."""

    voronoi: VoronoiMemory
    hj_mode: np.ndarray
    first_inside_s: np.ndarray

    @property
    def role(self) -> np.ndarray:
        """(B, N) int8 the ``RoleCode`` the defence assigned (even where the finisher flies)."""
        return self.voronoi.role

    @property
    def target(self) -> np.ndarray:
        """(B, N) int64 the attacker each defender acts on in the defence (-1)."""
        return self.voronoi.target

    @property
    def cell_area(self) -> np.ndarray:
        """(B, M) km^2 each attacker's cell on the tracks (nan when untracked)."""
        return self.voronoi.cell_area

    @property
    def matched(self) -> np.ndarray:
        """(B, N) bool: the defender stops its attacker by the assignment's prediction (SPEC
        11.3; their sum is the matching's size with ``matching``; False with ``roles``)."""
        return self.voronoi.matched


@kernel
def decide_finisher(b, game, view, memory, options, scratch, heading):
    """Episode ``b``: ``voronoi-defense``'s headings, the optimal pursuit's where a defender
    holds its target in its capture set.

    (The strategy kernel contract: ``view`` DefenderView, ``memory`` FinisherMemory,
    ``options`` FinisherOptions, ``scratch`` FinisherScratch, ``heading`` (B, N) out, rad.)
    Where the defenders' pictures differ (limited links, SPEC 12.3) each defender's capture
    set is judged on its own picture (:func:`finish_by_picture`).
    """
    voronoi_decide(b, game, view, memory.voronoi, options.voronoi, scratch.voronoi, heading)
    N = view.own.heading.shape[1]
    for i in range(N):
        memory.hj_mode[b, i] = hk.MODE_IDLE
    if not memory.voronoi.engaged[b]:  # (the defence's flag for this step)
        return
    if not view.pictures_shared[b]:
        finish_by_picture(b, game, view, memory, options, scratch, heading)
        return
    lowest = hk.pursue_episode(
        b, options.table, view.own, view.tracked, view.target_pos, view.target_heading,
        game.defenders.turn_step, scratch.hj, scratch.optimal, scratch.mode, scratch.target,
        scratch.value, options.voronoi.assign.method != ROLES and view.tracked.shape[1] > 1,
        memory.voronoi.assign.target,
    )  # fmt: skip
    for i in range(N):
        finish(b, i, memory, scratch, heading)
    if lowest < -options.hold_km and math.isnan(memory.first_inside_s[b]):
        memory.first_inside_s[b] = view.time_s[b]


@kernel
def finish_by_picture(b, game, view, memory, options, scratch, heading):
    """The finisher judged once per distinct picture of episode ``b`` (the groups the
    defence's ``by_picture`` made), each defender on its own. ([INTERP] with an assignment,
    a defender pursues the attacker its own picture's plan set it on, ``target``.)"""
    ps = scratch.voronoi.pictures
    grouped = options.voronoi.assign.method != ROLES and view.tracked.shape[1] > 1
    lowest = math.inf
    for i in range(ps.leader.shape[1]):
        if ps.leader[b, i] != i:
            continue
        load_picture(b, i, view, ps)
        hk.pursue_episode(
            b, options.table, view.own, ps.tracked, ps.pos, ps.heading,
            game.defenders.turn_step, scratch.hj, scratch.optimal, scratch.mode,
            scratch.target, scratch.value, grouped, memory.voronoi.target,
        )  # fmt: skip
        for k in range(i, ps.leader.shape[1]):
            if ps.leader[b, k] == i:
                finish(b, k, memory, scratch, heading)
                if scratch.value[b, k] < lowest:  # (nan: none in the box)
                    lowest = scratch.value[b, k]
    if lowest < -options.hold_km and math.isnan(memory.first_inside_s[b]):
        memory.first_inside_s[b] = view.time_s[b]


@kernel
def finish(b, i, memory, scratch, heading) -> None:
    """Defender ``i`` flies the optimal pursuit where it holds its target in its capture set."""
    if scratch.mode[b, i] == hk.MODE_INSIDE:
        heading[b, i] = scratch.optimal[b, i]
        memory.hj_mode[b, i] = hk.MODE_INSIDE


@dataclass(frozen=True, eq=False)
class HJVoronoiDefense(StrategyBase):
    """``voronoi-defense`` whose defenders finish with the optimal pursuit inside the capture set.

    Recorded per step: ``voronoi-defense``'s ``role``, ``target`` and ``cell_area`` (the role
    the defence assigned, even where the finisher overrides it), and ``hj_mode`` (3 where the
    finisher flies, else 0). Per episode: ``voronoi-defense``'s columns and
    ``hj_first_inside_s`` (the first time a defender held a tracked attacker clearly inside its
    capture set: V below minus the grid's resolution).

    Attributes:
        voronoi: the defence.
        table: the solved game.
    """

    team: ClassVar[str] = "defenders"
    record: ClassVar[tuple[str, ...]] = ("role", "target", "cell_area", "matched", "hj_mode")
    voronoi: VoronoiDefense = field(default=None, repr=False)  # type: ignore[assignment]
    table: ValueTable = field(default=None, repr=False)  # type: ignore[assignment]

    @classmethod
    def from_scenario(cls, scenario: Scenario) -> HJVoronoiDefense:
        """``voronoi-defense`` from the scenario and the cached table for its kinematics."""
        return cls.for_table(scenario, find_table(scenario, "hj-voronoi", "defenders"))

    @classmethod
    def for_table(cls, scenario: Scenario, table: ValueTable) -> HJVoronoiDefense:
        """The strategy for ``scenario`` playing ``table`` (whatever is cached)."""
        return cls(voronoi=VoronoiDefense.from_scenario(scenario), table=table)

    def describe(self) -> dict:
        """``voronoi-defense``'s search plan and the table."""
        return {**self.voronoi.describe(), **table_summary(self.table)}

    def kernel(self, game: GameParams) -> StrategyKernel:
        """:func:`decide_finisher`: the defence's kernel options, the table and the threshold."""
        options = FinisherOptions(
            self.voronoi.kernel(game).options,
            hk.TableArrays.of(self.table),
            float(self.table.spec.grid.resolution_km),
        )
        method = int(self.voronoi.options.assignment)
        return StrategyKernel(
            decide_finisher, options, lambda game, batch: finisher_scratch(game, batch, method)
        )

    def initial_headings(self, game: GameParams, start: GameState) -> np.ndarray:
        """As ``voronoi-defense``: at the first waypoint."""
        return self.voronoi.initial_headings(game, start)

    def init_memory(self, game: GameParams, start: GameState, rngs) -> FinisherMemory:
        """``voronoi-defense``'s memory, the finisher's record and its first-inside time."""
        B, N = start.defenders.active.shape
        return FinisherMemory(
            self.voronoi.init_memory(game, start, rngs),
            np.zeros((B, N), np.int8),
            np.full(B, np.nan),
        )

    def episode_columns(self, memory: FinisherMemory) -> dict[str, np.ndarray]:
        """``voronoi-defense``'s columns and ``hj_first_inside_s``."""
        return {
            **self.voronoi.episode_columns(memory.voronoi),
            "hj_first_inside_s": memory.first_inside_s,
        }
