"""A scenario compiled once to the plain arrays, scalars and codes every kernel takes.

``GameParams`` is a NamedTuple, so the very same value is read by Python code
(``game.dt``) and passed into Numba kernels, which read it by field name. It holds every
switch of the rules of the game as its :class:`~uavintercept.config.options.Choice` integer
code and every derived quantity (turn step per time step, the fans' cosines), and nothing
that points back to the scenario: a strategy reads its own options from the scenario when
it is built (``from_scenario``), not from here. Units: km, s, rad.
"""

from __future__ import annotations

import math
from typing import NamedTuple

import numpy as np

from uavintercept.config.parts import Team
from uavintercept.config.scenario import Scenario

TIME_TOL_S = 1e-9  # a time within this of t_max counts as reaching it


class TeamParams(NamedTuple):
    """Per-agent kinematic and sensor parameters of one team, each (count,) float64.

    Attributes:
        speed: km/s.
        turn_step: largest heading change per step, rad (``max_turn_rate * dt``; inf allowed).
        sensor_range: fan range, km.
        sensor_half_angle: fan half-angle, rad.
        sensor_cos_half: cos(half-angle), NaN for a half-angle of pi or more (the fan test's
            shortcut, ``rules.sensing.fan.in_fan``).
        p_detect, p_detect_far: probability of detecting a target in the fan at range 0 and
            at the fan's range, linear in between (SPEC 12.1).
        noise_km: σ of a detection's measured position, km (SPEC 12.1).
    """

    speed: np.ndarray
    turn_step: np.ndarray
    sensor_range: np.ndarray
    sensor_half_angle: np.ndarray
    sensor_cos_half: np.ndarray
    p_detect: np.ndarray
    p_detect_far: np.ndarray
    noise_km: np.ndarray

    @classmethod
    def from_team(cls, team: Team, dt_s: float) -> TeamParams:
        """Compile a team's configuration for a time step ``dt_s`` (s)."""
        n = team.count
        half = np.full(n, math.radians(team.sensor.half_angle_deg))
        return cls(
            speed=np.ascontiguousarray(team.per_agent("speed_km_s"), np.float64),
            turn_step=np.ascontiguousarray(team.per_agent("max_turn_rate_deg_s") * dt_s),
            sensor_range=np.full(n, float(team.sensor.range_km)),
            sensor_half_angle=half,
            sensor_cos_half=np.where(half < math.pi, np.cos(half), np.nan),
            p_detect=team.sensor.per_agent("p_detect", n),
            p_detect_far=team.sensor.per_agent("p_detect_far", n),
            noise_km=team.sensor.per_agent("noise_km", n),
        )

    @property
    def count(self) -> int:
        """Number of agents."""
        return self.speed.shape[0]


def _or_inf(value: float | None) -> float:
    return math.inf if value is None else float(value)


class GameParams(NamedTuple):
    """Everything numeric the rules of a step need.

    Attributes:
        region: (K, 2) region vertices, km, CCW.
        center: (2,) centre O of the protected area, km.
        radius: protected-area radius R_E, km.
        dt: time step, s.
        steps: number of steps until t_max.
        t_max: time limit, s.
        time_tol: a time within this of ``t_max`` has reached it, s.
        capture_radius: r_c, km.
        threat_radius: the VO threat radius d, km.
        on_breach: ``OnBreach`` code: a breach ends the episode (END), the breached attacker
            leaves and the others play on (CONTINUE, SPEC 10.1), or it is only logged
            (IGNORE).
        boundary: ``Boundary`` code of the region's edge rule.
        defender_tracks: ``DefenderTracks`` code; coast_s: coasting time of track loss, s.
        attacker_memory: ``AttackerMemory`` code; velocity: ``VelocityKnowledge`` code.
        share_knowledge: attackers pool what they see (SPEC 10.1).
        track_filter: ``TrackFilter`` code of the defenders' network track (SPEC 12.2);
            process_noise: the Kalman filter's q, km^2/s^3.
        comms_limited: the defenders' links are not perfect, so each keeps its own picture
            (SPEC 12.3); comms_range: a link's range, km (inf: any); comms_delay: a
            message's delay, steps; comms_loss: the probability a message is lost;
            attackers_comms_range: the range of the attackers' sharing, km (inf: any).
        defenders, attackers: TeamParams.
    """

    region: np.ndarray
    center: np.ndarray
    radius: float
    dt: float
    steps: int
    t_max: float
    time_tol: float
    capture_radius: float
    threat_radius: float
    on_breach: int
    boundary: int
    defender_tracks: int
    coast_s: float
    attacker_memory: int
    velocity: int
    share_knowledge: bool
    track_filter: int
    process_noise: float
    comms_limited: bool
    comms_range: float
    comms_delay: int
    comms_loss: float
    attackers_comms_range: float
    launch_s: np.ndarray
    defenders: TeamParams
    attackers: TeamParams

    @classmethod
    def from_scenario(cls, s: Scenario) -> GameParams:
        """Compile a validated scenario."""
        return cls(
            region=np.ascontiguousarray(s.region.as_array(), np.float64),
            center=np.asarray(s.protected_area.center_km, dtype=np.float64),
            radius=float(s.protected_area.radius_km),
            dt=float(s.dt_s),
            steps=int(s.steps),
            t_max=float(s.t_max_s),
            time_tol=TIME_TOL_S,
            capture_radius=float(s.capture_radius_km),
            threat_radius=float(s.threat_radius_km),
            on_breach=int(s.protected_area.on_breach),
            boundary=int(s.motion.boundary),
            defender_tracks=int(s.tracking.defenders),
            coast_s=float(s.tracking.coast_s),
            attacker_memory=int(s.tracking.attacker_memory),
            velocity=int(s.tracking.velocity),
            share_knowledge=bool(s.attackers.share_knowledge),
            track_filter=int(s.tracking.filter),
            process_noise=float(s.tracking.process_noise),
            comms_limited=bool(s.comms.limited),
            comms_range=_or_inf(s.comms.range_km),
            comms_delay=s.comms.delay_steps(s.dt_s),
            comms_loss=float(s.comms.loss),
            attackers_comms_range=_or_inf(s.comms.attackers_range_km),
            launch_s=np.ascontiguousarray(s.attackers.per_agent("launch_s"), np.float64),
            defenders=TeamParams.from_team(s.defenders, s.dt_s),
            attackers=TeamParams.from_team(s.attackers, s.dt_s),
        )

    def team(self, name: str) -> TeamParams:
        """The TeamParams of ``"defenders"`` or ``"attackers"``."""
        if name == "defenders":
            return self.defenders
        if name == "attackers":
            return self.attackers
        raise ValueError(f"team must be 'defenders' or 'attackers', got {name!r}")
