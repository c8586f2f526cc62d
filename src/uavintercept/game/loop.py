"""The game loop on one screen: sense -> decide -> move -> resolve events (SPEC §0).

Every agent's command is computed from the state at time t, then everyone moves (decide, then
integrate). The loop is plain Python; each line calls batch-wide kernels or a strategy's
``act``. Where both strategies provide a per-episode kernel, the same step runs inside one
composed kernel instead (``game.fused``), with the same numbers; ``rollout(..., fuse=False)``
keeps this loop.
"""

from __future__ import annotations

from collections.abc import Callable, Sequence
from dataclasses import dataclass

import numpy as np

from uavintercept.config.params import GameParams
from uavintercept.game import fused
from uavintercept.game.state import GameState, HeadingMemos, TeamState
from uavintercept.records.trajectory import Recorder
from uavintercept.rules.capture.log import EventLog
from uavintercept.rules.capture.resolve import resolve_batch
from uavintercept.rules.motion import move_teams_batch
from uavintercept.rules.sensing.knowledge import AttackerKnowledge, TrackState
from uavintercept.rules.sensing.tracks import sense_batch
from uavintercept.rules.sensing.views import attacker_view, defender_view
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
    state = _own_arrays(state)
    B, N = state.defenders.active.shape
    M = state.attackers.active.shape[1]
    memos = HeadingMemos.empty(B, N, M)
    tracks = TrackState.empty(B, N, M)
    know = AttackerKnowledge.empty(B, M, N)
    log = EventLog.start(state.attackers.pos, game.center, game.radius)
    mem_d = defenders.init_memory(game, state, rngs)
    mem_a = attackers.init_memory(game, state, rngs)
    pair = fused.kernels(defenders, attackers, game) if fuse else None
    if pair is not None:
        step = fused.play(
            game, pair, state, memos, tracks, know, log, mem_d, mem_a, recorder, on_step
        )
    else:
        step = 0
        while step < game.steps and not state.done.all():
            seen = sense_batch(game, state, memos, tracks, know)
            d_view = defender_view(state, memos, tracks, seen)
            wish_d, mem_d = defenders.act(game, d_view, mem_d)
            wish_a, mem_a = attackers.act(game, attacker_view(state, memos, know, seen), mem_a)
            if recorder is not None:
                recorder.record(state, seen, tracks, know, mem_d, mem_a)
            moved_d, moved_a = move_teams_batch(
                game, state, _headings(wish_d), _headings(wish_a), memos
            )
            last = step + 1 >= game.steps
            state = resolve_batch(game, state, moved_d, moved_a, seen.by_defenders, log, last)
            step += 1
            if on_step is not None:
                on_step(step, state)
    if recorder is not None:
        recorder.finish(state)
    return Rollout(state, log, tracks, know, mem_d, mem_a, step, pair is not None)


def _headings(wish) -> np.ndarray:
    return np.ascontiguousarray(wish, dtype=np.float64)


def _own_arrays(state: GameState) -> GameState:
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
