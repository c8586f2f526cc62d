"""A benchmark suite: a fixed, versioned list of interception tasks (``suites/<name>.toml``).

Each task is a scenario (a preset, with changes), the strategy each side's entries play
against (``attackers`` faces the defender entries, ``defenders`` the attacker entries: the
attackers' suite mirrors the defenders'), the episodes and the seed. The file is validated
like a scenario: unknown keys refused, the first problem one line naming the field.
"""

from __future__ import annotations

import json
import warnings
from dataclasses import dataclass
from importlib import resources
from typing import Annotated, Any

from pydantic import Field, ValidationError, model_validator

from uavintercept.config.base import Frozen
from uavintercept.config.describe import describe_error
from uavintercept.config.loading import load_scenario
from uavintercept.config.reading import flatten, parse_toml, plain_config
from uavintercept.config.scenario import Scenario, ScenarioError

SUITES_PACKAGE = "uavintercept.experiments.leaderboard.suites"
STANDARD = "standard-v2"  # the current standard suite (standard-v1: the same less SPEC 12)
SIDES = ("defenders", "attackers")
OTHER = {"defenders": "attackers", "attackers": "defenders"}
Count = Annotated[int, Field(ge=1, le=1_000_000)]


class SuiteError(ScenarioError):
    """A suite, task or entry that cannot be played; the message names it."""


class TaskSpec(Frozen):
    """One task of a suite file."""

    name: str = Field(min_length=1, pattern=r"^[a-z0-9][a-z0-9-]*$")
    summary: str = Field(min_length=1)
    scenario: str = Field(min_length=1, description="a preset name")
    set: dict[str, Any] = Field(default_factory=dict, description="dotted scenario changes")
    attackers: str = Field(min_length=1, description="the strategy defender entries face")
    defenders: str = Field(min_length=1, description="the strategy attacker entries face")
    episodes: Count
    block: Count | None = Field(None, description="episodes per Dask task (default all)")
    seed: Annotated[int, Field(ge=0, lt=2**63)]


class SuiteHead(Frozen):
    """The ``[suite]`` table."""

    name: str = Field(min_length=1)
    version: Count
    defenders: list[str] = Field(min_length=1, description="the default defender entries")
    attackers: list[str] = Field(min_length=1, description="the default attacker entries")
    left_out: list[str] = Field(default_factory=list, description="tasks not (yet) in it, why")


class SuiteFile(Frozen):
    """A suite file: the ``[suite]`` table and its ``[[task]]`` list."""

    suite: SuiteHead
    task: list[TaskSpec] = Field(min_length=1)

    @model_validator(mode="after")
    def _unique(self) -> SuiteFile:
        names = [t.name for t in self.task]
        twice = sorted({n for n in names if names.count(n) > 1})
        if twice:
            raise ValueError(f"task {twice[0]!r} is given twice")
        return self


@dataclass(frozen=True)
class Task:
    """A task ready to play: its spec and its scenario (the changes applied)."""

    spec: TaskSpec
    scenario: Scenario

    @property
    def name(self) -> str:
        """The task's name."""
        return self.spec.name

    def scenario_for(self, side: str, entry: str) -> Scenario:
        """The task's scenario with ``entry`` playing ``side`` against the task's opponent."""
        opponent = getattr(self.spec, OTHER[side])
        return self.scenario.replace(
            **{f"{side}.strategy": entry, f"{OTHER[side]}.strategy": opponent}
        )


@dataclass(frozen=True)
class Suite:
    """A loaded suite: its head, its tasks and the file's text (kept with the results)."""

    head: SuiteHead
    tasks: tuple[Task, ...]
    text: str

    @property
    def name(self) -> str:
        """``standard-v2``, say."""
        return self.head.name

    def select(self, names: list[str] | None) -> tuple[Task, ...]:
        """The tasks named (all for None), in the suite's order.

        Raises:
            SuiteError: a name that is no task of the suite.
        """
        if names is None:
            return self.tasks
        known = [t.name for t in self.tasks]
        for n in names:
            if n not in known:
                raise SuiteError(
                    f"--tasks: unknown task {n!r} of {self.name}; its tasks are " + ", ".join(known)
                )
        return tuple(t for t in self.tasks if t.name in names)


def suite_names() -> list[str]:
    """The suites shipped with the package."""
    files = resources.files(SUITES_PACKAGE).iterdir()
    return sorted(f.name.removesuffix(".toml") for f in files if f.name.endswith(".toml"))


def load_suite(name: str) -> Suite:
    """The suite ``name`` (shipped with the package), every task's scenario validated.

    Raises:
        SuiteError: an unknown suite, or a suite file or task that does not validate.
    """
    if name not in suite_names():
        raise SuiteError(
            f"--suite: unknown suite {name!r}; the suites are " + ", ".join(suite_names())
        )
    text = resources.files(SUITES_PACKAGE).joinpath(f"{name}.toml").read_text(encoding="utf-8")
    return parse_suite(text, f"suite {name}")


def parse_suite(text: str, source: str) -> Suite:
    """Parse and validate a suite file's text.

    Raises:
        SuiteError: one line naming the field (or the task) and the value.
    """
    try:
        plain = plain_config(parse_toml(text, source), source)
        model = SuiteFile.model_validate_json(json.dumps(plain))
    except ScenarioError as err:
        raise SuiteError(str(err)) from None
    except ValidationError as err:
        raise SuiteError(f"{source}: {describe_error(err, plain)}") from None
    tasks = []
    for spec in model.task:
        try:
            with warnings.catch_warnings():
                warnings.simplefilter("ignore", UserWarning)  # (e.g. a faster attacker)
                sc = load_scenario(spec.scenario).replace(**flatten(spec.set))
        except ScenarioError as err:
            raise SuiteError(f"{source}: task {spec.name}: {err}") from None
        tasks.append(Task(spec, sc))
    return Suite(model.suite, tuple(tasks), text)
