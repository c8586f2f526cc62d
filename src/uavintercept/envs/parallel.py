"""``InterceptParallelEnv``: one PettingZoo agent per defender and per attacker that learns.

Agents are named ``defender_<i>`` and ``attacker_<j>``; every agent acts at every step (the
game's simultaneous moves, SPEC §0). Either team may be scripted (``learners``). An
attacker agent is removed when it leaves the game (captured, or breached where breaches end
the episode or take the attacker out); every agent is removed when the episode ends. Each
agent observes its own egocentric row (``envs.observe``) and gets its team's reward (or its
own, from a reward function returning one per agent). See ``docs/environments.md``.
"""

from __future__ import annotations

import functools
from pathlib import Path
from typing import Any

import numpy as np
from gymnasium import spaces
from pettingzoo import ParallelEnv

from uavintercept.config.scenario import Scenario
from uavintercept.envs import actions as act
from uavintercept.envs import render
from uavintercept.envs.engine import Engine
from uavintercept.envs.info import end_info, start_info
from uavintercept.envs.observe import observation_space, team_observation
from uavintercept.envs.rewards import RewardFn, per_agent
from uavintercept.envs.seeding import choose_episode
from uavintercept.envs.setup import DEFAULT_SCENARIO, OTHER, make_setup
from uavintercept.state import Outcome

PREFIX = {"defenders": "defender", "attackers": "attacker"}
LABELS = [o.label for o in Outcome]


class InterceptParallelEnv(ParallelEnv):
    """The game as a PettingZoo parallel environment.

    Args:
        scenario: a preset name, a TOML path or a ``Scenario``.
        learners: ``"both"`` (default), ``"defenders"`` or ``"attackers"``: the teams whose
            agents are PettingZoo agents.
        opponent: the scripted team's strategy when one team learns (default the study's).
        overrides, action, levels, observation, reward: as ``InterceptEnv`` (one agent's
            action is a Box (1,) or, discrete, a ``Discrete(levels)``).
        reference: per learning team, a strategy whose desired heading and action each of
            its agents gets in ``info`` (a mapping team -> strategy; a single strategy with
            one learning team).
        render_mode: None, ``"rgb_array"`` or ``"human"`` (where a display exists).
    """

    metadata: dict[str, Any] = {
        "render_modes": list(render.MODES),
        "render_fps": render.FPS,
        "name": "uavintercept_intercept_v0",
        "is_parallelizable": True,
    }

    def __init__(
        self,
        scenario: Scenario | str | Path = DEFAULT_SCENARIO,
        *,
        learners: str | tuple[str, ...] = "both",
        opponent: Any = None,
        overrides: dict | None = None,
        action: str = "turn",
        levels: int = 5,
        observation: str = "partial",
        reward: RewardFn | None = None,
        reference: Any = None,
        render_mode: str | None = None,
    ) -> None:
        self.metadata = {**type(self).metadata, "render_modes": render.render_modes()}
        render.check_mode(render_mode)
        self.render_mode = render_mode
        self.setup = make_setup(
            scenario,
            learners=learners,
            opponent=opponent,
            overrides=overrides,
            action=action,
            levels=levels,
            observation=observation,
            reward=reward,
            reference=reference,
        )
        self.scenario, self.game = self.setup.scenario, self.setup.game
        self.teams = self.setup.learners
        self._index: dict[str, tuple[str, int]] = {}
        for team in self.teams:
            for i in range(self.setup.count(team)):
                self._index[f"{PREFIX[team]}_{i}"] = (team, i)
        self.possible_agents = list(self._index)
        self.agents: list[str] = []
        self._scale = {t: act.turn_scale(self.game.team(t).turn_step) for t in self.teams}
        self._engine = Engine(self.setup, 1)
        self._run_seed: int | None = None
        self._np_random = np.random.default_rng()
        size = 5 * (self.setup.count("defenders") + self.setup.count("attackers"))
        self.state_space = spaces.Box(-np.inf, np.inf, (size,), np.float32)
        self._frames = None if render_mode is None else render.Frames(self.scenario, render_mode)

    @functools.cache  # noqa: B019 - one space object per agent, as PettingZoo requires
    def observation_space(self, agent: str):
        """One agent's observation space: Box (F,) float32 (``envs.observe``)."""
        team = self._team_of(agent)
        return observation_space(self.setup.count(team), self.setup.count(OTHER[team]))

    @functools.cache  # noqa: B019
    def action_space(self, agent: str):
        """One agent's action space: Box (1,) (turn or heading) or Discrete(levels)."""
        self._team_of(agent)
        return act.agent_action_space(self.setup.action, self.setup.levels)

    def _team_of(self, agent: str) -> str:
        if agent not in self._index:
            names = ", ".join(self.possible_agents)
            raise ValueError(f"agent: expected one of {names} (got {agent!r})")
        return self._index[agent][0]

    @property
    def stepper(self):
        """The ``game.loop.Stepper`` of the episode (None before the first reset)."""
        return self._engine.stepper

    def reset(self, seed: int | None = None, options: dict | None = None):
        """Start an episode (``envs.seeding``); every possible agent is in play but the
        attackers still to launch (``attackers.launch_s``, SPEC 11.1), which appear in
        ``agents`` at the step they enter.

        Returns:
            observations and infos, one per agent (infos: ``seed``, ``episode``,
            ``total_episodes``).
        """
        if seed is not None:
            self._np_random = np.random.default_rng(int(seed))
        run, k, total = choose_episode(seed, options, self._run_seed, self._np_random, strict=False)
        self._run_seed = run
        self._engine.start(np.zeros(1, np.int64), run, k, total)
        self.agents = [a for a in self.possible_agents if self._in_play(a)]
        base = start_info(run, k, total)
        references = self._reference_infos(self.agents)
        infos = {a: {**base, **references[a]} for a in self.agents}
        if self._frames is not None:
            self._frames.after(self.stepper, new_episode=True)
        return self._observe(self.agents), infos

    def step(self, actions: dict):
        """One time step with every agent's action.

        Returns:
            observations, rewards, terminations, truncations, infos: one entry per agent in
            play at the step's start. An agent whose termination or truncation is true is
            removed from ``agents``; its info then has ``outcome`` (its own: an attacker's
            ``captured``/``breached``/``timeout``, a defender's the episode's) and, where the
            episode ended, ``episode_outcome`` and ``episodes_row`` (never-happened times
            are None). An attacker launched by this step (SPEC 11.1) enters ``agents`` and
            gets its first observation here (reward 0, neither terminated nor truncated).

        Raises:
            RuntimeError: no agent in play (call ``reset``).
            ValueError: a missing action, an action for an agent not in play, a bad value.
        """
        if not self.agents:
            raise RuntimeError("no agent in play: call reset() first")
        unknown = sorted(set(actions) - set(self.agents))
        missing = sorted(set(self.agents) - set(actions))
        if unknown or missing:
            raise ValueError(
                f"actions: expected one per agent in play ({', '.join(self.agents)}); "
                f"missing {missing}, not in play {unknown}"
            )
        state, setup = self.stepper.state, self.setup
        wishes = {}
        for team in self.teams:
            heading = getattr(state, team).heading
            a = self._team_actions(team, actions, heading)
            wishes[team] = act.desired_headings(
                setup.action, a, heading, self._scale[team], setup.levels, f"actions ({team})"
            )
        out = self._engine.step(wishes)
        live = list(self.agents)
        rewards = {
            t: per_agent(setup.reward(out.events, t), 1, setup.count(t), f"reward ({t})")[0]
            for t in self.teams
        }
        ended = bool(out.terminated[0] or out.truncated[0])
        log = self.stepper.world.log
        obs = self._observe(live)
        references = self._reference_infos(live)
        rew, term, trunc, infos = {}, {}, {}, {}
        row = None
        if ended:
            row = end_info(self._engine.results(np.zeros(1, np.int64)), 0, None)
        for agent in live:
            team, i = self._index[agent]
            rew[agent] = float(rewards[team][i])
            gone = team == "attackers" and bool(out.left[0, i])
            term[agent] = gone or bool(out.terminated[0])
            trunc[agent] = not term[agent] and bool(out.truncated[0])
            info = references[agent]
            if term[agent] or trunc[agent]:
                own = LABELS[log.outcome[0, i]] if team == "attackers" else row["outcome"]
                info["outcome"] = own
            if row is not None:
                info["episode_outcome"] = row["outcome"]
                info["episodes_row"] = dict(row["episodes_row"])
            infos[agent] = info
        self.agents = [a for a in live if not (term[a] or trunc[a])]
        if not ended:  # the attackers launched by this step enter
            entered = [a for a in self.possible_agents if a not in live and self._in_play(a)]
            obs.update(self._observe(entered))
            references = self._reference_infos(entered)
            for agent in entered:
                rew[agent], term[agent], trunc[agent] = 0.0, False, False
                infos[agent] = references[agent]
            self.agents += entered
        if self._frames is not None:
            self._frames.after(self.stepper, new_episode=False)
        return obs, rew, term, trunc, infos

    def _in_play(self, agent: str) -> bool:
        """The agent is in play now (an attacker launched and not yet out of the game)."""
        team, i = self._index[agent]
        return bool(getattr(self.stepper.state, team).active[0, i])

    def _team_actions(self, team: str, actions: dict, heading: np.ndarray) -> np.ndarray:
        """(1, count) actions of a team; agents out of play keep flying straight."""
        discrete = self.setup.action == "discrete"
        count = heading.shape[1]
        if discrete:
            out = np.full((1, count), (self.setup.levels - 1) // 2, np.int64)
        elif self.setup.action == "heading":
            out = heading.copy()
        else:
            out = np.zeros((1, count))
        for i in range(count):
            agent = f"{PREFIX[team]}_{i}"
            if agent in actions:
                a = np.asarray(actions[agent])
                if a.size != 1:
                    raise ValueError(f"actions: {agent}: expected one value (got shape {a.shape})")
                if discrete and not np.issubdtype(a.dtype, np.integer):
                    raise ValueError(f"actions: {agent}: expected an integer (got {a!r})")
                out[0, i] = a.reshape(())
        return out

    def _observe(self, agents: list[str]) -> dict:
        s, views, state = self.setup, self.stepper.views(), self.stepper.state
        rows = {
            t: team_observation(s.game, t, views, state, s.observation, s.length_km)[0]
            for t in self.teams
        }
        return {a: rows[self._index[a][0]][self._index[a][1]].copy() for a in agents}

    def _reference_infos(self, agents) -> dict[str, dict]:
        """Each agent's reference heading and action (empty for a team without a reference
        strategy), the actions computed once per team."""
        actions = {}
        for team, desired in self._engine.reference.items():
            heading = getattr(self.stepper.state, team).heading
            actions[team] = act.action_of_heading(
                self.setup.action, desired, heading, self._scale[team], self.setup.levels
            )
        infos = {}
        for agent in agents:
            team, i = self._index[agent]
            if team not in actions:
                infos[agent] = {}
                continue
            a = actions[team]
            value = a[0, i] if self.setup.action == "discrete" else a[0, i : i + 1]
            desired = self._engine.reference[team]
            infos[agent] = {"reference_heading": float(desired[0, i]), "reference_action": value}
        return infos

    def state(self) -> np.ndarray:
        """The true state (privileged, for centralised critics): every defender's, then
        every attacker's in-play flag, position / L and heading (cos, sin), float32."""
        s = self.stepper.state
        parts = []
        for team in (s.defenders, s.attackers):
            rel = (team.pos[0] - self.game.center) / self.setup.length_km
            parts.append(
                np.column_stack(
                    [team.active[0], rel, np.cos(team.heading[0]), np.sin(team.heading[0])]
                )
            )
        return np.concatenate(parts).ravel().astype(np.float32)

    def render(self):
        """As ``InterceptEnv.render``."""
        return None if self._frames is None else self._frames.render()

    def close(self) -> None:
        """Close the window of ``"human"`` rendering (if any)."""
        if self._frames is not None:
            self._frames.close()
