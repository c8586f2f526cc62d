"""B episodes of one :class:`~uavintercept.envs.setup.Setup` in play, stepped together.

The step is ``game.loop.Stepper``'s (sense -> decide -> move -> resolve, SPEC §0): the
learning team's desired headings are passed to ``Stepper.step``, the scripted team's strategy
decides.
The engine adds what an environment needs on top: episodes that start and end at different
times in one batch (the rows of an ended episode are replaced by a fresh episode's,
``rows.put_rows``), each episode's step count, what a step did (:class:`StepEvents`), the
rewards, the reference strategies' headings, and the episodes' result rows.

Each row keeps its own step count: rows started at different times reach their last step
(where a running episode times out, SPEC §0) at different steps of the batch, so each step
passes every row's own last-step flag (``Stepper.step``'s ``last``).
"""

from __future__ import annotations

from collections.abc import Sequence
from typing import NamedTuple

import numpy as np

from uavintercept.envs.outcomes import episode_columns, rollout_of_rows
from uavintercept.envs.rewards import StepEvents
from uavintercept.envs.rows import check_batched, concat_rows, owned, put_rows, take_rows
from uavintercept.envs.setup import Setup
from uavintercept.game.initial import initial_state
from uavintercept.game.loop import Stepper, decider
from uavintercept.game.simulate import strategy_headings
from uavintercept.game.step import StepScratch
from uavintercept.records.results import tables_from_rollout
from uavintercept.state import Outcome

CAPTURED, TIMEOUT = int(Outcome.CAPTURED), int(Outcome.TIMEOUT)


class Step(NamedTuple):
    """What :meth:`Engine.step` returns (B rows each).

    Attributes:
        events: the step's StepEvents.
        terminated: (B,) ended by capture or breach in this step.
        truncated: (B,) ended at the time limit in this step.
        left: (B, M) attackers that left the game in this step (captured, or breached where
            breaches take them out).
    """

    events: StepEvents
    terminated: np.ndarray
    truncated: np.ndarray
    left: np.ndarray


class _Chain(Sequence):
    """Several batches' episode generators as one sequence."""

    def __init__(self, parts: list[Sequence]) -> None:
        self.parts = parts
        self.index = [(p, i) for p in parts for i in range(len(p))]

    def __len__(self) -> int:
        return len(self.index)

    def __getitem__(self, b):
        if isinstance(b, slice):
            return [self[i] for i in range(*b.indices(len(self)))]
        part, i = self.index[b]
        return part[i]


class Engine:
    """B episodes in play.

    Args:
        setup: what is played.
        batch: B.
    """

    def __init__(self, setup: Setup, batch: int) -> None:
        self.setup, self.B = setup, int(batch)
        game = setup.game
        self.decide = {t: decider(s, game) for t, s in setup.slots.items()}
        M = setup.count("attackers")
        self.stepper: Stepper | None = None
        self.k = np.zeros(self.B, np.int64)  # steps played in each row's episode
        self.seed = np.zeros(self.B, np.int64)
        self.episode = np.zeros(self.B, np.int64)
        self.total = np.ones(self.B, np.int64)
        self.start_attackers = np.zeros((self.B, M, 2))
        self.reference = {t: np.full((self.B, setup.count(t)), np.nan) for t in setup.references}

    # -- starting episodes --------------------------------------------------------------

    def start(self, rows: np.ndarray, seeds, episodes, totals) -> None:
        """Start new episodes in ``rows``: row r plays episode ``episodes[r]`` of the run
        (``seeds[r]``, ``totals[r]`` episodes), as ``simulate`` would."""
        rows = np.asarray(rows, np.int64)
        seeds, episodes, totals = (
            np.broadcast_to(np.asarray(v, np.int64), rows.shape) for v in (seeds, episodes, totals)
        )
        s, game = self.setup.scenario, self.setup.game
        order, states, rngs = [], [], []
        for seed, total in sorted({(int(a), int(b)) for a, b in zip(seeds, totals, strict=True)}):
            sel = np.flatnonzero((seeds == seed) & (totals == total))
            state, g_rngs = initial_state(s, game, episodes[sel], total, seed)
            states.append(state)
            rngs.append(g_rngs)
            order.append(sel)
        sel = np.concatenate(order)
        rows, seeds, episodes, totals = rows[sel], seeds[sel], episodes[sel], totals[sel]
        state = concat_rows(states)
        starts = self.setup.starts
        state = strategy_headings(s, game, state, starts["defenders"], starts["attackers"])
        slots = self.setup.slots
        keys = np.concatenate([r.sense_keys for r in rngs])  # (each episode's, SPEC 12.1)
        fresh = Stepper(game, slots["defenders"], slots["attackers"], state, _Chain(rngs),
                        sense_keys=keys)  # fmt: skip
        refs = self._reference_act(fresh)
        if self.stepper is None:
            if not np.array_equal(np.sort(rows), np.arange(self.B)):
                raise ValueError("the first start must fill every row")
            fresh.mem_d, fresh.mem_a = owned(fresh.mem_d), owned(fresh.mem_a)
            check_batched(fresh.mem_d, self.B, "defenders' strategy memory")
            check_batched(fresh.mem_a, self.B, "attackers' strategy memory")
            self.stepper = fresh
            if not np.array_equal(rows, np.arange(self.B)):
                self._permute(np.argsort(rows))
        else:
            p = self.stepper
            mine, theirs = (
                (*p.world.batched(), p.mem_d, p.mem_a),
                (*fresh.world.batched(), fresh.mem_d, fresh.mem_a),
            )
            put_rows(mine, theirs, rows)
        for team, heading in refs.items():  # (rows[i] is fresh's row i)
            self.reference[team][rows] = heading
        self.k[rows] = 0
        self.seed[rows], self.episode[rows], self.total[rows] = seeds, episodes, totals
        self.start_attackers[rows] = state.attackers.pos

    def _permute(self, order: np.ndarray) -> None:
        """Reorder the rows of a play just made (``order``: new row -> old row)."""
        p = self.stepper
        w = p.world
        p.world = w.with_batched(take_rows(w.batched(), order))
        p.scratch = StepScratch.empty(p.world.state)
        p.mem_d, p.mem_a = take_rows(p.mem_d, order), take_rows(p.mem_a, order)

    def _reference_act(self, play: Stepper) -> dict[str, np.ndarray]:
        """The reference strategies' desired headings (B, count) on the current state of
        ``play``; called once per state, it advances their memory as playing would."""
        out = {}
        views = play.views()
        for team in self.reference:
            game = self.setup.game
            if team == "defenders":
                heading, play.mem_d = self.decide[team](game, views[0], play.mem_d)
            else:
                heading, play.mem_a = self.decide[team](game, views[1], play.mem_a)
            out[team] = np.array(heading, np.float64)
        return out

    # -- stepping -----------------------------------------------------------------------

    def step(self, wishes: dict[str, np.ndarray]) -> Step:
        """Play one step of every running episode with the learners' desired headings
        ``wishes`` (team -> (B, count) rad); ended episodes stay frozen."""
        p, game = self.stepper, self.setup.game
        before = owned(p.state)  # (the step updates the state in place)
        running = ~before.done
        active = before.attackers.active
        outcome0 = p.world.log.outcome.copy()
        breach0 = np.isnan(p.world.log.breach_s)
        last = self.k + 1 >= game.steps  # each row's own last step (module docstring)
        p.step(wish_d=wishes.get("defenders"), wish_a=wishes.get("attackers"), last=last)
        after = p.state
        self.k[running] += 1
        log = p.world.log
        ended = running & after.done
        events = StepEvents(
            game=game,
            before=before,
            after=after,
            running=running,
            captured=(log.outcome == CAPTURED) & (outcome0 != CAPTURED),
            capturer=log.capturer,
            breached=breach0 & ~np.isnan(log.breach_s),
            ended=ended,
            outcome=after.outcome,
        )
        timeout = after.outcome == TIMEOUT
        step = Step(events, ended & ~timeout, ended & timeout, active & ~after.attackers.active)
        for team, heading in self._reference_act(p).items():
            self.reference[team][running] = heading[running]
        return step

    # -- reading ------------------------------------------------------------------------

    def results(self, rows: np.ndarray) -> dict[str, np.ndarray]:
        """The ``episodes.parquet`` columns (R,) of the episodes in ``rows``, as they stand
        (rows of ended episodes: their final results; ``envs.outcomes``)."""
        rows = np.asarray(rows, np.int64)
        slots = self.setup.slots
        return episode_columns(
            self.setup.game,
            self.stepper,
            rows,
            self.start_attackers[rows],
            self.episode[rows],
            self.seed[rows],
            slots["defenders"],
            slots["attackers"],
        )

    def tables(self, rows: np.ndarray) -> dict:
        """``records.results.tables_from_rollout`` of the episodes in ``rows``: the episode,
        attacker and detection tables (DataFrames; slower than :meth:`results`)."""
        rows = np.asarray(rows, np.int64)
        out = rollout_of_rows(self.stepper, rows, int(self.k[rows].max(initial=0)))
        slots = self.setup.slots
        tables = tables_from_rollout(
            self.setup.game,
            out,
            self.start_attackers[rows],
            self.episode[rows],
            0,
            slots["defenders"],
            slots["attackers"],
        )
        tables["episodes"]["seed"] = self.seed[rows]
        return tables
