"""The game state at one time, and the heading memos (SPEC §0): batch first (B episodes)."""

from __future__ import annotations

from enum import IntEnum
from typing import NamedTuple

import numpy as np


class Outcome(IntEnum):
    """How an episode (or one attacker) ended."""

    RUNNING = 0
    CAPTURED = 1
    BREACHED = 2
    TIMEOUT = 3

    @property
    def label(self) -> str:
        """Lower-case name used in result tables (``captured``, ``breached``, ...)."""
        return self.name.lower()


class TeamState(NamedTuple):
    """Kinematic state of one team.

    Attributes:
        pos: (B, N, 2) positions, km.
        heading: (B, N) headings, rad, counter-clockwise from +x, in (-pi, pi].
        active: (B, N) bool, False once an agent has left the game (captured attacker).
    """

    pos: np.ndarray
    heading: np.ndarray
    active: np.ndarray


class GameState(NamedTuple):
    """The whole game at one time.

    Attributes:
        defenders: TeamState with N agents.
        attackers: TeamState with M agents.
        time_s: (B,) simulation time, s.
        done: (B,) bool, True once an episode has ended (its state is frozen).
        outcome: (B,) int8 Outcome codes.
    """

    defenders: TeamState
    attackers: TeamState
    time_s: np.ndarray
    done: np.ndarray
    outcome: np.ndarray

    @property
    def batch(self) -> int:
        """Number of episodes B."""
        return self.time_s.shape[0]


class HeadingMemos(NamedTuple):
    """Each agent's (heading, cos, sin) as its last move computed them (NaN rows: none yet).

    An exact cache: ``rules.primitives.cos_sin(memo_row, angle)`` returns the cosine and sine of
    ``angle`` itself whatever the row holds, and skips the two calls when the row's angle is
    ``angle`` (the fan test and the velocity-obstacle table read them). Every row is NaN or a
    true (angle, cos, sin) triple.

    Attributes:
        defenders: (B, N, 3).
        attackers: (B, M, 3).
    """

    defenders: np.ndarray
    attackers: np.ndarray

    @classmethod
    def empty(cls, B: int, N: int, M: int) -> HeadingMemos:
        """No memo yet."""
        return cls(np.full((B, N, 3), np.nan), np.full((B, M, 3), np.nan))
