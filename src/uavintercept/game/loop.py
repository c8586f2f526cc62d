"""The game loop on one screen: sense -> decide -> move -> resolve events (SPEC §0).

Every agent's command is computed from the state at time t, then everyone moves (decide, then
integrate). The loop is plain Python; each line calls batch-wide kernels. For the study's
strategies the same step runs inside one kernel instead (``uavintercept.game.fused``), with the
same numbers; ``rollout(..., fuse=False)`` keeps this loop.
"""

from __future__ import annotations

from collections.abc import Callable, Sequence
from dataclasses import dataclass

import numpy as np

from uavintercept.config.params import GameParams, TeamParams
from uavintercept.game import fused
from uavintercept.game.state import GameState, TeamState
from uavintercept.records.trajectory import Recorder
from uavintercept.rules.capture.events import EventLog, initial_clearance, resolve_step
from uavintercept.rules.motion import move_batch, move_teams_batch
from uavintercept.rules.sensing import views as sensing
from uavintercept.strategies.base import Memory, Strategy

_BOUNDARY = fused.BOUNDARY_CODE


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
    """

    final: GameState
    log: EventLog
    tracks: sensing.TrackState
    knowledge: sensing.AttackerKnowledge
    defender_memory: Memory
    attacker_memory: Memory
    steps: int


def move(params: GameParams, team: TeamState, tp: TeamParams, desired, done) -> TeamState:
    """Turn-limited constant-speed move of one team (SPEC §0 steps 3-4)."""
    pos, heading = move_batch(
        team.pos,
        team.heading,
        team.active,
        np.ascontiguousarray(desired, np.float64),
        tp.speed,
        tp.turn_step,
        params.dt,
        params.region,
        _BOUNDARY[params.scenario.motion.boundary],
        done,
    )
    return TeamState(pos, heading, team.active)


def move_teams(params: GameParams, state: GameState, wish_d, wish_a) -> tuple[TeamState, TeamState]:
    """:func:`move` of both teams, fused in one kernel (the loop's path, same numbers)."""
    d, a = state.defenders, state.attackers
    pd, pa = params.defenders, params.attackers
    d_pos, d_heading, a_pos, a_heading = move_teams_batch(
        d.pos, d.heading, d.active, np.ascontiguousarray(wish_d, np.float64), pd.speed,
        pd.turn_step, a.pos, a.heading, a.active, np.ascontiguousarray(wish_a, np.float64),
        pa.speed, pa.turn_step, params.dt, params.region,
        _BOUNDARY[params.scenario.motion.boundary], state.done,
    )  # fmt: skip
    return TeamState(d_pos, d_heading, d.active), TeamState(a_pos, a_heading, a.active)


def rollout(
    params: GameParams,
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
        params: the compiled scenario.
        defenders, attackers: the two strategies.
        state: the initial state (B episodes).
        rngs: one generator per episode (strategies may draw from them at init).
        recorder: optional; records the states of its chosen episodes every step.
        on_step: optional callback (step index, state) for progress display; it must not
            change anything.
        fuse: play the fused kernel where the strategies have one (``fused.supports``):
            the same numbers, faster.
    """
    state = _own_arrays(state)
    B, N = state.defenders.active.shape
    M = state.attackers.active.shape[1]
    tracks = sensing.TrackState.empty(B, N, M)
    knowledge = sensing.AttackerKnowledge.empty(B, M, N)
    log = EventLog.empty(B, M)
    initial_clearance(params, state, log)
    mem_d = defenders.init_memory(params, state, rngs)
    mem_a = attackers.init_memory(params, state, rngs)
    if fuse and fused.supports(defenders, attackers):
        step = fused.play(
            params, defenders, attackers, state, tracks, knowledge, log, mem_d, mem_a,
            recorder, on_step,
        )  # fmt: skip
        if recorder is not None:
            recorder.finish(state)
        return Rollout(state, log, tracks, knowledge, mem_d, mem_a, step)
    step = 0
    while step < params.steps and not state.done.all():
        det = sensing.sense(params, state, tracks, knowledge)  # detect + update_knowledge
        wish_d, mem_d = defenders.act(params, sensing.defender_view(state, tracks, det), mem_d)
        wish_a, mem_a = attackers.act(params, sensing.attacker_view(state, knowledge), mem_a)
        if recorder is not None:
            recorder.record(state, det, tracks, knowledge, mem_d, mem_a)
        moved_d, moved_a = move_teams(params, state, wish_d, wish_a)  # both teams' move()
        last = step + 1 >= params.steps
        state = resolve_step(params, state, moved_d, moved_a, det.by_defenders, log, last)
        step += 1
        if on_step is not None:
            on_step(step, state)
    if recorder is not None:
        recorder.finish(state)
    return Rollout(state, log, tracks, knowledge, mem_d, mem_a, step)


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
