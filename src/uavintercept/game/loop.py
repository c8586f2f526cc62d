"""The game played step by step from Python: sense -> decide -> move -> resolve (SPEC §0).

:class:`Stepper` is one batch of episodes in play, one step per :meth:`Stepper.step`: the
stages of ``game.step`` for every episode of the batch, with each team's decisions between
them (its strategy's ``act``, its kernel over the batch, or a learner's headings, as the
learning environments give them). Where both strategies provide a per-episode kernel,
:func:`rollout` plays the same steps in the compiled driver instead (``game.fused``), with
the same numbers; ``rollout(..., fuse=False)`` keeps this loop.
"""

from __future__ import annotations

from collections.abc import Callable, Sequence

import numpy as np

from uavintercept.compile.runner import KernelRunner
from uavintercept.config.params import GameParams
from uavintercept.game import fused
from uavintercept.game.initial import EpisodeRngs
from uavintercept.game.step import StepScratch, advance_batch, sense_batch
from uavintercept.records.recorder import Recorder
from uavintercept.rules.sensing.detect import perfect_sensing, perfect_sensors
from uavintercept.state import (
    AttackerView,
    DefenderView,
    GameState,
    Rollout,
    TeamState,
    World,
    attacker_view,
    defender_view,
)
from uavintercept.strategies.base import Memory, Strategy, StrategyBase, View

Decide = Callable[[GameParams, View, Memory], tuple[np.ndarray, Memory]]


def decider(strategy: Strategy, game: GameParams) -> Decide:
    """How the loop asks ``strategy`` for its desired headings in ``game``: its own ``act``
    where it has one, else its kernel over the batch (``compile.runner``; its runner and
    scratch made once, not at every step)."""
    own = getattr(type(strategy), "act", None)
    if own is not None and own is not StrategyBase.act:
        return strategy.act
    kernel = strategy.kernel(game) if callable(getattr(strategy, "kernel", None)) else None
    if kernel is None:
        return strategy.act  # (StrategyBase.act says what is missing)
    runner = KernelRunner(kernel, game)
    return lambda _game, view, memory: runner.act(view, memory)


class Stepper:
    """A batch of episodes in play, one step per :meth:`step`.

    On creation (and after every step) both sides have sensed the current state: the
    world's ``seen`` holds this step's detections and :meth:`views` what each side knows.

    Args:
        game: the compiled scenario.
        defenders, attackers: the two strategies.
        state: the initial state (B episodes); copied, never changed.
        rngs: one generator per episode (strategies may draw from them at init).
        sense: sense the start (the fused driver senses within its own steps).
        sense_keys: (B,) uint64, each episode's sensing stream (SPEC 12.1); default: the
            ``sense_keys`` of ``rngs`` where they are ``EpisodeRngs``, else zeros, which
            only perfect sensors may use (they draw nothing).

    Raises:
        ValueError: imperfect sensors and no sensing keys.
    """

    def __init__(
        self,
        game: GameParams,
        defenders: Strategy,
        attackers: Strategy,
        state: GameState,
        rngs: Sequence[np.random.Generator],
        sense: bool = True,
        sense_keys: np.ndarray | None = None,
    ) -> None:
        self.game, self.defenders, self.attackers = game, defenders, attackers
        if sense_keys is None and isinstance(rngs, EpisodeRngs):
            sense_keys = rngs.sense_keys
        if sense_keys is None and not perfect_sensors(game):
            raise ValueError(
                "imperfect sensors (SPEC 12.1) draw from each episode's sensing stream: "
                "give sense_keys, or the EpisodeRngs of game.initial.initial_state"
            )
        self.world = World.start(
            game, own_arrays(state), sense_key=sense_keys, imperfect=not perfect_sensing(game)
        )
        self.scratch = StepScratch.empty(self.world.state)
        self.mem_d = defenders.init_memory(game, self.world.state, rngs)
        self.mem_a = attackers.init_memory(game, self.world.state, rngs)
        self.steps = 0
        self._decide_d = self._decide_a = None
        if sense:
            sense_batch(self.world)

    @property
    def state(self) -> GameState:
        """The game at the current time (the batch's arrays, updated in place)."""
        return self.world.state

    @property
    def over(self) -> bool:
        """Every episode has ended, or the time limit is reached."""
        return self.steps >= self.game.steps or bool(self.state.done.all())

    def views(self) -> tuple[DefenderView, AttackerView]:
        """What each team knows at the current time (the batch's arrays, not copies)."""
        return defender_view(self.world), attacker_view(self.world)

    def decide(self, team: str, view: View, memory: Memory) -> tuple[np.ndarray, Memory]:
        """``team``'s strategy's desired headings for ``view`` (:func:`decider`)."""
        if team == "defenders":
            if self._decide_d is None:
                self._decide_d = decider(self.defenders, self.game)
            return self._decide_d(self.game, view, memory)
        if team == "attackers":
            if self._decide_a is None:
                self._decide_a = decider(self.attackers, self.game)
            return self._decide_a(self.game, view, memory)
        raise ValueError(f"team must be 'defenders' or 'attackers', got {team!r}")

    def step(
        self,
        wish_d: np.ndarray | None = None,
        wish_a: np.ndarray | None = None,
        recorder: Recorder | None = None,
        last: np.ndarray | None = None,
    ) -> None:
        """Decide, move and resolve one step of every running episode, then sense.

        Args:
            wish_d, wish_a: desired headings (B, N), (B, M) rad of a team that is not played
                by its strategy (a learner's); None: the team's strategy decides.
            recorder: optional; records the state at t with what both sides sensed and
                decided.
            last: (B,) bool, each episode's last step (a running episode then times out);
                default: every episode's, at the batch's step count ``game.steps``.
        """
        d_view, a_view = self.views()
        if wish_d is None:
            wish_d, self.mem_d = self.decide("defenders", d_view, self.mem_d)
        if wish_a is None:
            wish_a, self.mem_a = self.decide("attackers", a_view, self.mem_a)
        if recorder is not None:
            w = self.world
            recorder.record(w.state, w.seen, w.tracks, w.know, w.pictures, self.mem_d, self.mem_a)
        if last is None:
            last = np.full(self.state.done.shape, self.steps + 1 >= self.game.steps)
        scratch = self.scratch._replace(wish_d=_headings(wish_d), wish_a=_headings(wish_a))
        advance_batch(self.world, scratch, np.ascontiguousarray(last, np.bool_))
        self.steps += 1
        sense_batch(self.world)

    def result(self, fused_: bool = False) -> Rollout:
        """The Rollout of the batch as it stands."""
        w = self.world
        return Rollout(w.state, w.log, w.tracks, w.know, self.mem_d, self.mem_a, self.steps,
                       fused_)  # fmt: skip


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
    stepper = Stepper(game, defenders, attackers, state, rngs, sense=pair is None)
    if pair is not None:
        stepper.steps = fused.run_driver(
            pair, stepper.world, stepper.mem_d, stepper.mem_a, recorder, on_step
        )
    else:
        while not stepper.over:
            stepper.step(recorder=recorder)
            if on_step is not None:
                on_step(stepper.steps, stepper.state)
    if recorder is not None:
        recorder.finish(stepper.state)
    return stepper.result(pair is not None)


def _headings(wish) -> np.ndarray:
    return np.ascontiguousarray(wish, dtype=np.float64)


def own_arrays(state: GameState) -> GameState:
    """A copy of the state in C-contiguous, writeable arrays of its own.

    The step updates the state in place: the caller's start is never touched. (A broadcast
    start, one episode, is a read-only view; a read-only argument is another type to Numba,
    which would compile every kernel a second time.)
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
