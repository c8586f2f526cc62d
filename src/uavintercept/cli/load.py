"""Loading a command's scenario with its strategy overrides, every error naming its source."""


def scenario_source(name: str) -> str:
    """How errors name a scenario argument: the file, or ``preset NAME`` (as
    ``config.loading.scenario_source``: a path too long to look at is a file, not an error)."""
    from uavintercept.config.loading import scenario_source as source

    return source(name)


def load_with_strategies(name: str, attacker: str | None = None, defenders: str | None = None):
    """The scenario ``name`` (preset or file) with the strategy options applied.

    Each side's strategy is checked here, so that a bad name reads
    ``error: <file>: attackers.strategy: ...`` when the file gave it and
    ``error: --attacker: ...`` when the option did.

    Raises:
        ScenarioError: the scenario or a strategy is invalid; the message names its source.
    """
    from uavintercept.config.loading import load_scenario
    from uavintercept.config.scenario import ScenarioError
    from uavintercept.errors import shown
    from uavintercept.game.simulate import with_strategies
    from uavintercept.strategies import strategy_info

    sc = load_scenario(name)
    for given, option in ((attacker, "--attacker"), (defenders, "--defenders")):
        if given is not None and not given.isprintable():  # (undecodable command-line bytes)
            raise ScenarioError(f"{option}: not UTF-8 text (got {shown(given)})")
    for team, option, given, in_file in (
        ("defenders", "--defenders", defenders, sc.defenders.strategy),
        ("attackers", "--attacker", attacker, sc.attackers.strategy),
    ):
        value, source = (in_file, scenario_source(name)) if given is None else (given, option)
        try:
            strategy_info(value, team)
        except ScenarioError as err:
            message = str(err)
            if given is not None:  # the option, not the file's field, is what was wrong
                message = message.removeprefix(f"{team}.strategy: ")
            raise ScenarioError(f"{source}: {message}") from None
    try:  # (the strategies built, with their options)
        return with_strategies(sc, attacker, defenders)[0]
    except ScenarioError as err:
        raise ScenarioError(f"{scenario_source(name)}: {err}") from None
