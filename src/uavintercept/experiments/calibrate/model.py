"""The calibration file: targets, search space and budget (TOML, validated like scenarios).

A file names the base scenarios (the paired experiment's and the Fig. 8 case's), scenario
changes fixed for every trial, the targets (a statistic of ``distance.STATISTICS`` with the
study's value) and the parameters to search (scenario keys or ``space.DERIVED`` names, each a
range, a log range or a list of choices). ``load_calibration`` checks every field and every
parameter's end points against the base scenarios, so a file that loads is one whose search
can run; a mistake is one line naming the field, the value and what is allowed.
"""

from __future__ import annotations

import json
import warnings
from pathlib import Path
from typing import Annotated

from pydantic import Field, ValidationError, field_validator, model_validator

from uavintercept.config import limits
from uavintercept.config.describe import describe_error, other_kind
from uavintercept.config.loading import load_scenario
from uavintercept.config.reading import parse_toml, plain_config, read_config_text
from uavintercept.config.scenario import Scenario, ScenarioError
from uavintercept.experiments.calibrate.tables import Param, TableModel, Target

PositiveInt = Annotated[int, Field(ge=1)]
Trials = Annotated[int, Field(ge=1, le=limits.MAX_TRIALS)]
Pairs = Annotated[int, Field(ge=1, le=limits.MAX_EPISODES)]
Final = Annotated[int, Field(ge=1, le=limits.MAX_FINAL)]
Seed = Annotated[int, Field(ge=0, lt=limits.SEED_BOUND)]
__all__ = ["Budget", "CalibrationError", "CalibrationFile", "Param", "Target", "load_calibration"]
NEEDS = (
    'a calibration file needs name = "...", at least one [[target]] and one [[param]] '
    "table (see examples/calibrate-study.toml, or `uavintercept calibrate --schema`)"
)
SCHEMA = "uavintercept calibrate --schema"


class CalibrationError(ScenarioError):
    """A calibration file or directory that cannot be used; one readable line."""


class Budget(TableModel):
    """How many episodes each stage spends (SPEC 6(c) pairs)."""

    trials: Trials = 300
    rungs: Annotated[list[Pairs], Field(max_length=limits.MAX_RUNGS)] = [66, 330]
    reduction_factor: Annotated[int, Field(ge=2, le=1000)] = 3
    startup_trials: Annotated[int, Field(ge=0, le=limits.MAX_TRIALS)] = 20
    final_top: Final = 5
    final_pairs: Pairs = 330
    final_seeds: Annotated[list[Seed], Field(max_length=limits.MAX_FINAL)] = [2023, 2024, 2025]
    sensitivity: bool = True
    sensitivity_step: Annotated[float, Field(gt=0, lt=1)] = 0.1

    @field_validator("rungs")
    @classmethod
    def _increasing(cls, v: list[int]) -> list[int]:
        if not v or any(b <= a for a, b in zip(v, v[1:], strict=False)):
            raise ValueError(f"must be a non-empty, strictly increasing list of pairs (got {v})")
        return v

    @field_validator("final_seeds")
    @classmethod
    def _some_seeds(cls, v: list[int]) -> list[int]:
        if not v or len(set(v)) != len(v):
            raise ValueError(f"must be a non-empty list of distinct seeds (got {v})")
        return v


class CalibrationFile(TableModel):
    """The whole file."""

    name: Annotated[str, Field(pattern=r"^[A-Za-z0-9_.-]+$")]
    scenario: str = "seed-montecarlo"
    fig8: str = "seed-fig8"
    sampler_seed: Seed = 0
    fixed: dict[str, object] = {}
    budget: Budget = Budget()
    target: Annotated[list[Target], Field(min_length=1, max_length=limits.MAX_PARAMS)]
    check: Annotated[list[Target], Field(max_length=limits.MAX_PARAMS)] = Field(
        [], description="figures counted in the report, not searched"
    )
    param: Annotated[list[Param], Field(min_length=1, max_length=limits.MAX_PARAMS)]

    @model_validator(mode="after")
    def _distinct_names(self) -> CalibrationFile:
        for what, names in (
            ("param", [p.label for p in self.param]),
            ("target and check", [t.name for t in [*self.target, *self.check]]),
        ):
            dup = sorted({n for n in names if names.count(n) > 1})
            if dup:
                raise ValueError(f"{what}: the names {dup} appear twice; give each its own")
        return self

    def search_identity(self) -> str:
        """What defines the study's trials (a JSON text): a file that differs only in its
        checks, ``budget.trials`` or the final stage's settings continues the same study."""
        import json

        keep = ("rungs", "reduction_factor", "startup_trials")
        data = self.model_dump(mode="json", exclude={"check", "budget"})
        data["budget"] = {k: v for k, v in self.budget.model_dump().items() if k in keep}
        return json.dumps(data, sort_keys=True)


def schema() -> dict:
    """JSON schema of calibration files."""
    return CalibrationFile.model_json_schema()


def load_calibration(path: Path) -> tuple[CalibrationFile, Scenario, Scenario]:
    """Read and check a calibration file.

    Returns:
        The file model and the two base scenarios (paired experiment, Fig. 8) with the
        ``fixed`` changes applied.

    Raises:
        CalibrationError: one line naming the file, the field, the value and what is allowed.
    """
    from uavintercept.experiments.calibrate.space import apply_changes, endpoints, param_changes

    path = Path(path)
    try:  # (as a scenario file: config.reading's checks, then strict types in JSON mode)
        plain = plain_config(
            parse_toml(read_config_text(path, "calibration file"), str(path)), str(path)
        )
    except ScenarioError as err:
        raise CalibrationError(str(err)) from None
    kind = other_kind(plain, "calibration file")
    if kind is not None:
        raise CalibrationError(f"{path}: {kind}; {NEEDS}")
    try:
        cal = CalibrationFile.model_validate_json(json.dumps(plain))
    except ValidationError as err:
        text = describe_error(err, plain, SCHEMA)
        need = (
            f"; {NEEDS}"
            if err.errors()[0]["type"] == "missing" and len(err.errors()[0]["loc"]) == 1
            else ""
        )
        raise CalibrationError(f"{path}: {text}{need}") from None
    bases = []
    for field in ("scenario", "fig8"):
        ref = getattr(cal, field)
        where = path.parent / ref if ref.endswith(".toml") else ref
        try:
            base = load_scenario(where)
        except ScenarioError as err:
            raise CalibrationError(f"{path}: {field}: {err}") from None
        bases.append(apply_changes(base, dict(cal.fixed), f"{path}: fixed"))
    notes = set()
    for k, p in enumerate(cal.param):
        for value in endpoints(p):
            for base in bases:
                where = f"{path}: param[{k}] ({p.label} = {value!r})"
                with warnings.catch_warnings(record=True) as seen:
                    warnings.simplefilter("always")
                    apply_changes(base, param_changes(p, value, base), where)
                notes |= {f"{path}: param[{k}] ({p.label}) reaches: {w.message}" for w in seen}
    for note in sorted(notes):  # once each, not once per base scenario and end point
        warnings.warn(note, UserWarning, stacklevel=2)
    return cal, bases[0], bases[1]
