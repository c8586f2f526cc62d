"""Frozen, validated scenario configuration (SPEC §0.5), loaded from and written to TOML.

Every value at this boundary carries its unit in its name (km, s, degrees). Unknown keys
are rejected. Semantic checks (a convex CCW region, the protected area inside it, agents
starting inside, per-agent lists of the right length) run when the model is built, so a
``Scenario`` that exists is one the simulator can run.
"""

from __future__ import annotations

import errno
import json
import math
import os
from importlib import resources
from pathlib import Path
from typing import Annotated, Any, Literal

import numpy as np
from pydantic import BaseModel, ConfigDict, Field, ValidationError, field_validator, model_validator

from uavintercept.config import limits
from uavintercept.config.options import (
    DefenseOptions,
    EvasionOptions,
    ExperimentOptions,
    MotionOptions,
    OnBreach,
    SearchOptions,
    TrackingOptions,
)
from uavintercept.config.reading import parse_toml, plain_config, read_config_text
from uavintercept.errors import ScenarioError, shown, shown_path

__all__ = ["Scenario", "ScenarioError", "checked_seed", "load_scenario", "preset_names"]

PositiveFloat = Annotated[float, Field(gt=0, allow_inf_nan=False)]
Finite = Annotated[float, Field(allow_inf_nan=False)]
# a pair from TOML is a list: lax on the pair itself (a model's ``mode="before"`` validator
# hands its fields Python lists even in JSON mode), strict on its numbers
Pair = Annotated[tuple[Finite, Finite], Field(strict=False)]
Point = Pair


def checked_seed(seed: object, name: str = "seed") -> int:
    """A run's seed given apart from the scenario: an integer in [0, 2**63) (``limits``)."""
    return limits.check_seed(seed, name)


class Frozen(BaseModel):
    """Base for every configuration model: immutable, unknown keys rejected, strict types (a
    string or a boolean is never read as a number, nor a number as a boolean), finite floats.

    Strict here means: TOML's and JSON's types as they are. A scenario is validated in
    pydantic's JSON mode (``Scenario.from_dict``), where a list is a tuple and a string names
    an enum member, as in a TOML file.
    """

    model_config = ConfigDict(frozen=True, extra="forbid", strict=True, allow_inf_nan=False)


class Region(Frozen):
    """The convex polygon D (SPEC §0), vertices in km, counter-clockwise."""

    vertices_km: list[Point] = [(0.0, 0.0), (200.0, 0.0), (200.0, 200.0), (0.0, 200.0)]

    @field_validator("vertices_km")
    @classmethod
    def _convex_ccw(cls, v: list[Point]) -> list[Point]:
        from uavintercept.rules.search.partition import check_convex_polygon

        check_convex_polygon(v, "the region")
        return v

    def as_array(self) -> np.ndarray:
        """Vertices as a (K, 2) float64 array, km."""
        return np.asarray(self.vertices_km, dtype=np.float64)


class ProtectedArea(Frozen):
    """The circular protected area E (SPEC §0) and what a breach of it does.

    ``on_breach``: ``"end"``, the first breach ends the episode, as BREACHED (SPEC §0, the
    study's one attacker); ``"continue"``, the breached attacker leaves the game and the
    others play on, the episode BREACHED at its end if any attacker breached (SPEC 10.1);
    ``"ignore"``, the breach time is logged and the attacker plays on (capture studies).
    """

    center_km: Point = (40.0, 40.0)
    radius_km: PositiveFloat = 25.0
    on_breach: OnBreach = OnBreach.END

    @model_validator(mode="before")
    @classmethod
    def _replaced_key(cls, data: object) -> object:
        if isinstance(data, dict) and "ends_episode" in data:
            raise ValueError(
                f"ends_episode = {data['ends_episode']!r} was replaced by on_breach = "
                '"end" | "continue" | "ignore" (ends_episode = false was "ignore")'
            )
        return data


class Sensor(Frozen):
    """A fan sensor: range and half-angle about the heading (SPEC §5)."""

    range_km: PositiveFloat = 20.0
    half_angle_deg: Annotated[float, Field(gt=0, le=180)] = 60.0


PerAgent = float | list[float]
TurnRate = PositiveFloat | Literal["inf"] | list[PositiveFloat]


class Team(Frozen):
    """One side's agents: count, kinematics, sensor, start and strategy (SPEC §0.5, §10.2)."""

    count: Annotated[int, Field(ge=1, le=limits.MAX_AGENTS)]
    speed_km_s: PerAgent = 0.3063
    max_turn_rate_deg_s: float | str | list[float] = 5.0
    sensor: Sensor = Sensor()
    start_km: list[Point] | None = None
    start_heading_deg: list[Finite] | None = None
    strategy: str
    strategy_options: dict[str, Any] | None = None  # passed to a plug-in strategy's factory

    @field_validator("speed_km_s")
    @classmethod
    def _positive_speed(cls, v: PerAgent) -> PerAgent:
        for s in v if isinstance(v, list) else [v]:
            if not (math.isfinite(s) and s > 0):
                raise ValueError(f"must be a positive finite speed in km/s (got {shown(s)})")
        return v

    @field_validator("max_turn_rate_deg_s")
    @classmethod
    def _turn_rate(cls, v: float | str | list[float]) -> float | str | list[float]:
        if isinstance(v, str):
            if v != "inf":
                raise ValueError(f'must be a positive number of deg/s or "inf" (got {shown(v)})')
            return v
        for r in v if isinstance(v, list) else [v]:
            if not r > 0:
                raise ValueError(f'must be a positive number of deg/s or "inf" (got {shown(r)})')
        return v

    @model_validator(mode="after")
    def _per_agent_lengths(self) -> Team:
        for name in ("speed_km_s", "max_turn_rate_deg_s", "start_km", "start_heading_deg"):
            value = getattr(self, name)
            if isinstance(value, list) and len(value) != self.count:
                raise ValueError(
                    f"{name} lists {len(value)} values but count = {self.count}; "
                    f"give one value per agent or a single value"
                )
        return self

    def per_agent(self, name: str) -> np.ndarray:
        """A per-team-or-per-agent field as an (count,) float64 array (turn rates in rad/s)."""
        value = getattr(self, name)
        if name == "max_turn_rate_deg_s":
            value = math.inf if value == "inf" else value
            return np.radians(np.broadcast_to(np.asarray(value, dtype=float), (self.count,)))
        return np.broadcast_to(np.asarray(value, dtype=float), (self.count,)).copy()


class Defenders(Team):
    """The defending team."""

    count: Annotated[int, Field(ge=1, le=limits.MAX_AGENTS)] = 4
    strategy: str = "pure-pursuit"


class Attackers(Team):
    """The attacking team; starts fixed (``start_km``) or sampled on a bearing arc (SPEC §6(c))."""

    count: Annotated[int, Field(ge=1, le=limits.MAX_AGENTS)] = 1
    strategy: str = "direct"
    approach_bearing_deg: Pair = (15.0, 75.0)
    start_radius_km: PositiveFloat = 145.60
    share_knowledge: bool = True  # attackers pool what they know (SPEC 10.1)

    @field_validator("approach_bearing_deg")
    @classmethod
    def _bearing_order(cls, v: tuple[float, float]) -> tuple[float, float]:
        if not v[0] <= v[1]:
            raise ValueError(f"must be [low, high] with low <= high (got {list(v)})")
        return v


class Scenario(Frozen):
    """A whole engagement: geometry, teams, radii, time step and the strategy options."""

    name: str = "custom"
    seed: Annotated[int, Field(ge=0, lt=limits.SEED_BOUND)] = 0
    dt_s: PositiveFloat = 1.0
    t_max_s: PositiveFloat = 3000.0
    threat_radius_km: PositiveFloat = 5.0
    capture_radius_km: PositiveFloat = 1.0
    # explicit opt-in to capture_radius_km >= threat_radius_km (validation.check_geometry)
    allow_capture_radius_above_threat: bool = False
    region: Region = Region()
    protected_area: ProtectedArea = ProtectedArea()
    defenders: Defenders = Defenders()
    attackers: Attackers = Attackers()
    evasion: EvasionOptions = EvasionOptions()
    defense: DefenseOptions = DefenseOptions()
    search: SearchOptions = SearchOptions()
    tracking: TrackingOptions = TrackingOptions()
    motion: MotionOptions = MotionOptions()
    experiment: ExperimentOptions = ExperimentOptions()

    @model_validator(mode="after")
    def _limits(self) -> Scenario:
        limits.check_steps(self.t_max_s, self.dt_s)
        limits.check_seed(self.experiment.seed, "experiment.seed")
        limits.check_int(self.experiment.pairs, "experiment.pairs", 1, limits.MAX_EPISODES)
        return self

    @model_validator(mode="after")
    def _geometry(self) -> Scenario:
        from uavintercept.config.validation import check_geometry

        check_geometry(self)
        return self

    @property
    def steps(self) -> int:
        """Number of time steps until ``t_max_s``."""
        return int(math.ceil(self.t_max_s / self.dt_s - 1e-9))

    def to_toml(self, header: str = "") -> str:
        """The scenario as TOML text, every field with its value, arrays on one line, and each
        optional field left unset as a comment; ``Scenario.from_toml(s.to_toml()) == s``.

        Args:
            header: comment lines to write first (without their ``#``).
        """
        from uavintercept.config.toml_text import scenario_toml

        return scenario_toml(self.model_dump(mode="json"), header)

    @classmethod
    def from_toml(cls, text: str, source: str = "<string>") -> Scenario:
        """Parse and validate TOML text, raising ``ScenarioError`` with one readable line."""
        return cls.from_dict(parse_toml(text, source), source)

    @classmethod
    def from_dict(cls, data: dict, source: str = "<dict>") -> Scenario:
        """Validate a dict of plain values, raising ``ScenarioError`` naming the first bad field.

        The values are held to the limits first (``reading.plain_config``: depth, 64-bit
        integers, finite floats of bounded magnitude), then validated strictly in pydantic's
        JSON mode: the types of a TOML file, a string never read as a number or a boolean.
        """
        if not isinstance(data, dict):
            raise ScenarioError(f"{source}: a scenario is a table of settings (got {shown(data)})")
        plain = plain_config(data, source)
        try:
            return cls.model_validate_json(json.dumps(plain))
        except ValidationError as err:
            raise ScenarioError(f"{source}: {describe_error(err, plain)}") from None

    def replace(self, **changes: object) -> Scenario:
        """A validated copy with dotted-path changes.

        Example: ``s.replace(dt_s=0.1, **{"attackers.strategy": "vo-evasion"})``.
        """
        data = self.model_dump(mode="json")
        for path, value in changes.items():
            node = data
            *parents, leaf = path.split(".")
            for key in parents:
                if not isinstance(node.get(key), dict):
                    raise ScenarioError(f"{self.name}: {path}: no such table '{key}'")
                node = node[key]
            node[leaf] = value
        return Scenario.from_dict(data, source=self.name)


UNION_MEMBERS = {
    "float": "a number",
    "int": "an integer",
    "str": "a string",
    "bool": "true or false",
}


def _is_tag(part: object) -> bool:
    """A part of pydantic's error location that names a union member or a validator
    (``float``, ``list[float]``, ``function-after[...]``), not a key."""
    return isinstance(part, str) and (
        part in ("float", "int", "str", "bool", "list", "dict", "tuple", "none")
        or "[" in part
        or part.startswith(("function-", "literal", "json-or-python", "lax-or-strict"))
    )


def _data_loc(loc: tuple, data: object) -> list[str]:
    """The parts of pydantic's error location that are keys or indices (the tags of union
    members and validators left out; a missing key is kept: it is what the error names)."""
    parts, node = [], data
    for p in loc:
        if isinstance(node, dict) and p in node:
            parts.append(str(p))
            node = node[p]
        elif isinstance(node, list) and isinstance(p, int) and 0 <= p < len(node):
            parts.append(f"[{p}]")
            node = node[p]
        elif not _is_tag(p):
            parts.append(f"[{p}]" if isinstance(p, int) else str(p))
            node = None
    return parts


def describe_error(err: ValidationError, data: object = None) -> str:
    """One line naming the field, the value and what is allowed, from pydantic's first error
    (for a value that fits none of a union's members: what each member takes)."""
    errors = err.errors()
    first = errors[0]
    if isinstance(first.get("input"), list):  # a list in a union: the list member's error
        first = next((e for e in errors if any("list" in str(p) for p in e["loc"])), first)
    parts = _data_loc(first["loc"], data) if data is not None else [str(p) for p in first["loc"]]
    loc = ".".join(parts).replace(".[", "[")
    if first["type"] == "extra_forbidden":
        return f"unknown key '{loc}' (check the spelling; see `uavintercept scenario schema`)"
    msg = first["msg"].removeprefix("Value error, ")
    same = [
        e
        for e in errors
        if e.get("input") == first.get("input") and len(e["loc"]) == len(first["loc"])
    ]
    if len(same) > 1 and first["type"] != "finite_number":  # a union: say what it takes
        kinds = [UNION_MEMBERS.get(str(e["loc"][-1]), "a list" if "list" in str(e["loc"][-1])
                                   else str(e["loc"][-1])) for e in same]  # fmt: skip
        msg = "must be " + " or ".join(dict.fromkeys(kinds))
    value = first.get("input")
    got = (
        ""
        if isinstance(value, dict) or first["type"] == "value_error"
        else f" (got {shown(value)})"
    )
    return f"{loc}: {msg}{got}" if loc else f"{msg}{got}"


PRESETS_PACKAGE = "uavintercept.config.presets"


def _names_a_file(text: str) -> bool:
    """``text`` is read as a path (not a preset name): it ends in .toml, has a directory part,
    or something is there (a path too long to look at counts, and is then refused)."""
    if text.endswith(".toml") or os.sep in text:
        return True
    try:
        os.stat(text)
    except OSError as err:
        return err.errno not in (errno.ENOENT, errno.ENOTDIR, errno.EINVAL)
    except ValueError:  # (a NUL byte)
        return False
    return True


def preset_names() -> list[str]:
    """Names of the built-in scenarios shipped with the package."""
    files = resources.files(PRESETS_PACKAGE).iterdir()
    return sorted(f.name.removesuffix(".toml") for f in files if f.name.endswith(".toml"))


def scenario_source(name_or_path: str | Path) -> str:
    """How messages name the scenario ``name_or_path``: the file's path, or ``preset NAME``."""
    text = str(name_or_path)
    return shown_path(text) if _names_a_file(text) else f"preset {text}"


def load_scenario(name_or_path: str | Path) -> Scenario:
    """Load a built-in preset by name (e.g. ``"seed-fig8"``) or a TOML file by path.

    Raises:
        ScenarioError: unknown preset, missing file, malformed TOML or an invalid field.
    """
    text = str(name_or_path)
    if _names_a_file(text):
        data = parse_toml(read_config_text(text), shown_path(text))
        if not data:
            raise ScenarioError(
                f"{shown_path(text)}: holds no settings (empty, or only comments); write at "
                'least one, such as name = "mine" (`uavintercept scenario show seed-fig8` prints '
                "every field)"
            )
        return Scenario.from_dict(data, source=shown_path(text))
    name = str(name_or_path)
    if name not in preset_names():
        choices = ", ".join(preset_names())
        raise ScenarioError(f"unknown scenario '{name}': not a file, and the presets are {choices}")
    text = resources.files(PRESETS_PACKAGE).joinpath(f"{name}.toml").read_text()
    return Scenario.from_toml(text, source=f"preset {name}")
