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
    """Print a scenario as TOML with every field.

    Each field is printed with its value, defaults filled in; an optional field left unset
    is printed as a comment (# name: not set). The output loads back as the same scenario.
    """
    from uavintercept.config.loading import load_scenario

    sys.stdout.write(load_scenario(name).to_toml())


@scenario_app.command("validate")
@user_errors
def scenario_validate(name: Annotated[str, typer.Argument(help="preset or TOML file")]) -> None:
    """Check a scenario: print ok, or one line naming the first bad field."""
    from uavintercept.cli.load import load_with_strategies

    sc = load_with_strategies(name)
    print(f"ok: {sc.name} ({name})")


@scenario_app.command("schema")
def scenario_schema(
    name: Annotated[str | None, typer.Argument(help="ignored; the schema is the same")] = None,
) -> None:
    """Print the JSON schema of scenario files (every field, its type and default)."""
    from uavintercept.config.scenario import Scenario

    sys.stdout.write(json.dumps(Scenario.model_json_schema(), indent=2) + "\n")


@scenario_app.command("list")
def scenario_list() -> None:
    """List the built-in presets."""
    from uavintercept.config.loading import preset_names

    for name in preset_names():
        print(name)
