"""The one explicit name -> strategy registry, used at the CLI/TOML boundary only."""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

from uavintercept.config.scenario import Scenario, ScenarioError
from uavintercept.hj.finisher import HJVoronoiDefense
from uavintercept.hj.strategies import HJEvasion, HJPursuit
from uavintercept.strategies.baselines import DirectAttacker, PurePursuitDefenders
from uavintercept.strategies.cell_centroid import CellCentroidAttacker
from uavintercept.strategies.vo_evasion import VOEvasionAttacker
from uavintercept.strategies.voronoi_defense import (
    AreaReductionDefense,
    PiersonDefense,
    VoronoiDefense,
)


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
    "vo-evasion": StrategyInfo(
        "attackers",
        "fly at the protected area; evade threatening known defenders by velocity obstacles",
        VOEvasionAttacker,
    ),
    "cell-centroid": StrategyInfo(
        "attackers",
        "Pierson's evader: to its Voronoi cell's centroid, or away from the nearest defender",
        CellCentroidAttacker,
    ),
    "voronoi-defense": StrategyInfo(
        "defenders",
        "search the anchored pieces, then hunter AR, guard DR, others Pierson pursuit",
        VoronoiDefense,
    ),
    "pierson": StrategyInfo(
        "defenders", "search, then Pierson et al.'s pursuit for every defender", PiersonDefense
    ),
    "area-reduction": StrategyInfo(
        "defenders",
        "search, then area reduction (shared-edge midpoint) for every defender",
        AreaReductionDefense,
    ),
    "pure-pursuit": StrategyInfo(
        "defenders",
        "loiter beyond the protected area, then fly straight at the tracked attacker",
        PurePursuitDefenders,
    ),
    "hj-pursuit": StrategyInfo(
        "defenders",
        "search, then each defender plays the optimal 1v1 pursuit of a solved HJ game (extra hj)",
        HJPursuit,
    ),
    "hj-voronoi": StrategyInfo(
        "defenders",
        "voronoi-defense; a defender holding the attacker in its HJ capture set finishes it",
        HJVoronoiDefense,
    ),
    "hj-evasion": StrategyInfo(
        "attackers",
        "fly at the protected area; evade optimally near a known defender's HJ capture set",
        HJEvasion,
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
