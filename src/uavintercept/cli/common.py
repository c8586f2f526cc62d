"""What several commands share: a scenario loaded with its strategy options, and checked."""

from __future__ import annotations


def load_checked(name: str, attacker: str | None = None, defenders: str | None = None):
    """The scenario ``name`` (a preset or a file) with the ``--attacker`` / ``--defenders``
    overrides, its strategies built once to check them (``game.simulate.with_strategies``).

    Raises:
        ScenarioError: one line naming the file (or the option) and the field: an override
            is named by its option (``--attacker: unknown strategy ...``), a strategy of the
            file by the file (``my.toml: defenders.strategy: ...``).
    """
    from uavintercept.config.scenario import ScenarioError, load_scenario, scenario_source
    from uavintercept.errors import shown
    from uavintercept.game.simulate import with_strategies
    from uavintercept.strategies import strategy_info

    sc = load_scenario(name)
    overrides = (("--attacker", attacker, "attackers"), ("--defenders", defenders, "defenders"))
    for option, value, team in overrides:
        if value is not None:
            if not value.isprintable() or value != value.encode("utf-8", "replace").decode():
                raise ScenarioError(f"{option}: not UTF-8 text (got {shown(value)})")
            try:
                strategy_info(value, team)
            except ScenarioError as err:
                raise ScenarioError(f"{option}: {err}".replace(f"{team}.strategy: ", "")) from None
    try:
        sc, _, _ = with_strategies(sc, attacker, defenders)
    except ScenarioError as err:
        raise ScenarioError(f"{scenario_source(name)}: {err}") from None
    return sc
