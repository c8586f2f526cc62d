"""``InterceptEnv``: a Gymnasium environment in which a learner plays one team.

The learner controls every agent of its team at once (actions (count,), observations
(count, F): one egocentric row per agent, ``envs.observe``); the other team is a scripted
strategy. One step of the environment is one time step of the game (``game.loop.Stepper``).
See ``docs/environments.md``.
"""

from __future__ import annotations

from pathlib import Path
from typing import Any

import gymnasium as gym
import numpy as np

from uavintercept.config.scenario import Scenario
from uavintercept.envs import actions as act
from uavintercept.envs import render
from uavintercept.envs.engine import Engine
from uavintercept.envs.info import end_info, start_info
from uavintercept.envs.observe import observation_space, team_observation
from uavintercept.envs.rewards import RewardFn, team_total
from uavintercept.envs.seeding import choose_episode
from uavintercept.envs.setup import DEFAULT_SCENARIO, OTHER, make_setup


class InterceptEnv(gym.Env):
    """One episode at a time; the learner plays ``team``, a strategy plays the other.

    Args:
        scenario: a preset name, a TOML path or a ``Scenario`` (default
            ``"seed-montecarlo"``).
        team: the learner's team, ``"defenders"`` or ``"attackers"``.
        opponent: the other team's strategy, a registered name or a strategy object
            (default the study's: ``vo-evasion`` against defenders, ``voronoi-defense``
            against attackers).
        overrides: dotted scenario keys to change, e.g. ``{"t_max_s": 600.0}``.
        action: ``"turn"`` (Box [-1, 1] per agent: theta* = theta + a * turn step),
            ``"discrete"`` (``levels`` turns from -1 to 1) or ``"heading"`` (theta*, rad).
        levels: number of discrete turns.
        observation: ``"partial"`` (what the team knows) or ``"full-debug"`` (the true
            opponents; for debugging only).
        reward: ``reward(events, team)`` -> (B,) or (B, count) (summed over the team);
            default ``DefaultReward()``.
        reference: a strategy of the learner's team whose desired headings
            (``info["reference_heading"]``) and actions (``info["reference_action"]``) are
            given at every step; playing them plays that strategy.
        render_mode: None, ``"rgb_array"`` or ``"human"`` (where a display exists).
    """

    metadata: dict[str, Any] = {"render_modes": list(render.MODES), "render_fps": render.FPS}

    def __init__(
        self,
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
        if team not in OTHER:
            raise ValueError(f"team: expected 'defenders' or 'attackers' (got {team!r})")
        self.metadata = {**type(self).metadata, "render_modes": render.render_modes()}
        render.check_mode(render_mode)
        self.render_mode = render_mode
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
        self.team = team
        self.scenario, self.game = self.setup.scenario, self.setup.game
        P, Q = self.setup.count(team), self.setup.count(OTHER[team])
        self.action_space = act.action_space(action, P, self.setup.levels)
        self.observation_space = observation_space(P, Q, rows=P)
        self._scale = act.turn_scale(self.game.team(team).turn_step)
        self._engine = Engine(self.setup, 1)
        self._run_seed: int | None = None
        self._ended = False
        self._frames = None if render_mode is None else render.Frames(self.scenario, render_mode)

    @property
    def stepper(self):
        """The ``game.loop.Stepper`` of the episode (None before the first reset)."""
        return self._engine.stepper

    def reset(self, *, seed: int | None = None, options: dict | None = None):
        """Start an episode (``envs.seeding``: which one ``seed`` and ``options`` choose).

        Returns:
            The observation (count, F) float32 and ``info``: ``seed``, ``episode``,
            ``total_episodes`` (and the reference's heading and action, with one).
        """
        super().reset(seed=seed)
        run, k, total = choose_episode(seed, options, self._run_seed, self.np_random)
        self._run_seed = run
        self._engine.start(np.zeros(1, np.int64), run, k, total)
        self._ended = False
        info = start_info(run, k, total)
        info.update(self._reference_info())
        if self._frames is not None:
            self._frames.after(self.stepper, new_episode=True)
        return self._observe(), info

    def step(self, action):
        """Play one time step with the team's ``action``.

        Returns:
            observation, reward, terminated (captured or breached), truncated (the time
            limit), info (at the end: ``outcome`` and ``episodes_row``).

        Raises:
            RuntimeError: no episode in play (call ``reset``).
            ValueError: an action of the wrong shape or value.
        """
        if self.stepper is None or self._ended:
            raise RuntimeError("no episode in play: call reset() first")
        setup, team = self.setup, self.team
        heading = getattr(self.stepper.state, team).heading
        wish = act.desired_headings(
            setup.action, np.asarray(action)[None], heading, self._scale, setup.levels, "action"
        )
        out = self._engine.step({team: wish})
        P = setup.count(team)
        reward = team_total(setup.reward(out.events, team), 1, P, "reward")
        terminated, truncated = bool(out.terminated[0]), bool(out.truncated[0])
        info = self._reference_info()
        if terminated or truncated:
            self._ended = True
            info.update(end_info(self._engine.results(np.zeros(1, np.int64)), 0))
        if self._frames is not None:
            self._frames.after(self.stepper, new_episode=False)
        return self._observe(), float(reward[0]), terminated, truncated, info

    def _observe(self) -> np.ndarray:
        s = self.setup
        obs = team_observation(
            s.game, self.team, self.stepper.views(), self.stepper.state, s.observation, s.length_km
        )
        return obs[0]

    def _reference_info(self) -> dict:
        if self.team not in self._engine.reference:
            return {}
        desired = self._engine.reference[self.team]
        heading = getattr(self.stepper.state, self.team).heading
        a = act.action_of_heading(
            self.setup.action, desired, heading, self._scale, self.setup.levels
        )
        return {"reference_heading": desired[0].copy(), "reference_action": a[0]}

    def render(self):
        """The episode so far: an (H, W, 3) uint8 array (``"rgb_array"``), or drawn in a
        window (``"human"``, returns None); None without a render mode."""
        if self._frames is None:
            gym.logger.warn("render() without a render_mode: pass render_mode='rgb_array'")
            return None
        return self._frames.render()

    def close(self) -> None:
        """Close the window of ``"human"`` rendering (if any)."""
        if self._frames is not None:
            self._frames.close()
