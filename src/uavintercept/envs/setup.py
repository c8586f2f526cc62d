"""What an environment plays: the scenario, who learns, who is scripted, and the conventions.

:func:`make_setup` turns the keyword arguments every environment takes (the scenario as a
preset name, a TOML path or a ``Scenario``; the learning team(s); the opponent; the action,
observation and reward conventions) into a :class:`Setup`, checked once with messages that
name the argument, the value and what is allowed.
"""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass
from pathlib import Path
from typing import Any, ClassVar

from uavintercept.config.limits import is_int
from uavintercept.config.loading import load_scenario
from uavintercept.config.params import GameParams
from uavintercept.config.scenario import Scenario, ScenarioError
from uavintercept.envs.rewards import DefaultReward, RewardFn
from uavintercept.game.simulate import with_strategies
from uavintercept.strategies.base import StrategyBase
from uavintercept.strategies.learned.observation import length_scale_km

TEAMS = ("defenders", "attackers")
OTHER = {"defenders": "attackers", "attackers": "defenders"}
STUDY_OPPONENT = {"defenders": "vo-evasion", "attackers": "voronoi-defense"}  # the study's
ACTIONS = ("turn", "discrete", "heading")
OBSERVATIONS = ("partial", "full-debug")
DEFAULT_SCENARIO = "seed-montecarlo"


class LearnerSlot(StrategyBase):
    """The place of a team played by a learner: it has no memory and never decides (the
    environment passes that team's desired headings to ``Stepper.step``)."""

    team: ClassVar[str]

    def act(self, game, view, memory):
        """Never called: the learner's actions decide."""
        raise RuntimeError(f"the {self.team} are played by the learner's actions")


class LearnerDefenders(LearnerSlot):
    """The defenders' learner slot."""

    team: ClassVar[str] = "defenders"


class LearnerAttackers(LearnerSlot):
    """The attackers' learner slot."""

    team: ClassVar[str] = "attackers"


LEARNER = {"defenders": LearnerDefenders, "attackers": LearnerAttackers}


@dataclass(frozen=True)
class Setup:
    """An environment's fixed part.

    Attributes:
        scenario: the scenario, naming the strategies that start each team (the opponent's,
            and for a learning team its reference or the scenario's own strategy).
        game: the scenario compiled.
        learners: the team(s) played by actions, in ("defenders", "attackers") order.
        slots: team -> the strategy the ``Stepper`` holds: the scripted opponent, a learning team's
            reference strategy, or a :class:`LearnerSlot`.
        references: learning team -> its reference strategy (its headings are reported in
            ``info`` every step), for the teams that have one.
        starts: team -> the strategy whose ``initial_headings`` start that team (as
            ``simulate`` does where the scenario gives no start headings).
        action: ``"turn"``, ``"discrete"`` or ``"heading"`` (``docs/environments.md``).
        levels: number of turn levels of the discrete action.
        observation: ``"partial"`` or ``"full-debug"``.
        reward: ``reward(events, team)`` -> (B,) or (B, count) rewards.
        length_km: the observation's length scale (the region's bounding-box diagonal), km.
    """

    scenario: Scenario
    game: GameParams
    learners: tuple[str, ...]
    slots: Mapping[str, Any]
    references: Mapping[str, Any]
    starts: Mapping[str, Any]
    action: str
    levels: int
    observation: str
    reward: RewardFn
    length_km: float

    def count(self, team: str) -> int:
        """Number of agents of ``team``."""
        return self.game.team(team).count


def resolve_scenario(scenario: Scenario | str | Path, overrides: Mapping[str, Any] | None):
    """A Scenario from a preset name, a TOML path or a Scenario, with dotted-key overrides.

    Raises:
        ScenarioError: an unknown preset, a bad file, an unknown or invalid override.
    """
    if isinstance(scenario, Scenario):
        s = scenario
    elif isinstance(scenario, str | Path):
        s = load_scenario(scenario)
    else:
        raise ScenarioError(
            f"scenario: expected a preset name, a TOML path or a Scenario "
            f"(got {type(scenario).__name__})"
        )
    if overrides:
        if not isinstance(overrides, Mapping):
            raise ScenarioError(
                f"overrides: expected a mapping of dotted keys to values (got {overrides!r})"
            )
        try:
            s = s.replace(**dict(overrides))
        except (KeyError, TypeError) as err:
            raise ScenarioError(
                f"overrides: unknown scenario field in {sorted(overrides)} ({err}); see "
                "'uavintercept scenario show' for the fields"
            ) from None
    return s


def learner_teams(learners: str | tuple[str, ...] | list[str]) -> tuple[str, ...]:
    """("defenders",), ("attackers",) or both, from a team name, "both" or a sequence."""
    given = [learners] if isinstance(learners, str) else list(learners)
    if given == ["both"]:
        given = list(TEAMS)
    bad = [t for t in given if t not in TEAMS]
    if bad or not given or len(set(given)) != len(given):
        raise ValueError(
            f"team: expected 'defenders', 'attackers' (or 'both' where several teams may "
            f"learn) (got {learners!r})"
        )
    return tuple(t for t in TEAMS if t in given)


def make_setup(
    scenario: Scenario | str | Path = DEFAULT_SCENARIO,
    *,
    learners: str | tuple[str, ...] = "defenders",
    opponent: Any = None,
    overrides: Mapping[str, Any] | None = None,
    action: str = "turn",
    levels: int = 5,
    observation: str = "partial",
    reward: RewardFn | None = None,
    reference: Any = None,
) -> Setup:
    """Check an environment's arguments and build its :class:`Setup`.

    Args:
        scenario: a preset name, a TOML path or a Scenario.
        learners: the learning team(s): ``"defenders"``, ``"attackers"`` or ``"both"``.
        opponent: the scripted team's strategy (a registered name or a strategy object);
            default the study's: ``vo-evasion`` against learning defenders,
            ``voronoi-defense`` against learning attackers. Must be None when both learn.
        overrides: dotted scenario keys to change, e.g. ``{"t_max_s": 600.0}``.
        action: ``"turn"`` (Box [-1, 1] per agent, scaled to the turn limit), ``"discrete"``
            (``levels`` turns from -1 to 1) or ``"heading"`` (the desired heading, rad).
        levels: number of discrete turn levels (>= 2).
        observation: ``"partial"`` (what the team knows) or ``"full-debug"`` (the true
            opponents, for debugging only).
        reward: ``reward(events, team)`` (see ``envs.rewards``); default
            :class:`~uavintercept.envs.rewards.DefaultReward`.
        reference: a learning team's reference strategy (a name or an object; with both
            teams learning, a mapping team -> strategy): its desired headings and the
            matching actions are given in ``info`` every step.

    Raises:
        ScenarioError: a bad scenario, override or strategy.
        ValueError: a bad team, action, levels, observation or reward.
    """
    s = resolve_scenario(scenario, overrides)
    teams = learner_teams(learners)
    if action not in ACTIONS:
        raise ValueError(f"action: expected one of {', '.join(ACTIONS)} (got {action!r})")
    if not is_int(levels) or levels < 2:
        raise ValueError(f"levels: expected an integer >= 2 (got {levels!r})")
    if observation not in OBSERVATIONS:
        raise ValueError(
            f"observation: expected one of {', '.join(OBSERVATIONS)} (got {observation!r})"
        )
    if reward is not None and not callable(reward):
        raise ValueError(f"reward: expected a callable reward(events, team) (got {reward!r})")
    refs = _references(reference, teams)
    scripted = [t for t in TEAMS if t not in teams]
    if opponent is not None and not scripted:
        raise ValueError(f"opponent: both teams learn, there is no opponent (got {opponent!r})")
    given = dict(refs)
    for team in scripted:
        given[team] = STUDY_OPPONENT[OTHER[team]] if opponent is None else opponent
    s, strat_d, strat_a = with_strategies(
        s, attacker=given.get("attackers"), defenders=given.get("defenders")
    )
    built = {"defenders": strat_d, "attackers": strat_a}
    slots = {t: (built[t] if (t in scripted or t in refs) else LEARNER[t]()) for t in TEAMS}
    game = GameParams.from_scenario(s)
    return Setup(
        scenario=s,
        game=game,
        learners=teams,
        slots=slots,
        references={t: built[t] for t in refs},
        starts=built,
        action=action,
        levels=int(levels),
        observation=observation,
        reward=DefaultReward() if reward is None else reward,
        length_km=length_scale_km(game.region),
    )


def _references(reference: Any, teams: tuple[str, ...]) -> dict[str, Any]:
    if reference is None:
        return {}
    if isinstance(reference, Mapping):
        bad = [t for t in reference if t not in teams]
        if bad:
            raise ValueError(
                f"reference: teams {bad} do not learn here; a reference is for a learning "
                f"team ({', '.join(teams)})"
            )
        return {t: r for t, r in reference.items() if r is not None}
    if len(teams) != 1:
        raise ValueError(
            f"reference: both teams learn; give a mapping team -> strategy (got {reference!r})"
        )
    return {teams[0]: reference}
