"""``InterceptVectorEnv``: B episodes stepped together by the batch kernels (Gymnasium).

One ``Stepper`` of B rows plays every sub-environment at once (``envs.engine``): one call of
each batch kernel per step for all B episodes, and (B, ...) arrays in and out. Each row is
the episode an :class:`~uavintercept.envs.single.InterceptEnv` would play with the same
seed, episode number and actions (the same observations, rewards, flags and infos,
tested). Autoreset is ``NEXT_STEP``: the step after an episode ends returns the next
episode's first observation, with reward 0 and both flags false (that step's action is not
used).

Which episodes: ``reset(seed=s)`` starts episodes 0..B-1 of the run ``simulate(scenario,
seed=s, episodes=B)``; the rows that restart together at a step play episodes 0..n-1 of a
new run of n episodes, its seed drawn from the environment's generator (seeded by the last
``reset(seed=...)``). ``info`` tells each new episode's ``seed``, ``episode`` and
``total_episodes``, with which ``simulate`` or ``InterceptEnv.reset`` replays it.
"""

from __future__ import annotations

from pathlib import Path
from typing import Any

import numpy as np
from gymnasium.vector import AutoresetMode, VectorEnv
from gymnasium.vector.utils import batch_space

from uavintercept.config.limits import is_int
from uavintercept.config.scenario import Scenario
from uavintercept.envs import actions as act
from uavintercept.envs.engine import Engine
from uavintercept.envs.observe import observation_space, team_observation
from uavintercept.envs.rewards import RewardFn, team_total
from uavintercept.envs.seeding import choose_run
from uavintercept.envs.setup import DEFAULT_SCENARIO, OTHER, make_setup


class InterceptVectorEnv(VectorEnv):
    """B sub-environments of :class:`~uavintercept.envs.single.InterceptEnv`, batched.

    Args:
        num_envs: B.
        scenario, team, opponent, overrides, action, levels, observation, reward,
            reference: as :class:`~uavintercept.envs.single.InterceptEnv`.
        render_mode: None (render a single ``InterceptEnv`` to see an episode).
    """

    metadata: dict[str, Any] = {"autoreset_mode": AutoresetMode.NEXT_STEP, "render_modes": []}

    def __init__(
        self,
        num_envs: int = 1,
        scenario: Scenario | str | Path = DEFAULT_SCENARIO,
        *,
        team: str = "defenders",
        opponent: Any = None,
        overrides: dict | None = None,
        action: str = "turn",
        levels: int = 5,
        observation: str = "partial",
        reward: RewardFn | None = None,
        reference: Any = None,
        render_mode: str | None = None,
    ) -> None:
        if not is_int(num_envs) or num_envs < 1:
            raise ValueError(f"num_envs: expected an integer >= 1 (got {num_envs!r})")
        if team not in OTHER:
            raise ValueError(f"team: expected 'defenders' or 'attackers' (got {team!r})")
        if render_mode is not None:
            raise ValueError(
                f"render_mode: the vector environment does not render; render a single "
                f"InterceptEnv to see an episode (got {render_mode!r})"
            )
        self.setup = make_setup(
            scenario,
            learners=team,
            opponent=opponent,
            overrides=overrides,
            action=action,
            levels=levels,
            observation=observation,
            reward=reward,
            reference=reference,
        )
        self.num_envs, self.team = int(num_envs), team
        self.scenario, self.game = self.setup.scenario, self.setup.game
        P, Q = self.setup.count(team), self.setup.count(OTHER[team])
        self.single_action_space = act.action_space(action, P, self.setup.levels)
        self.single_observation_space = observation_space(P, Q, rows=P)
        self.action_space = batch_space(self.single_action_space, self.num_envs)
        self.observation_space = batch_space(self.single_observation_space, self.num_envs)
        self._scale = act.turn_scale(self.game.team(team).turn_step)
        self._engine = Engine(self.setup, self.num_envs)
        self._pending = np.zeros(0, np.int64)

    @property
    def stepper(self):
        """The ``game.loop.Stepper`` of the B episodes (None before the first reset)."""
        return self._engine.stepper

    def reset(self, *, seed: int | None = None, options: dict | None = None):
        """Start an episode in every sub-environment: row i plays episode
        ``first_episode + i`` of the run with seed ``seed`` and ``total_episodes``
        episodes, as ``simulate(scenario, seed=seed, episodes=total_episodes)`` does.

        Args:
            seed: the run's seed (None: drawn from the environment's generator); it also
                seeds the generator that draws the seeds of the autoreset runs.
            options: ``first_episode`` (default 0) and ``total_episodes`` (default
                ``first_episode + B``).

        Returns:
            Observations (B, count, F) and ``info`` (``seed``, ``episode``,
            ``total_episodes`` arrays (B,) with their ``_key`` masks).
        """
        B = self.num_envs
        super().reset(seed=seed)
        run = choose_run(seed, self.np_random)
        first, total = _first_and_total(options, B)
        rows = np.arange(B)
        self._engine.start(rows, run, first + rows, total)
        self._pending = np.zeros(0, np.int64)
        info: dict[str, Any] = {}
        _put_start(info, rows, np.full(B, run), first + rows, np.full(B, total), B)
        info.update(self._reference_info())
        return self._observe(), info

    def step(self, actions):
        """Step every sub-environment (see the module docstring for autoreset).

        Args:
            actions: (B, count) actions.

        Returns:
            observations (B, count, F) float32, rewards (B,) float64, terminations (B,),
            truncations (B,), infos (``outcome`` and ``episodes_row`` for the rows that
            ended, ``seed``/``episode``/``total_episodes`` for the rows that restarted, each
            with its ``_key`` mask).
        """
        if self.stepper is None:
            raise RuntimeError("no episodes in play: call reset() first")
        s, team, B = self.setup, self.team, self.num_envs
        heading = getattr(self.stepper.state, team).heading
        wish = act.desired_headings(s.action, actions, heading, self._scale, s.levels, "actions")
        out = self._engine.step({team: wish})
        rewards = team_total(s.reward(out.events, team), B, s.count(team), "reward")
        terminated, truncated = out.terminated.copy(), out.truncated.copy()
        infos: dict[str, Any] = {}
        ended = np.flatnonzero(terminated | truncated)
        if len(ended):
            _put_end(infos, ended, self._engine.results(ended), B)
        restart = self._pending
        if len(restart):  # one new run for the rows restarting together
            run, n = choose_run(None, self.np_random), len(restart)
            self._engine.start(restart, run, np.arange(n), n)
            rewards[restart] = 0.0
            terminated[restart] = False
            truncated[restart] = False
            _put_start(infos, restart, np.full(n, run), np.arange(n), np.full(n, n), B)
        self._pending = ended
        infos.update(self._reference_info())
        return self._observe(), rewards, terminated, truncated, infos

    def _observe(self) -> np.ndarray:
        s = self.setup
        return team_observation(
            s.game, self.team, self.stepper.views(), self.stepper.state, s.observation, s.length_km
        )

    def _reference_info(self) -> dict:
        if self.team not in self._engine.reference:
            return {}
        desired = self._engine.reference[self.team].copy()
        heading = getattr(self.stepper.state, self.team).heading
        s = self.setup
        a = act.action_of_heading(s.action, desired, heading, self._scale, s.levels)
        every = np.ones(self.num_envs, np.bool_)
        return {
            "reference_heading": desired,
            "_reference_heading": every,
            "reference_action": a,
            "_reference_action": every.copy(),
        }

    def close_extras(self, **kwargs: Any) -> None:
        """Nothing to release."""


def _first_and_total(options: dict | None, B: int) -> tuple[int, int]:
    """``first_episode`` and ``total_episodes`` of the vector ``reset`` options."""
    options = dict(options or {})
    unknown = sorted(set(options) - {"first_episode", "total_episodes"})
    if unknown:
        raise ValueError(
            f"reset options: unknown {unknown} (the options are first_episode and total_episodes)"
        )
    first = options.get("first_episode", 0)
    if not is_int(first) or first < 0:
        raise ValueError(f"reset options: first_episode: expected an integer >= 0 (got {first!r})")
    total = options.get("total_episodes", int(first) + B)
    if not is_int(total) or total < first + B:
        raise ValueError(
            f"reset options: total_episodes: expected an integer >= first_episode + {B} "
            f"(the episodes {first}..{first + B - 1} are played) (got {total!r})"
        )
    return int(first), int(total)


def _column(values: np.ndarray, B: int) -> np.ndarray:
    """An empty (B,) info array for a table column, of the type SyncVectorEnv would make."""
    if values.dtype.kind in "iu":
        return np.zeros(B, np.int64)
    if values.dtype.kind == "f":
        return np.zeros(B, np.float64)
    if values.dtype.kind == "b":
        return np.zeros(B, np.bool_)
    return np.full(B, None, dtype=object)


def _put(infos: dict, key: str, rows: np.ndarray, values: np.ndarray, B: int) -> None:
    """Write ``values`` at ``rows`` of the info array ``key`` and its mask."""
    if key not in infos:
        infos[key] = _column(np.asarray(values), B)
        infos[f"_{key}"] = np.zeros(B, np.bool_)
    infos[key][rows] = values
    infos[f"_{key}"][rows] = True


def _put_start(infos: dict, rows, runs, eps, totals, B: int) -> None:
    for key, values in (("seed", runs), ("episode", eps), ("total_episodes", totals)):
        _put(infos, key, rows, values, B)


def _put_end(infos: dict, rows: np.ndarray, columns: dict[str, np.ndarray], B: int) -> None:
    _put(infos, "outcome", rows, columns["outcome"], B)
    row_info = infos.setdefault("episodes_row", {})
    for col, values in columns.items():
        _put(row_info, col, rows, values, B)
    mask = infos.setdefault("_episodes_row", np.zeros(B, np.bool_))
    mask[rows] = True
