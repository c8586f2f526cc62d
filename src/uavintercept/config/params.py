"""A scenario compiled to the plain arrays and scalars the kernels take (radians, km, s)."""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from uavintercept.config.scenario import Scenario, Team


@dataclass(frozen=True)
class TeamParams:
    """Per-agent kinematic and sensor parameters of one team, all (count,) float64.

    Attributes:
        speed: km/s.
        turn_step: largest heading change per step, rad (``max_turn_rate * dt``; inf allowed).
        sensor_range: fan range, km.
        sensor_half_angle: fan half-angle, rad.
    """

    speed: np.ndarray
    turn_step: np.ndarray
    sensor_range: np.ndarray
    sensor_half_angle: np.ndarray

    @classmethod
    def from_team(cls, team: Team, dt_s: float) -> TeamParams:
        """Compile a team's configuration for a time step ``dt_s`` (s)."""
        n = team.count
        return cls(
            speed=team.per_agent("speed_km_s"),
            turn_step=team.per_agent("max_turn_rate_deg_s") * dt_s,
            sensor_range=np.full(n, team.sensor.range_km),
            sensor_half_angle=np.full(n, math.radians(team.sensor.half_angle_deg)),
        )


@dataclass(frozen=True)
class GameParams:
    """Everything numeric a step needs.

    Attributes:
        region: (K, 2) region vertices, km, CCW.
        center: (2,) centre O of the protected area, km.
        radius: protected-area radius R_E, km.
        dt: time step, s.
        steps: number of steps until t_max.
        capture_radius: r_c, km.
        threat_radius: d, km.
        defenders, attackers: TeamParams.
    """

    scenario: Scenario
    region: np.ndarray
    center: np.ndarray
    radius: float
    dt: float
    steps: int
    t_max: float
    capture_radius: float
    threat_radius: float
    defenders: TeamParams
    attackers: TeamParams

    @classmethod
    def from_scenario(cls, s: Scenario) -> GameParams:
        """Compile a validated scenario."""
        return cls(
            scenario=s,
            region=s.region.as_array(),
            center=np.asarray(s.protected_area.center_km, dtype=np.float64),
            radius=float(s.protected_area.radius_km),
            dt=float(s.dt_s),
            steps=s.steps,
            t_max=float(s.t_max_s),
            capture_radius=float(s.capture_radius_km),
            threat_radius=float(s.threat_radius_km),
            defenders=TeamParams.from_team(s.defenders, s.dt_s),
            attackers=TeamParams.from_team(s.attackers, s.dt_s),
        )
