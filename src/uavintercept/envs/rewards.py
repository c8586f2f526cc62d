"""Rewards: what happened in a step, and the default reward (``docs/environments.md``).

A reward function is any callable ``reward(events, team)`` taking the step's
:class:`StepEvents` (batched, B episodes) and the learning team's name, and returning the
team's reward (B,) or one reward per agent (B, count). It may read the true state: rewards
are the training signal, not what an agent observes.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass
from typing import NamedTuple

import numpy as np

from uavintercept.config.params import GameParams
from uavintercept.state import GameState


class StepEvents(NamedTuple):
    """What one step did, for B episodes.

    Attributes:
        game: the compiled scenario (dt, t_max, radii, ...).
        before: the state at t (true state).
        after: the state at t + dt (true state; frozen where the episode had ended).
        running: (B,) bool, the episode was in play during the step.
        captured: (B, M) bool, attacker j was captured in this step.
        capturer: (B, M) int64, the defender that captured j (-1: none).
        breached: (B, M) bool, attacker j entered the protected area for the first time in
            this step (it left the game if breaches end it or take it out).
        ended: (B,) bool, the episode ended in this step.
        outcome: (B,) int8 ``Outcome`` codes after the step (RUNNING while in play).
    """

    game: GameParams
    before: GameState
    after: GameState
    running: np.ndarray
    captured: np.ndarray
    capturer: np.ndarray
    breached: np.ndarray
    ended: np.ndarray
    outcome: np.ndarray


RewardFn = Callable[[StepEvents, str], np.ndarray]


@dataclass(frozen=True)
class DefaultReward:
    """The default team reward.

    For the defenders, per step: ``capture`` for each attacker captured, ``-breach`` for
    each attacker entering the protected area, and ``-time_cost * dt / t_max`` while the
    episode runs (``-time_cost`` over a whole time limit). For the attackers: ``breach``
    per breach, ``-capture`` per capture, and the same time cost. Zero once the episode
    has ended.

    Attributes:
        capture: reward per capture (defenders +, attackers -).
        breach: reward per breach (attackers +, defenders -).
        time_cost: cost of a whole time limit, spread over its steps (both teams).
    """

    capture: float = 1.0
    breach: float = 1.0
    time_cost: float = 0.1

    def __call__(self, events: StepEvents, team: str) -> np.ndarray:
        """The team reward (B,) of ``team`` for the step."""
        caught = events.captured.sum(axis=1)
        breached = events.breached.sum(axis=1)
        sign = 1.0 if team == "defenders" else -1.0
        score = sign * (self.capture * caught - self.breach * breached)
        per_step = self.time_cost * events.game.dt / events.game.t_max
        return np.where(events.running, score - per_step, 0.0)


def per_agent(reward: np.ndarray, batch: int, count: int, where: str) -> np.ndarray:
    """A reward function's result as (B, count) float64: a team reward is shared.

    Raises:
        ValueError: a result of another shape, or not finite.
    """
    r = np.asarray(reward, dtype=np.float64)
    if r.shape == (batch,):
        r = np.repeat(r[:, None], count, axis=1)
    elif r.shape != (batch, count):
        raise ValueError(
            f"{where}: expected ({batch},) or ({batch}, {count}) rewards (got shape {r.shape})"
        )
    if not np.isfinite(r).all():
        raise ValueError(f"{where}: rewards must be finite (got {r[~np.isfinite(r)][:3]})")
    return r


def team_total(reward: np.ndarray, batch: int, count: int, where: str) -> np.ndarray:
    """A reward function's result as one team reward (B,): per-agent rewards are summed."""
    r = np.asarray(reward, dtype=np.float64)
    if r.shape == (batch,):
        if not np.isfinite(r).all():
            raise ValueError(f"{where}: rewards must be finite (got {r[~np.isfinite(r)][:3]})")
        return r
    return per_agent(r, batch, count, where).sum(axis=1)
