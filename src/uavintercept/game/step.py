"""THE step of the game (SPEC §0), written once: sense, decide, move, resolve.

One step of episode ``b`` is

1. :func:`before_decisions`: both sides sense the state at t (fans, tracks, known sets);
2. the decisions: each team's strategy turns what it knows (its view) into desired
   headings, from the state at t (:func:`hold_headings` first: an unwritten wish holds);
3. :func:`after_decisions`: both teams turn and move, then the events of the step
   (capture, breach, timeout) give the state at t + dt.

The compiled driver (``game/fused_template.py``) calls these functions for one episode
at a time, with the strategies' kernels between them; the Python loop (``game.loop``) calls
them for every episode of a batch (:func:`sense_batch`, :func:`advance_batch`) with the
strategies' ``act`` between them. So both play the same rules in the same order and give
the same numbers bit for bit (``tests/test_fused.py``); a new stage of the step (a launch,
a filter, a message exchange) is one edit here. Everything is updated in place: the
``state.World`` is the batch's arrays.
"""

from __future__ import annotations

from typing import NamedTuple

import numpy as np

from uavintercept.compile.jit import kernel, njit
from uavintercept.rules.capture.resolve import ResolveScratch, resolve_episode
from uavintercept.rules.launch import launch_episode
from uavintercept.rules.motion import move_episode
from uavintercept.rules.sensing.tracks import sense_episode
from uavintercept.state import GameState, TeamState, World, attacker_view, defender_view


class StepScratch(NamedTuple):
    """What one step writes on the way (each thread of the fused driver has its own).

    Attributes:
        wish_d, wish_a: (B, N), (B, M) desired headings, rad (the decisions).
        moved_d, moved_a: the teams after moving, before the events (``active`` is the
            state's own).
        resolve: the events' scratch (M,).
    """

    wish_d: np.ndarray
    wish_a: np.ndarray
    moved_d: TeamState
    moved_a: TeamState
    resolve: ResolveScratch

    @classmethod
    def empty(cls, state: GameState) -> StepScratch:
        """Scratch for the batch of ``state`` (uninitialised: every step writes it first)."""
        B, N = state.defenders.active.shape
        M = state.attackers.active.shape[1]
        return cls(
            np.empty((B, N)),
            np.empty((B, M)),
            TeamState(np.empty((B, N, 2)), np.empty((B, N)), state.defenders.active),
            TeamState(np.empty((B, M, 2)), np.empty((B, M)), state.attackers.active),
            ResolveScratch.empty(M),
        )


@kernel
def before_decisions(b: int, world: World) -> None:
    """Step 1 of episode ``b``: its detection rows cleared, then (if it is running) both
    sides' fan tests at t and the defenders' tracks and the attackers' known sets."""
    seen = world.seen
    for i in range(seen.by_defenders.shape[1]):  # an ended episode senses nothing
        for j in range(seen.by_defenders.shape[2]):
            seen.by_defenders[b, i, j] = False
            seen.by_attackers[b, j, i] = False
    if world.state.done[b]:
        return
    sense_episode(
        b, world.game, world.state, world.memos, seen, world.tracks, world.know, world.pictures,
        world.imperfect,
    )  # fmt: skip


@kernel
def hold_headings(b: int, world: World, scratch: StepScratch) -> None:
    """Before the decisions of episode ``b``: every wish is the agent's own heading (a
    strategy kernel that writes no wish for an agent holds its course)."""
    d, a = world.state.defenders, world.state.attackers
    for i in range(d.heading.shape[1]):
        scratch.wish_d[b, i] = d.heading[b, i]
    for j in range(a.heading.shape[1]):
        scratch.wish_a[b, j] = a.heading[b, j]


@kernel
def after_decisions(b: int, world: World, scratch: StepScratch, last: bool) -> None:
    """Step 3 of running episode ``b``: both teams turn toward their wishes and move, then
    the step's events give the state at t + dt, written in place, in which the attackers
    whose launch time has come enter play if the episode goes on (SPEC 11.1; those
    launched at t = 0 are in play from the start, ``game.initial``).

    Args:
        b: the episode's row.
        world: the batch.
        scratch: this step's wishes (written by the decisions) and scratch.
        last: this is the episode's last step (``ceil(t_max / dt)``): a running episode
            times out whatever rounding the accumulated time carries.
    """
    game, state, memos = world.game, world.state, world.memos
    move_episode(b, game, state.defenders, game.defenders, scratch.wish_d, scratch.moved_d,
                 memos.defenders)  # fmt: skip
    move_episode(b, game, state.attackers, game.attackers, scratch.wish_a, scratch.moved_a,
                 memos.attackers)  # fmt: skip
    resolve_episode(
        b, game, state, scratch.moved_d, scratch.moved_a, world.seen.by_defenders, world.log,
        state, last, scratch.resolve,
    )  # fmt: skip
    if not state.done[b]:
        launch_episode(b, world)


defender_view_of = njit(defender_view)  # (the same views, built inside compiled code)
attacker_view_of = njit(attacker_view)


@njit  # (serial: a parallel region cannot take NamedTuples of arrays)
def sense_batch(world: World) -> None:
    """:func:`before_decisions` for every episode of the batch."""
    for b in range(world.state.done.shape[0]):
        before_decisions(b, world)


@njit
def advance_batch(world: World, scratch: StepScratch, last: np.ndarray) -> None:
    """:func:`after_decisions` for every running episode of the batch (``last`` (B,) bool:
    each episode's last step)."""
    for b in range(world.state.done.shape[0]):
        if not world.state.done[b]:
            after_decisions(b, world, scratch, last[b])
