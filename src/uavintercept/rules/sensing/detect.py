"""Detection probability and measurement noise (SPEC 12.1), on top of the fan test.

A target inside an observer's fan (``fan.fan_detect_episode``) is detected in a step with
probability p(r) = p_detect + (p_detect_far - p_detect) r / R (r its range, R the fan's),
and a detection measures its position as z = x + w, w ~ N(0, σ² I₂), σ = the observer's
``noise_km``. The draws are counter-based (``draws``): one uniform per (step, observer,
target) for the detection, two for the noise. A perfect sensor (p = 1 everywhere, σ = 0)
draws nothing and changes nothing, bit for bit.
"""

from __future__ import annotations

import math

import numpy as np

from uavintercept.compile.jit import kernel, njit
from uavintercept.config.options import TrackFilter
from uavintercept.config.params import GameParams, TeamParams
from uavintercept.rules.sensing.draws import counter_normals, counter_uniform
from uavintercept.state import TeamState


def perfect_sensors(game: GameParams) -> bool:
    """Every sensor of both teams sees every target in its fan at its true position."""
    return all(
        bool(np.all(t.p_detect == 1.0) and np.all(t.p_detect_far == 1.0))
        and bool(np.all(t.noise_km == 0.0))
        for t in (game.defenders, game.attackers)
    )


def perfect_sensing(game: GameParams) -> bool:
    """Perfect sensors, exact tracks and perfect links (SPEC 5(b)): nothing of SPEC 12 plays."""
    return (
        perfect_sensors(game)
        and game.track_filter == TrackFilter.EXACT
        and not (game.comms_limited or game.attackers_comms_range < math.inf)
    )


@njit(cache=True)
def detection_probability(p_near: float, p_far: float, range_km: float, r_km: float) -> float:
    """p(r): ``p_near`` at range 0, ``p_far`` at the fan's range ``range_km``, linear."""
    return p_near + (p_far - p_near) * (r_km / range_km)


@kernel
def thin_episode(
    b: int,
    step: int,
    key: np.uint64,
    kind: int,
    observers: TeamState,
    sensor: TeamParams,
    targets: TeamState,
    seen: np.ndarray,
) -> None:
    """Episode ``b``'s fan detections ``seen[b]`` (P, Q), each kept with its detection
    probability (in place).

    Args:
        b: the episode's row.
        step: the step number (``draws.step_index``).
        key: the episode's sensing key (uint64).
        kind: the draw kind of this team's detections (``draws.DETECT_BY_*``).
        observers: TeamState (B, P, ...) of the observing team.
        sensor: the observers' TeamParams (``p_detect``, ``p_detect_far``, range).
        targets: TeamState (B, Q, ...).
        seen: (B, P, Q) bool, in/out.
    """
    P = seen.shape[1]
    Q = seen.shape[2]
    for p in range(P):
        near, far = sensor.p_detect[p], sensor.p_detect_far[p]
        if near == 1.0 and far == 1.0:
            continue  # a sure sensor draws nothing
        for q in range(Q):
            if seen[b, p, q]:
                dx = targets.pos[b, q, 0] - observers.pos[b, p, 0]
                dy = targets.pos[b, q, 1] - observers.pos[b, p, 1]
                r = math.sqrt(dx * dx + dy * dy)
                prob = detection_probability(near, far, sensor.sensor_range[p], r)
                if not counter_uniform(key, step, kind, p, q) < prob:
                    seen[b, p, q] = False


@njit(cache=True)
def measured(
    key: np.uint64, step: int, kind: int, i: int, j: int, sigma: float, x: float, y: float
) -> tuple[float, float]:
    """Observer ``i``'s measurement (km) of target ``j`` at (x, y): z = x + σ n, n two
    standard normals of the draw ``kind`` (``draws.NOISE_BY_*``); exactly (x, y) for σ = 0."""
    if sigma == 0.0:
        return x, y
    n1, n2 = counter_normals(key, step, kind, i, j)
    return x + sigma * n1, y + sigma * n2
