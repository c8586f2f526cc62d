"""The Strategy protocol and helpers shared by every strategy.

A strategy is a small frozen object of its own parameters. ``init_memory`` builds its batched
memory (a dict of arrays, batch axis first); ``act`` maps a view to desired headings theta*
(before the turn limit, which the simulator applies) and the next memory. Strategies are plain
Python calling kernels; none is passed into Numba.
"""

from __future__ import annotations

from collections.abc import Sequence
from enum import IntEnum
from typing import ClassVar, Protocol, runtime_checkable

import numpy as np

from uavintercept.config.params import GameParams
from uavintercept.game.state import GameState
from uavintercept.rules.sensing.views import AttackerView, DefenderView

Memory = dict[str, np.ndarray]


class RoleCode(IntEnum):
    """What a defender is executing at a step; recorded as ``defenders.role`` (int8)."""

    SEARCH = 0
    AREA_REDUCTION = 1
    DISTANCE_REDUCTION = 2
    PURSUIT = 3  # Pierson et al. [8]
    PURE_PURSUIT = 4
    LOITER = 5
    OVERLAP_AREA_REDUCTION = 6  # the guard's overlap mode (SPEC 2.4)


@runtime_checkable
class Strategy(Protocol):
    """What the simulator needs of a strategy.

    Attributes:
        team: "defenders" or "attackers".
        record: memory keys saved with the trajectory at every step (each (B, count) or
            (B, count, ...)), e.g. roles or the evasion rule that decided.
    """

    team: ClassVar[str]
    record: ClassVar[tuple[str, ...]]

    def init_memory(
        self, params: GameParams, state: GameState, rngs: Sequence[np.random.Generator]
    ) -> Memory:
        """Batched memory for the episodes of ``state`` (one generator per episode)."""
        ...

    def act(
        self, params: GameParams, view: DefenderView | AttackerView, memory: Memory
    ) -> tuple[np.ndarray, Memory]:
        """Desired headings (B, count), rad, and the next memory."""
        ...

    def episode_columns(self, memory: Memory) -> dict[str, np.ndarray]:
        """Per-episode summary columns (each (B,)) added to the results table."""
        ...


class StrategyBase:
    """Defaults for the optional parts of the protocol."""

    record: ClassVar[tuple[str, ...]] = ()

    def init_memory(
        self, params: GameParams, state: GameState, rngs: Sequence[np.random.Generator]
    ) -> Memory:
        """No memory."""
        return {}

    def episode_columns(self, memory: Memory) -> dict[str, np.ndarray]:
        """No extra columns."""
        return {}


def bearing(from_xy: np.ndarray, to_xy: np.ndarray) -> np.ndarray:
    """Heading (rad) from points ``from_xy`` (..., 2) to ``to_xy`` (broadcastable (..., 2))."""
    delta = np.asarray(to_xy) - from_xy
    return np.arctan2(delta[..., 1], delta[..., 0])


def nearest_tracked(own_pos: np.ndarray, target_pos: np.ndarray, tracked: np.ndarray):
    """For each own agent, the nearest tracked target.

    Args:
        own_pos: (B, N, 2) km.
        target_pos: (B, M, 2) km.
        tracked: (B, M) bool.

    Returns:
        index (B, N) int (valid where any target is tracked) and has_target (B,) bool.
    """
    dist = np.linalg.norm(own_pos[:, :, None, :] - target_pos[:, None, :, :], axis=-1)
    dist = np.where(tracked[:, None, :], dist, np.inf)
    return dist.argmin(axis=2), tracked.any(axis=1)
