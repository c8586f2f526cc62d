"""The sweep file (TOML): a base scenario, episodes per cell, and the axes or samples.

Validated like scenarios (``config.scenario``): frozen models, unknown keys rejected, the first
problem reported on one line naming the field. ``SweepFile.model_json_schema()`` is the
file's JSON schema (``uavintercept sweep-schema``). Example::

    [sweep]
    scenario = "seed-montecarlo"   # a preset name, or a path relative to this file
    episodes = 330                 # per cell (and per arm of a paired design)
    seed = 7
    paired = "evasion"             # optional: each cell in both arms, common random numbers

    [[sweep.axis]]
    key = "defenders.max_turn_rate_deg_s"
    values = [2.5, 5, 10, 20, 40]

    [[sweep.axis]]
    key = "capture_radius_km"
    linspace = [0.5, 4.0, 8]
"""

from __future__ import annotations

import json
import math
from pathlib import Path
from typing import Annotated, Any, Literal

import numpy as np
from pydantic import Field, ValidationError, field_validator, model_validator

from uavintercept.config.base import Finite, Frozen
from uavintercept.config.describe import describe_error, other_kind
from uavintercept.config.limits import MAX_CELL_EPISODES
from uavintercept.config.reading import parse_toml, plain_config, read_config_text
from uavintercept.config.scenario import ScenarioError

Count = Annotated[int, Field(ge=1, le=MAX_CELL_EPISODES)]

# keys that are not scenario fields: the attackers' start, for outcome maps (docs/sweeps.md)
START_XY = ("attacker_start.x_km", "attacker_start.y_km")
START_POLAR = ("attacker_start.bearing_deg", "attacker_start.distance_km")
START_KEYS = START_XY + START_POLAR


class SweepError(ScenarioError):
    """A sweep file that cannot be run; the message names the field (or the cell) and value."""


class GridAxis(Frozen):
    """One axis of the grid: a scenario key and its values (exactly one of three forms).

    Axes that share a ``zip`` label advance together (they need as many values); the grid is
    the product over the other axes and the zipped groups, the first axis varying slowest.
    """

    key: str = Field(min_length=1, description="a dotted scenario key, or attacker_start.*")
    values: list[Any] | None = Field(None, min_length=1, description="the values, as given")
    linspace: tuple[Finite, Finite, Count] | None = Field(
        None, description="[first, last, n]: n values evenly spaced (numpy.linspace)"
    )
    logspace: tuple[Finite, Finite, Count] | None = Field(
        None,
        description="[first, last, n]: n values from first to last, evenly spaced on a log "
        "scale (numpy.geomspace; the ends are values, not exponents)",
    )
    zip: str | None = Field(None, min_length=1, description="label of a group moving together")

    @model_validator(mode="after")
    def _one_form(self) -> GridAxis:
        given = [n for n in ("values", "linspace", "logspace") if getattr(self, n) is not None]
        if len(given) != 1:
            raise ValueError(
                f"axis '{self.key}' needs exactly one of values, linspace, logspace "
                f"(got {', '.join(given) or 'none'})"
            )
        if self.logspace is not None and not (self.logspace[0] > 0 and self.logspace[1] > 0):
            raise ValueError(
                f"logspace of '{self.key}': both ends must be positive (got {list(self.logspace)})"
            )
        return self

    def points(self) -> list:
        """The axis values in order (floats for linspace and logspace)."""
        if self.values is not None:
            return list(self.values)
        lo, hi, n = self.linspace if self.linspace is not None else self.logspace
        space = np.linspace if self.linspace is not None else np.geomspace
        return [float(v) for v in space(lo, hi, int(n))]

    @property
    def scale(self) -> str:
        """``log`` for a logspace axis, else ``linear`` (the figures' axis scale)."""
        return "log" if self.logspace is not None else "linear"


class SampleAxis(Frozen):
    """One sampled key: a range, a scale, and whether values are rounded to integers."""

    key: str = Field(min_length=1, description="a dotted scenario key, or attacker_start.*")
    range: tuple[Finite, Finite] = Field(description="[low, high]")
    scale: Literal["linear", "log"] = "linear"
    integer: bool = Field(False, description="integers low..high inclusive (counts)")

    @model_validator(mode="after")
    def _range(self) -> SampleAxis:
        lo, hi = self.range
        if not lo < hi:
            raise ValueError(f"range of '{self.key}' must be [low, high] with low < high")
        if self.scale == "log" and lo <= 0:
            raise ValueError(f"range of '{self.key}': a log scale needs low > 0 (got {lo})")
        if self.integer and not (float(lo).is_integer() and float(hi).is_integer()):
            raise ValueError(f"range of '{self.key}': integer = true needs integer ends")
        return self

    def values(self, u: np.ndarray) -> list:
        """Map uniform draws u in [0, 1) onto the range (a list of floats, or of ints)."""
        lo, hi = self.range
        top = hi + 1 if self.integer else hi  # integers: [lo, hi + 1) floored
        if self.scale == "log":
            v = lo * (top / lo) ** np.asarray(u)
        else:
            v = lo + (top - lo) * np.asarray(u)
        if self.integer:
            return [int(min(hi, math.floor(x))) for x in v]
        return [float(x) for x in v]


class Sample(Frozen):
    """Points drawn in the unit cube: plain random, Sobol or Latin hypercube (scipy.stats.qmc)."""

    method: Literal["random", "sobol", "latin-hypercube"]
    count: Count
    seed: Annotated[int, Field(ge=0)] = 0
    axis: list[SampleAxis] = Field(min_length=1)

    def unit_points(self) -> np.ndarray:
        """(count, dims) points in [0, 1); the same for the same method, count and seed."""
        dims = len(self.axis)
        if self.method == "random":
            return np.random.default_rng(self.seed).random((self.count, dims))
        from scipy.stats import qmc

        if self.method == "sobol":
            return qmc.Sobol(dims, scramble=True, rng=self.seed).random(self.count)
        if self.method == "latin-hypercube":
            return qmc.LatinHypercube(dims, rng=self.seed).random(self.count)
        raise ValueError(f"unknown sample method {self.method!r}")


class Sweep(Frozen):
    """The ``[sweep]`` table."""

    scenario: str = Field(min_length=1, description="a preset name, or a path from this file")
    episodes: Count = Field(description="episodes per cell (per arm in a paired design)")
    seed: Annotated[int, Field(ge=0)] = 0
    block: Count | None = Field(None, description="episodes per task (default min(episodes, 330))")
    paired: str | None = Field(None, description="a paired design (experiments.paired.DESIGNS)")
    set: dict[str, Any] = Field(
        default_factory=dict, description="changes made in every cell (dotted keys or tables)"
    )
    axis: list[GridAxis] = Field(default_factory=list)
    sample: Sample | None = None

    @field_validator("paired")
    @classmethod
    def _known_design(cls, v: str | None) -> str | None:
        from uavintercept.experiments.paired import DESIGNS

        if v is not None and v not in DESIGNS:
            raise ValueError(f"unknown design {v!r}; choose from {', '.join(DESIGNS)}")
        return v

    @model_validator(mode="after")
    def _axes(self) -> Sweep:
        keys = [a.key for a in self.axis] + [
            a.key for a in (self.sample.axis if self.sample else [])
        ]
        if not keys:
            raise ValueError("needs at least one [[sweep.axis]] or a [sweep.sample]")
        repeated = sorted({k for k in keys if keys.count(k) > 1})
        if repeated:
            raise ValueError(f"key {repeated[0]!r} is swept twice; each key is one axis")
        for label in {a.zip for a in self.axis if a.zip is not None}:
            sizes = {a.key: len(a.points()) for a in self.axis if a.zip == label}
            if len(set(sizes.values())) > 1:
                raise ValueError(f"zipped axes '{label}' have different lengths {sizes}")
        start = [k for k in keys if k.startswith("attacker_start.")]
        unknown = sorted(set(start) - set(START_KEYS))
        if unknown:
            raise ValueError(f"unknown key {unknown[0]!r}; start keys are {', '.join(START_KEYS)}")
        if start and not (set(start) == set(START_XY) or set(start) == set(START_POLAR)):
            raise ValueError(
                f"start keys {sorted(start)}: sweep both x_km and y_km, or both bearing_deg and "
                "distance_km"
            )
        return self

    def block_size(self) -> int:
        """Episodes per task."""
        return self.block if self.block is not None else min(self.episodes, 330)


class SweepFile(Frozen):
    """A sweep file: one ``[sweep]`` table."""

    sweep: Sweep


def parse_sweep(text: str, source: str = "<string>") -> SweepFile:
    """Parse and validate sweep TOML, raising ``SweepError`` with one line naming the field.

    As a scenario (``config.reading``): nesting, 64-bit integers and finite bounded floats
    checked first, then strict types in pydantic's JSON mode.
    """
    try:
        plain = plain_config(parse_toml(text, source), source)
    except ScenarioError as err:
        raise SweepError(str(err)) from None
    try:
        return SweepFile.model_validate_json(json.dumps(plain))
    except ValidationError as err:
        kind = other_kind(plain, "sweep file")
        if kind is not None:  # (a scenario or a calibration file given by mistake)
            raise SweepError(
                f"{source}: {kind}; a sweep file is one [sweep] table (see examples/sweeps/, "
                "or `uavintercept sweep-schema`)"
            ) from None
        raise SweepError(
            f"{source}: {describe_error(err, plain, 'uavintercept sweep-schema')}"
        ) from None


def read_sweep(path: str | Path) -> tuple[SweepFile, str]:
    """Read a sweep file; returns the model and the file's text (kept with the results)."""
    try:
        text = read_config_text(path, "sweep file")
    except ScenarioError as err:  # (not a file, too large, not UTF-8, lone CRs)
        raise SweepError(str(err)) from None
    return parse_sweep(text, source=str(path)), text
