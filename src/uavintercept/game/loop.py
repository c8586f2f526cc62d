"""The game loop on one screen: sense -> decide -> move -> resolve events (SPEC §0).

Every agent's command is computed from the state at time t, then everyone moves (decide, then
integrate). :class:`Play` is one batch of episodes played one step per call, in plain Python
calling batch-wide kernels and the strategies' ``act`` (the learning environments drive it
with a learner's headings for one team). Where both strategies provide a per-episode kernel,
:func:`rollout` plays the same steps inside one composed kernel instead (``game.fused``),
with the same numbers; ``rollout(..., fuse=False)`` keeps this loop.
"""

from __future__ import annotations

from collections.abc import Callable, Sequence
from dataclasses import dataclass

import numpy as np

from uavintercept.config.params import GameParams
from uavintercept.game import compose, fused
from uavintercept.game.state import GameState, HeadingMemos, TeamState
from uavintercept.records.recorder import Recorder
from uavintercept.rules.capture.log import EventLog
from uavintercept.rules.capture.resolve import resolve_batch
from uavintercept.rules.motion import move_teams_batch
from uavintercept.rules.sensing.knowledge import AttackerKnowledge, Detections, TrackState
from uavintercept.rules.sensing.tracks import sense_batch
from uavintercept.rules.sensing.views import (
    AttackerView,
    DefenderView,
    attacker_view,
    defender_view,
)
from uavintercept.strategies.base import Memory, Strategy


@dataclass
class Rollout:
    """What one batch of episodes leaves behind.

    Attributes:
        final: the GameState when every episode had ended.
        log: per-attacker events (EventLog, (B, M) arrays).
        tracks: the defenders' tracks (first detections, first detectors).
        knowledge: the attackers' known sets (first sightings).
        defender_memory, attacker_memory: the strategies' final memories.
        steps: number of steps played (the longest episode).
        fused: whether the fused driver played it.
    """

    final: GameState
    log: EventLog
    tracks: TrackState
    knowledge: AttackerKnowledge
    defender_memory: Memory
    attacker_memory: Memory
    steps: int
    fused: bool


class Play:
    """A batch of episodes in play, one step per :meth:`step`.

    On creation (and after every step) the teams have sensed the current state: ``seen``
    holds this step's detections and :meth:`views` what each side knows now.

    Args:
        game: the compiled scenario.
        defenders, attackers: the two strategies.
        state: the initial state (B episodes); copied, never changed.
        rngs: one generator per episode (strategies may draw from them at init).
    """

    def __init__(
        self,
        game: GameParams,
        defenders: Strategy,
        attackers: Strategy,
        state: GameState,
        rngs: Sequence[np.random.Generator],
    ) -> None:
        self.game, self.defenders, self.attackers = game, defenders, attackers
        # their kernels (if they play one) looked up once for the game, not at every step
        self._act_d, self._act_a = (
            compose.played(defenders, game).act,
            compose.played(attackers, game).act,
        )
        self.state = own_arrays(state)
        B, N = self.state.defenders.active.shape
        M = self.state.attackers.active.shape[1]
        self.memos = HeadingMemos.empty(B, N, M)
        self.tracks = TrackState.empty(B, N, M)
        self.knowledge = AttackerKnowledge.empty(B, M, N)
        self.log = EventLog.start(self.state.attackers.pos, game.center, game.radius)
        self.mem_d = defenders.init_memory(game, self.state, rngs)
        self.mem_a = attackers.init_memory(game, self.state, rngs)
        self.steps = 0
        self.seen = self._sense()

    def _sense(self) -> Detections:
        return sense_batch(self.game, self.state, self.memos, self.tracks, self.knowledge)

    @property
    def over(self) -> bool:
        """Every episode has ended, or the time limit is reached."""
        return self.steps >= self.game.steps or bool(self.state.done.all())

    def views(self) -> tuple[DefenderView, AttackerView]:
        """What each team knows at the current time."""
        s, m = self.state, self.memos
        return (
            defender_view(s, m, self.tracks, self.seen),
            attacker_view(s, m, self.knowledge, self.seen),
        )

    def step(
        self,
        wish_d: np.ndarray | None = None,
        wish_a: np.ndarray | None = None,
        recorder: Recorder | None = None,
    ) -> None:
        """Decide, move and resolve one step, then sense the new state.

        Args:
            wish_d, wish_a: desired headings (B, N), (B, M) rad of a team that is not played
                by its strategy (a learner's); None: the team's strategy decides.
            recorder: optional; records the state at t with what both sides sensed and
                decided.
        """
        d_view, a_view = self.views()
        if wish_d is None:
            wish_d, self.mem_d = self._act_d(self.game, d_view, self.mem_d)
        if wish_a is None:
            wish_a, self.mem_a = self._act_a(self.game, a_view, self.mem_a)
        if recorder is not None:
            recorder.record(self.state, self.seen, self.tracks, self.knowledge, self.mem_d,
                            self.mem_a)  # fmt: skip
        game, state = self.game, self.state
        moved_d, moved_a = move_teams_batch(
            game, state, _headings(wish_d), _headings(wish_a), self.memos
        )
        last = self.steps + 1 >= game.steps
        self.state = resolve_batch(
            game, state, moved_d, moved_a, self.seen.by_defenders, self.log, last
        )
        self.steps += 1
        self.seen = self._sense()

    def result(self, fused_: bool = False) -> Rollout:
        """The Rollout of the batch as it stands."""
        return Rollout(self.state, self.log, self.tracks, self.knowledge, self.mem_d,
                       self.mem_a, self.steps, fused_)  # fmt: skip


def rollout(
    game: GameParams,
    defenders: Strategy,
    attackers: Strategy,
    state: GameState,
    rngs: Sequence[np.random.Generator],
    recorder: Recorder | None = None,
    on_step: Callable[[int, GameState], None] | None = None,
    fuse: bool = True,
) -> Rollout:
    """Play the episodes of ``state`` to the end.

    Args:
        game: the compiled scenario.
        defenders, attackers: the two strategies.
        state: the initial state (B episodes).
        rngs: one generator per episode (strategies may draw from them at init).
        recorder: optional; records the states of its chosen episodes every step.
        on_step: optional callback (step index, state) for progress display; it must not
            change anything.
        fuse: play the fused driver where both strategies provide a kernel: the same
            numbers, faster.
    """
    pair = fused.kernels(defenders, attackers, game) if fuse else None
    if pair is not None:
        play = _Fused(game, defenders, attackers, state, rngs)
        play.steps = fused.play(
            game, pair, play.state, play.memos, play.tracks, play.knowledge, play.log,
            play.mem_d, play.mem_a, recorder, on_step,
        )  # fmt: skip
    else:
        play = Play(game, defenders, attackers, state, rngs)
        while not play.over:
            play.step(recorder=recorder)
            if on_step is not None:
                on_step(play.steps, play.state)
    if recorder is not None:
        recorder.finish(play.state)
    return play.result(pair is not None)


class _Fused(Play):
    """The batch set up for the fused driver, which senses within its own steps."""

    def _sense(self) -> Detections:
        B, N = self.state.defenders.active.shape
        return Detections.empty(B, N, self.state.attackers.active.shape[1])


def _headings(wish) -> np.ndarray:
    return np.ascontiguousarray(wish, dtype=np.float64)


def own_arrays(state: GameState) -> GameState:
    """A copy of the state in C-contiguous, writeable arrays of its own.

    The fused path updates the state in place: the caller's start is never touched. (A
    broadcast start, one episode, is a read-only view; a read-only argument is another type
    to Numba, which would compile every kernel a second time.)
    """

    def own(x: np.ndarray) -> np.ndarray:
        return np.array(x, order="C", copy=True)

    d, a = state.defenders, state.attackers
    return GameState(
        TeamState(own(d.pos), own(d.heading), own(d.active)),
        TeamState(own(a.pos), own(a.heading), own(a.active)),
        own(state.time_s),
        own(state.done),
        own(state.outcome),
    )
