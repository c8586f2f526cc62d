"""Frozen, validated scenario configuration (SPEC §0.5), loaded from and written to TOML.

Every value at this boundary carries its unit in its name (km, s, degrees). Unknown keys
are rejected. Semantic checks (a convex CCW region, the protected area inside it, agents
starting inside, per-agent lists of the right length) run when the model is built, so a
``Scenario`` that exists is one the simulator can run.
"""

from __future__ import annotations

import json
import math
from typing import Annotated

from pydantic import Field, ValidationError, model_validator

from uavintercept.config import limits
from uavintercept.config.base import Frozen, Positive
from uavintercept.config.comms import CommsOptions
from uavintercept.config.describe import describe_error, other_kind
from uavintercept.config.parts import (
    Attackers,
    Defenders,
    ProtectedArea,
    Region,
)
from uavintercept.config.reading import parse_toml, plain_config
from uavintercept.config.tables import (
    DefenseOptions,
    EvasionOptions,
    ExperimentOptions,
    MotionOptions,
    SaturationOptions,
    SearchOptions,
    TrackingOptions,
)
from uavintercept.errors import ScenarioError, shown

__all__ = ["Scenario", "ScenarioError", "checked_seed"]


def checked_seed(seed: object, name: str = "seed") -> int:
    """A run's seed given apart from the scenario: an integer in [0, 2**63) (``limits``)."""
    return limits.check_seed(seed, name)


class Scenario(Frozen):
    """A whole engagement: geometry, teams, radii, time step and the strategy options."""

    name: str = "custom"
    seed: Annotated[int, Field(ge=0, lt=limits.SEED_BOUND)] = 0
    dt_s: Positive = 1.0
    t_max_s: Positive = 3000.0
    threat_radius_km: Positive = 5.0
    capture_radius_km: Positive = 1.0
    # explicit opt-in to capture_radius_km >= threat_radius_km (validation.check_geometry)
    allow_capture_radius_above_threat: bool = False
    region: Region = Region()
    protected_area: ProtectedArea = ProtectedArea()
    defenders: Defenders = Defenders()
    attackers: Attackers = Attackers()
    evasion: EvasionOptions = EvasionOptions()
    saturation: SaturationOptions = SaturationOptions()
    defense: DefenseOptions = DefenseOptions()
    search: SearchOptions = SearchOptions()
    tracking: TrackingOptions = TrackingOptions()
    comms: CommsOptions = CommsOptions()
    motion: MotionOptions = MotionOptions()
    experiment: ExperimentOptions = ExperimentOptions()

    @model_validator(mode="after")
    def _limits(self) -> Scenario:
        limits.check_steps(self.t_max_s, self.dt_s)
        limits.check_delay(self.comms.delay_s, self.dt_s)
        limits.check_seed(self.experiment.seed, "experiment.seed")
        limits.check_int(self.experiment.pairs, "experiment.pairs", 1, limits.MAX_EPISODES)
        return self

    @model_validator(mode="after")
    def _sensing(self) -> Scenario:
        from uavintercept.config.validation import check_sensing

        check_sensing(self)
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
            kind = other_kind(plain, "scenario file")
            if kind is not None:  # (a sweep or a calibration file given by mistake)
                raise ScenarioError(f"{source}: {kind}") from None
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
