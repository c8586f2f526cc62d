"""The parts of a scenario (SPEC §0.5): the region, the protected area, the sensors and the
two teams, each a frozen, validated model (``Frozen``) that ``config.scenario.Scenario``
assembles with the strategy options.
"""

from __future__ import annotations

import math
from typing import Annotated, Any

import numpy as np
from pydantic import Field, field_validator, model_validator

from uavintercept.config import limits
from uavintercept.config.base import Finite, Frozen, Positive
from uavintercept.config.options import OnBreach, Spread
from uavintercept.errors import shown

# a pair from TOML is a list: lax on the pair itself (a model's ``mode="before"`` validator
# hands its fields Python lists even in JSON mode), strict on its numbers
Pair = Annotated[tuple[Finite, Finite], Field(strict=False)]
Point = Pair


class Region(Frozen):
    """The convex polygon D (SPEC §0), vertices in km, counter-clockwise."""

    vertices_km: list[Point] = [(0.0, 0.0), (200.0, 0.0), (200.0, 200.0), (0.0, 200.0)]

    @field_validator("vertices_km")
    @classmethod
    def _convex_ccw(cls, v: list[Point]) -> list[Point]:
        from uavintercept.config.polygons import check_convex_polygon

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
    radius_km: Positive = 25.0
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


PerAgent = float | list[float]


def _values(v: PerAgent) -> list[float]:
    return v if isinstance(v, list) else [v]


class Sensor(Frozen):
    """A fan sensor: range and half-angle about the heading (SPEC §5), and how well it sees
    what is inside the fan (SPEC 12.1).

    ``p_detect``: the probability that a target inside the fan is detected in a step, at
    range 0; ``p_detect_far`` (default ``p_detect``): the probability at the fan's range,
    linear in between; ``noise_km``: σ of the measured position, z = x + w with
    w ~ N(0, σ² I₂), km. Each is one value for the team or one per agent.
    """

    range_km: Positive = 20.0
    half_angle_deg: Annotated[float, Field(gt=0, le=180)] = 60.0
    p_detect: PerAgent = 1.0
    p_detect_far: PerAgent | None = None
    noise_km: PerAgent = 0.0

    @field_validator("p_detect", "p_detect_far")
    @classmethod
    def _probability(cls, v: PerAgent | None) -> PerAgent | None:
        for p in [] if v is None else _values(v):
            if not 0.0 <= p <= 1.0:  # (NaN fails too)
                raise ValueError(f"must be a probability in [0, 1] (got {shown(p)})")
        return v

    @field_validator("noise_km")
    @classmethod
    def _noise(cls, v: PerAgent) -> PerAgent:
        for s in _values(v):
            if not (math.isfinite(s) and s >= 0):
                raise ValueError(f"must be a finite standard deviation >= 0 km (got {shown(s)})")
        return v

    def per_agent(self, name: str, count: int) -> np.ndarray:
        """``p_detect``, ``p_detect_far`` (``p_detect`` where not given) or ``noise_km`` as a
        (count,) float64 array."""
        value = getattr(self, name)
        if name == "p_detect_far" and value is None:
            value = self.p_detect
        return np.broadcast_to(np.asarray(value, dtype=float), (count,)).copy()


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
        for name in (
            "speed_km_s",
            "max_turn_rate_deg_s",
            "start_km",
            "start_heading_deg",
            "launch_s",
        ):
            value = getattr(self, name, None)  # (launch_s: the attackers' only)
            if isinstance(value, list) and len(value) != self.count:
                raise ValueError(
                    f"{name} lists {len(value)} values but count = {self.count}; "
                    f"give one value per agent or a single value"
                )
        for name in ("p_detect", "p_detect_far", "noise_km"):
            value = getattr(self.sensor, name)
            if isinstance(value, list) and len(value) != self.count:
                raise ValueError(
                    f"sensor.{name} lists {len(value)} values but count = {self.count}; "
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
    start_radius_km: Positive = 145.60
    share_knowledge: bool = True  # attackers pool what they know (SPEC 10.1)
    launch_s: PerAgent = 0.0  # SPEC 11.1: in play from this time, s
    spread: Spread = Spread.INDEPENDENT  # SPEC 11.1: the start bearings of several attackers

    @field_validator("launch_s")
    @classmethod
    def _launch_times(cls, v: PerAgent) -> PerAgent:
        for t in v if isinstance(v, list) else [v]:
            if not (math.isfinite(t) and t >= 0):
                raise ValueError(
                    f"must be a launch time >= 0 s, one value or one per attacker (got {shown(t)})"
                )
        return v

    @field_validator("approach_bearing_deg")
    @classmethod
    def _bearing_order(cls, v: tuple[float, float]) -> tuple[float, float]:
        if not v[0] <= v[1]:
            raise ValueError(f"must be [low, high] with low <= high (got {list(v)})")
        return v
