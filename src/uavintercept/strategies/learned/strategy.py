"""``learned:PATH``: a trained policy file played as a strategy.

The strategy computes each agent's observation from its team's view exactly as the
environments do (``strategies.learned.observation``: the same function), asks the policy for
its turn actions, and maps them to desired headings as ``InterceptEnv.step`` does
(``strategies.learned.actions.desired_headings``), so ``simulate`` with ``learned:PATH``
plays the headings that stepping ``InterceptEnv`` with the same policy plays
(``tests/test_learned.py``). It has no Numba kernel: the game plays it on the Python loop
(``game.loop``), the other team's kernel run over the batch.

A name ``learned:PATH`` is a path as given (relative paths from the current directory).
"""

from __future__ import annotations

import warnings
from dataclasses import dataclass
from typing import Any, ClassVar

import numpy as np

from uavintercept.config.params import GameParams
from uavintercept.config.scenario import Scenario, ScenarioError
from uavintercept.state import GameState
from uavintercept.strategies.base import StrategyBase
from uavintercept.strategies.learned.actions import desired_headings, turn_scale
from uavintercept.strategies.learned.observation import length_scale_km, view_observation
from uavintercept.strategies.learned.policy import Policy, load_policy

PREFIX = "learned:"
OTHER = {"defenders": "attackers", "attackers": "defenders"}


@dataclass(frozen=True, eq=False)
class LearnedStrategy(StrategyBase):
    """A policy file's policy, acting from the team's view (see the module notes).

    Attributes:
        name: ``learned:PATH`` as given.
        policy: the policy read from the file.
        start: the strategy whose ``initial_headings`` start the team (the one that started
            it in training), or None.
    """

    team: ClassVar[str]
    name: str
    policy: Policy
    start: Any = None

    def initial_headings(self, game: GameParams, start: GameState) -> np.ndarray:
        """The start headings of training: those of the policy's ``start_strategy`` where it
        chooses any, else the headings the game drew."""
        chooser = getattr(self.start, "initial_headings", None)
        if chooser is None:
            return getattr(start, self.team).heading
        return chooser(game, start)

    def act(self, game: GameParams, view, memory):
        """Desired headings (B, count) rad: the policy's turns from the view's observation."""
        obs = view_observation(game, self.team, view, length_scale_km(game.region))
        turns = self.policy.turns(obs)
        scale = turn_scale(game.team(self.team).turn_step)
        return desired_headings("turn", turns, view.own.heading, scale, 2, self.name), memory


class LearnedDefenders(LearnedStrategy):
    """A learned policy for the defenders (``learned:PATH``)."""

    team: ClassVar[str] = "defenders"


class LearnedAttackers(LearnedStrategy):
    """A learned policy for the attackers (``learned:PATH``)."""

    team: ClassVar[str] = "attackers"


CLASSES = {"defenders": LearnedDefenders, "attackers": LearnedAttackers}


@dataclass(frozen=True, eq=False)
class LearnedFactory:
    """Builds the strategy of one policy file for a scenario (the registry's factory)."""

    name: str
    policy: Policy

    @property
    def team(self) -> str:
        """The policy's team."""
        return self.policy.team

    def __call__(self, scenario: Scenario, **options) -> LearnedStrategy:
        """The strategy for ``scenario``.

        Raises:
            ScenarioError: options given (a policy takes none), or a scenario whose
                observation layout is not the policy's (another number of agents).
        """
        team, p = self.team, self.policy
        if options:
            raise ScenarioError(
                f"{team}.strategy_options: '{self.name}' takes no options (got {options})"
            )
        own, other = getattr(scenario, team).count, getattr(scenario, OTHER[team]).count
        if (own, other) != (p.own_count, p.opponent_count):
            raise ScenarioError(
                f"{team}.strategy: '{self.name}' was trained for {p.own_count} {team} against "
                f"{p.opponent_count} {OTHER[team]} (an observation of {p.features} features "
                f"per agent); this scenario has {own} against {other}: another observation "
                "layout"
            )
        start = None
        if p.start_strategy is not None:
            from uavintercept.strategies.registry import build_strategy

            with warnings.catch_warnings():
                warnings.simplefilter("ignore")
                start = build_strategy(p.start_strategy, team, scenario)
        return CLASSES[team](name=self.name, policy=p, start=start)


def learned_factory(name: str) -> LearnedFactory:
    """The factory of ``learned:PATH``.

    Raises:
        ScenarioError: the file is missing or not a policy file (naming it).
    """
    path = name[len(PREFIX) :]
    if not path:
        raise ScenarioError(f"'{name}': give the policy file's path after 'learned:'")
    try:
        policy = load_policy(path)
    except ScenarioError as err:
        raise ScenarioError(f"'{name}': {err}") from None
    return LearnedFactory(name, policy)
