"""The one explicit name -> strategy registry, used at the CLI/TOML boundary only."""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

from uavintercept.scenario import Scenario, ScenarioError
from uavintercept.strategies.baselines import DirectAttacker, PurePursuitDefenders


@dataclass(frozen=True)
class StrategyInfo:
    """A registered strategy: its team, a one-line summary and its class."""

    team: str
    summary: str
    cls: Any


REGISTRY: dict[str, StrategyInfo] = {
    "direct": StrategyInfo(
        "attackers", "fly straight at the centre of the protected area", DirectAttacker
    ),
    "pure-pursuit": StrategyInfo(
        "defenders",
        "loiter beyond the protected area, then fly straight at the tracked attacker",
        PurePursuitDefenders,
    ),
}


def build_strategy(name: str, team: str, scenario: Scenario) -> Any:
    """The strategy registered as ``name`` for ``team``, configured from ``scenario``.

    Raises:
        ScenarioError: unknown name, or a strategy of the other team.
    """
    info = REGISTRY.get(name)
    valid = sorted(k for k, v in REGISTRY.items() if v.team == team)
    if info is None:
        raise ScenarioError(
            f"{team}.strategy: unknown strategy '{name}'; the {team} strategies are "
            + ", ".join(valid)
        )
    if info.team != team:
        raise ScenarioError(
            f"{team}.strategy: '{name}' is a strategy for the {info.team}; the {team} "
            f"strategies are " + ", ".join(valid)
        )
    return info.cls.from_scenario(scenario)
