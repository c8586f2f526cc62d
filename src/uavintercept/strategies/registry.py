"""Strategy names: the built-ins, strategies registered by a program, and installed plug-ins.

A name is resolved once, at the CLI/TOML boundary, through one table: the built-in
strategies (with those of the package's extras, ``hj-*``), then those registered in this
process (:func:`register_strategy`), then those installed packages declare under the
entry-point group ``uavintercept.strategies`` (``name = "package.module:factory"``), and last
a ``"package.module:attribute"`` reference. A name ``learned:PATH`` is a trained policy's file
(``strategies.learned``), played as a strategy of the team it was trained for.
A factory is a class with ``from_scenario(scenario, **options)``, or a callable
``factory(scenario, **options)`` returning a strategy; ``options`` come from the scenario's
``<team>.strategy_options`` table.
"""

from __future__ import annotations

import importlib
from typing import Any

from uavintercept.config.scenario import Scenario, ScenarioError
from uavintercept.strategies.plugins import (
    GROUP,
    describe_factory,
    extras,
    load_entry_point,
    plugin_entry_points,
)
from uavintercept.strategies.strategy_info import TEAMS, StrategyInfo

__all__ = [
    "GROUP",
    "LEARNED_PREFIX",
    "TEAMS",
    "StrategyInfo",
    "build_strategy",
    "known_strategies",
    "name_of",
    "register_strategy",
    "strategy_info",
]

LEARNED_PREFIX = "learned:"  # a policy file's strategy (``strategies.learned``)
_REGISTERED: dict[str, StrategyInfo] = {}


def _builtins() -> dict[str, StrategyInfo]:
    from uavintercept.strategies.baselines import DirectAttacker, PurePursuitDefenders
    from uavintercept.strategies.cell_centroid import CellCentroidAttacker
    from uavintercept.strategies.saturation import SaturationAttacker
    from uavintercept.strategies.vo_evasion import VOEvasionAttacker
    from uavintercept.strategies.voronoi_defense import (
        AreaReductionDefense,
        PiersonDefense,
        VoronoiDefense,
    )

    table = [
        ("direct", "attackers", "fly straight at the centre of the protected area", DirectAttacker),
        ("vo-evasion", "attackers", "fly at the protected area; evade threatening known "
         "defenders by velocity obstacles", VOEvasionAttacker),
        ("cell-centroid", "attackers", "Pierson's evader: to its Voronoi cell's centroid, or "
         "away from the nearest defender", CellCentroidAttacker),
        ("saturation", "attackers", "arrive together from the spread of bearings (doglegs); "
         "evade threatening known defenders by velocity obstacles", SaturationAttacker),
        ("voronoi-defense", "defenders", "search the anchored pieces, then hunter AR, guard DR, "
         "others Pierson pursuit", VoronoiDefense),
        ("pierson", "defenders", "search, then Pierson et al.'s pursuit for every defender",
         PiersonDefense),
        ("area-reduction", "defenders", "search, then area reduction (shared-edge midpoint) for "
         "every defender", AreaReductionDefense),
        ("pure-pursuit", "defenders", "loiter beyond the protected area, then fly straight at "
         "the tracked (or assigned) attacker", PurePursuitDefenders),
    ]  # fmt: skip
    return {n: StrategyInfo(n, t, s, f, "built-in") for n, t, s, f in table}


def register_strategy(
    name: str,
    factory: Any,
    *,
    team: str | None = None,
    summary: str | None = None,
    replace: bool = False,
) -> StrategyInfo:
    """Make a strategy available by name in this process (scenario files, ``simulate``).

    Args:
        name: the name (letters, digits, ``-``, ``_`` and ``.``).
        factory: a class with ``from_scenario(scenario, **options)``, or a callable
            ``factory(scenario, **options)`` returning a strategy.
        team: ``"defenders"`` or ``"attackers"`` (default: the factory's ``team``).
        summary: one line on what it does (default: the first line of its docstring).
        replace: allow replacing a name registered before (never a built-in).

    Raises:
        ValueError: a bad name or team, or a name already taken.
    """
    if not name or not all(c.isalnum() or c in "-_." for c in name):
        raise ValueError(f"strategy name {name!r}: use letters, digits, '-', '_' and '.'")
    own_team, own_summary = describe_factory(factory)
    team = team or own_team
    if team not in TEAMS:
        raise ValueError(
            f"strategy {name!r}: team must be 'defenders' or 'attackers' (got {team!r}); give "
            "team= or a 'team' attribute on the factory"
        )
    if name in _builtins() or name in extras():
        raise ValueError(f"strategy {name!r} is built in and cannot be replaced")
    if name in _REGISTERED and not replace:
        raise ValueError(f"strategy {name!r} is already registered (pass replace=True)")
    info = StrategyInfo(name, team, summary or own_summary, factory, "registered")
    _REGISTERED[name] = info
    return info


def known_strategies() -> dict[str, StrategyInfo]:
    """Every strategy known by name: built-ins, registered, installed plug-ins (loaded)."""
    table = {**_builtins(), **extras()}
    for name, (ep, origin) in plugin_entry_points().items():
        if name not in table:
            table[name] = load_entry_point(name, ep, origin)
    table.update(_REGISTERED)
    return table


def strategy_info(name: str, team: str) -> StrategyInfo:
    """The strategy named ``name`` for ``team``.

    Raises:
        ScenarioError: unknown name (listing the team's strategies), a strategy of the
            other team, or a reference that does not import.
    """
    if name.startswith(LEARNED_PREFIX):
        return _learned(name, team)
    info = _builtins().get(name) or extras().get(name) or _REGISTERED.get(name)
    if info is None:
        plugin = plugin_entry_points().get(name)
        if plugin is not None:
            info = load_entry_point(name, *plugin)
        elif ":" in name:
            info = _reference(name, team)
    if info is None:
        valid = sorted(k for k, v in known_strategies().items() if v.team == team)
        raise ScenarioError(
            f"{team}.strategy: unknown strategy '{name}' (not built in, not registered, and "
            f"no installed plug-in provides it); the {team} strategies here are " + ", ".join(valid)
        )
    if info.team != team:
        raise ScenarioError(
            f"{team}.strategy: '{name}' is a strategy for the {info.team}, not the {team}"
        )
    return info


def _learned(name: str, team: str) -> StrategyInfo:
    """``learned:PATH``: the policy file's strategy, for the team it was trained for."""
    from uavintercept.strategies.learned.strategy import learned_factory

    try:
        factory = learned_factory(name)
    except ScenarioError as err:
        raise ScenarioError(f"{team}.strategy: {err}") from None
    if factory.team != team:
        raise ScenarioError(
            f"{team}.strategy: '{name}' is a policy trained for the {factory.team}, not the {team}"
        )
    return StrategyInfo(name, team, "a trained policy (policy file)", factory, "policy file")


def _reference(name: str, team: str) -> StrategyInfo:
    module, _, attr = name.partition(":")
    if module == "__main__":
        raise ScenarioError(
            f"{team}.strategy: '{name}' was defined in a script, not an importable module: "
            "register it (register_strategy) or install it as a plug-in"
        )
    try:
        factory = getattr(importlib.import_module(module), attr)
    except (ImportError, AttributeError) as err:
        raise ScenarioError(f"{team}.strategy: '{name}' does not import ({err})") from None
    own_team, summary = describe_factory(factory)
    return StrategyInfo(name, own_team or team, summary, factory, "module reference")


def build_strategy(name: str, team: str, scenario: Scenario, options: dict | None = None):
    """The strategy named ``name`` for ``team``, built for ``scenario``.

    Raises:
        ScenarioError: see :func:`strategy_info`; or options the strategy does not take.
    """
    return strategy_info(name, team).build(scenario, options)


def name_of(strategy: Any) -> str:
    """The name a strategy object is known by (for the ``scenario.toml`` a run writes): its
    registered or plug-in name, else a ``"module:Class"`` reference."""
    from uavintercept.strategies.learned.strategy import LearnedStrategy

    if isinstance(strategy, LearnedStrategy):
        return strategy.name
    cls = type(strategy)
    own = (*_builtins().values(), *extras().values(), *_REGISTERED.values())
    for info in own:  # (first without the plug-ins' entry points: a scan of every package)
        if info.factory is cls:
            return info.name
    for info in known_strategies().values():
        if info.factory is cls:
            return info.name
    return f"{cls.__module__}:{cls.__qualname__}"
