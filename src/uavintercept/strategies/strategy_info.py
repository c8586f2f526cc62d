"""A strategy known by name (``registry``): its team, summary, factory and origin, and how
it is built for a scenario with the scenario's strategy options.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

from uavintercept.config.scenario import Scenario, ScenarioError

TEAMS = ("defenders", "attackers")


@dataclass(frozen=True)
class StrategyInfo:
    """A strategy known by name.

    Attributes:
        name: its name in scenario files and on the command line.
        team: ``"defenders"`` or ``"attackers"``.
        summary: one line on what it does.
        factory: a class with ``from_scenario`` or a callable ``(scenario, **options)``.
        origin: where it comes from: ``"built-in"``, ``"registered"`` (by a program), or
            ``"plug-in <distribution> <version>"``.
    """

    name: str
    team: str
    summary: str
    factory: Any
    origin: str

    def build(self, scenario: Scenario, options: dict | None = None):
        """The strategy for ``scenario`` (with the scenario's strategy options)."""
        options = dict(options or {})
        make = getattr(self.factory, "from_scenario", self.factory)
        try:
            strategy = make(scenario, **options)
        except ScenarioError:
            raise
        except TypeError as err:
            if options:
                raise ScenarioError(
                    f"{self.team}.strategy_options: strategy '{self.name}' does not take "
                    f"these options ({err}; got {options})"
                ) from None
            raise
        except ValueError as err:  # a strategy refusing its settings: the user's to fix
            where = "strategy_options" if options else "strategy"
            raise ScenarioError(f"{self.team}.{where}: {err}") from None
        team = getattr(strategy, "team", None)
        if team != self.team:
            raise ScenarioError(
                f"{self.team}.strategy: '{self.name}' built a strategy whose team is {team!r}, "
                f"not '{self.team}'"
            )
        return strategy
