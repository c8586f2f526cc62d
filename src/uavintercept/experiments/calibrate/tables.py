"""The calibration file's targets and parameters (``model``): a figure of
``distance.STATISTICS`` to match with the study's value, and a scenario key or
``space.DERIVED`` name to search over a range, a log range or a list of choices.
"""

from __future__ import annotations

from typing import Annotated, Literal

from pydantic import BaseModel, ConfigDict, Field, field_validator, model_validator

from uavintercept.experiments.calibrate.distance import PROPORTIONS, STATISTICS
from uavintercept.experiments.stats import STUDY

Scalar = bool | int | float | str
Choice = Scalar | dict[str, object]


class TableModel(BaseModel):
    """A table of the calibration file: immutable, unknown keys rejected."""

    model_config = ConfigDict(frozen=True, extra="forbid")


class Target(TableModel):
    """One figure to match: a statistic and the study's value (SPEC 6(d))."""

    statistic: str = Field(description="a name of distance.STATISTICS, e.g. 'paired.max'")
    study: float | str = Field(description="the study's value, or a key of stats.STUDY")
    gap: Literal["relative", "log", "absolute", "z"] = "relative"
    scale: Annotated[float, Field(gt=0)] | None = None
    se: Annotated[float, Field(gt=0)] | None = Field(
        None, description="z gap: the standard error's floor (the only one off proportions)"
    )
    range: tuple[float, float] | None = Field(
        None, description="the study's precision: met inside it; a z gap's floor its width / 4"
    )
    weight: Annotated[float, Field(gt=0)] = 1.0
    near: Annotated[float, Field(gt=0)] = 0.25  # a gap this small counts as reproduced
    label: str | None = None

    @field_validator("statistic")
    @classmethod
    def _known_statistic(cls, v: str) -> str:
        if v not in STATISTICS:
            raise ValueError(f"unknown statistic '{v}'; choose from {', '.join(STATISTICS)}")
        return v

    @field_validator("study")
    @classmethod
    def _known_study_key(cls, v: float | str) -> float | str:
        if isinstance(v, str) and v not in STUDY:
            raise ValueError(f"'{v}' is not a key of the study's figures ({', '.join(STUDY)})")
        return v

    @property
    def value(self) -> float:
        """The study's value as a number."""
        return float(STUDY[self.study]) if isinstance(self.study, str) else float(self.study)

    @property
    def name(self) -> str:
        """The label, or the statistic's name."""
        return self.label or self.statistic

    @property
    def se_floor(self) -> float:
        """The smallest standard error of a ``z`` gap: ``se``, else a quarter of ``range``."""
        if self.se is not None:
            return float(self.se)
        if self.range is not None:
            return (self.range[1] - self.range[0]) / 4.0
        return 0.0

    @model_validator(mode="after")
    def _gap_needs(self) -> Target:
        if self.gap in ("relative", "log") and not self.value > 0:
            raise ValueError(f"gap = '{self.gap}' needs a positive study value (got {self.value})")
        if self.range is not None:
            lo, hi = self.range
            if not lo < hi:
                raise ValueError(f"range = {[lo, hi]} must be [low, high] with low < high")
            if not lo <= self.value <= hi:
                raise ValueError(f"range = {[lo, hi]} must hold the study's value {self.value:.6g}")
        if self.gap == "z" and not self.se_floor > 0:
            binomial = self.statistic in PROPORTIONS and 0 < self.value < 1
            if not binomial:
                what = (
                    f"a proportion at the study's value {self.value:g}"
                    if self.statistic in PROPORTIONS
                    else "not a proportion"
                )
                raise ValueError(
                    f"gap = 'z' for '{self.statistic}' ({what}) needs a standard error: "
                    "give se = <positive number> or range = [low, high]"
                )
        if self.se is not None and self.gap != "z":
            raise ValueError(f"se applies to gap = 'z' only (this target's gap is '{self.gap}')")
        return self


class Param(TableModel):
    """One searched parameter: scenario key(s) or a derived name, and its range or choices."""

    key: str | list[str] | None = Field(None, description="dotted scenario key(s), one value")
    derived: str | None = Field(None, description="a name of space.DERIVED")
    range: tuple[float, float] | None = None
    log: bool = False
    integer: bool = False
    choices: list[Choice] | None = Field(None, description='values; "none" means absent')
    labels: list[str] | None = None
    name: str | None = None

    @model_validator(mode="after")
    def _one_of_each(self) -> Param:
        from uavintercept.experiments.calibrate.space import DERIVED

        tables = any(isinstance(c, dict) for c in self.choices or [])
        if tables and (self.key is not None or self.derived is not None):
            raise ValueError("choices that are tables of changes take no key and no derived")
        if not tables and (self.key is None) == (self.derived is None):
            raise ValueError("give exactly one of key (scenario key or keys) and derived")
        if self.derived is not None and self.derived not in DERIVED:
            raise ValueError(f"derived: unknown '{self.derived}'; choose from {', '.join(DERIVED)}")
        if (self.range is None) == (self.choices is None):
            raise ValueError(f"{self.label}: give exactly one of range and choices")
        if self.range is not None:
            lo, hi = self.range
            if not lo < hi:
                raise ValueError(f"{self.label}: range must be [low, high] with low < high")
            if self.log and not lo > 0:
                raise ValueError(f"{self.label}: a log range needs low > 0 (got {lo})")
        elif self.log or self.integer:
            raise ValueError(f"{self.label}: log and integer apply to ranges, not choices")
        if self.choices is not None:
            if len(self.choices) < 2:
                raise ValueError(f"{self.label}: give at least two choices")
            if self.labels is not None and len(self.labels) != len(self.choices):
                raise ValueError(f"{self.label}: {len(self.labels)} labels for {len(self.choices)}")
        return self

    @property
    def label(self) -> str:
        """The name Optuna and the report use."""
        if self.name:
            return self.name
        if self.derived:
            return self.derived
        return self.key if isinstance(self.key, str) else "+".join(self.key or ["changes"])

    @property
    def keys(self) -> list[str]:
        """The scenario keys this parameter sets (empty for derived ones)."""
        return [] if self.key is None else [self.key] if isinstance(self.key, str) else self.key
