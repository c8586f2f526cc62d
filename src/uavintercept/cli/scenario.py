"""``uavintercept scenario ...``: inspect, validate and describe scenario files."""

import json
import sys
from typing import Annotated

import typer

from uavintercept.cli import app, light_app
from uavintercept.cli.errors import user_errors

scenario_app = light_app(help="Inspect, validate and describe scenarios.")
app.add_typer(scenario_app, name="scenario")


@scenario_app.command("show")
@user_errors
def scenario_show(name: Annotated[str, typer.Argument(help="preset name or TOML file")]) -> None:
    """Print a scenario as TOML, every default filled in."""
    from uavintercept.config.scenario import load_scenario

    sys.stdout.write(load_scenario(name).to_toml())


@scenario_app.command("validate")
@user_errors
def scenario_validate(name: Annotated[str, typer.Argument(help="preset or TOML file")]) -> None:
    """Check a scenario; print 'ok' or the first problem."""
    from uavintercept.config.scenario import load_scenario
    from uavintercept.strategies import build_strategy

    sc = load_scenario(name)
    build_strategy(sc.defenders.strategy, "defenders", sc)
    build_strategy(sc.attackers.strategy, "attackers", sc)
    print(f"ok: {sc.name} ({name})")


@scenario_app.command("schema")
def scenario_schema(
    name: Annotated[str | None, typer.Argument(help="ignored; the schema is the same")] = None,
) -> None:
    """Print the JSON schema of scenario files."""
    from uavintercept.config.scenario import Scenario

    sys.stdout.write(json.dumps(Scenario.model_json_schema(), indent=2) + "\n")


@scenario_app.command("list")
def scenario_list() -> None:
    """List the built-in presets."""
    from uavintercept.config.scenario import preset_names

    for name in preset_names():
        print(name)
