"""Loading a command's scenario with its strategy overrides, every error naming its source."""

from pathlib import Path


def scenario_source(name: str) -> str:
    """How errors name a scenario argument: the file, or ``preset NAME``."""
    path = Path(name)
    return str(path) if path.suffix == ".toml" or path.exists() else f"preset {name}"


def load_with_strategies(name: str, attacker: str | None = None, defenders: str | None = None):
    """The scenario ``name`` (preset or file) with the strategy options applied.

    Each strategy is checked here, so a bad name reads ``error: <file>: attackers.strategy:
    ...`` for one in the file and ``error: --attacker: ...`` for the option's.

    Raises:
        ScenarioError: the scenario or a strategy is invalid; the message names its source.
    """
    from uavintercept.config.scenario import ScenarioError, load_scenario
    from uavintercept.game.simulate import with_strategies
    from uavintercept.strategies import build_strategy

    sc = load_scenario(name)
    checks = [
        (sc.defenders.strategy, "defenders", scenario_source(name)),
        (sc.attackers.strategy, "attackers", scenario_source(name)),
    ]
    for value, team, option in ((defenders, "defenders", "--defenders"),
                                (attacker, "attackers", "--attacker")):  # fmt: skip
        if value is not None:
            checks[0 if team == "defenders" else 1] = (value, team, option)
    for value, team, source in checks:
        try:
            build_strategy(value, team, sc)
        except ScenarioError as err:
            message = str(err)
            if source.startswith("--"):
                message = message.removeprefix(f"{team}.strategy: ")
            raise ScenarioError(f"{source}: {message}") from None
    return with_strategies(sc, attacker, defenders)
