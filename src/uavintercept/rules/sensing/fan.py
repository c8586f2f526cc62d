"""Fan-sensor detection (SPEC 5(b)): range and bearing test of every observer-target pair."""

from __future__ import annotations

import math

import numpy as np

from uavintercept.compile.jit import kernel, njit
from uavintercept.config.params import TeamParams
from uavintercept.rules.primitives import wrap_angle
from uavintercept.state import TeamState

SURE_COS = 1e-9  # a cosine gap that rounding cannot close (see in_fan)


@njit(cache=True)
def in_fan(
    ox: float,
    oy: float,
    heading: float,
    range_km: float,
    half_angle: float,
    tx: float,
    ty: float,
    memo: np.ndarray,
    cos_half: float,
) -> bool:
    """True when target (tx, ty) is inside the observer's fan; the boundary counts as inside.

    The test is |wrap(atan2(t - o) - heading)| <= half_angle within range. With ``memo`` =
    (heading, cos, sin) of the observer's heading (``geom.cos_sin``; NaN: none) and
    ``cos_half`` = cos(half_angle) (NaN for a half-angle of pi or more), the cosine of the
    angle between the heading and the target, computed from a dot product, decides where
    it is more than ``SURE_COS`` from ``cos_half``: the angle is then more than 1e-9 rad
    from the half-angle (a cosine moves no faster than its angle), far beyond the rounding
    of the atan2 test, which decides every other case, so the answer is the same.
    """
    dx = tx - ox
    dy = ty - oy
    d2 = dx * dx + dy * dy
    if d2 > range_km * range_km:
        return False
    if dx == 0.0 and dy == 0.0:
        return True
    if memo[0] == heading:
        cos_t = (dx * memo[1] + dy * memo[2]) / math.sqrt(d2)
        if cos_t > cos_half + SURE_COS:
            return True
        if cos_t < cos_half - SURE_COS:
            return False
    return abs(wrap_angle(math.atan2(dy, dx) - heading)) <= half_angle


@kernel
def fan_detect_episode(
    b: int,
    observers: TeamState,
    sensor: TeamParams,
    memo: np.ndarray,
    targets: TeamState,
    seen: np.ndarray,
) -> None:
    """Which observers of episode ``b`` see which targets: ``seen[b]`` (P, Q) written where
    True (it holds zeros on entry).

    Args:
        b: the episode's row.
        observers: TeamState (B, P, ...) of the observing team; inactive ones see nothing.
        sensor: the observers' TeamParams (range, half-angle and its cosine per agent).
        memo: (B, P, 3) the observers' ``HeadingMemos`` (NaN rows: the plain test).
        targets: TeamState (B, Q, ...); inactive targets are not seen.
        seen: (B, P, Q) bool, out.
    """
    P = observers.heading.shape[1]
    Q = targets.heading.shape[1]
    for p in range(P):
        if not observers.active[b, p]:
            continue
        for q in range(Q):
            if targets.active[b, q]:
                seen[b, p, q] = in_fan(
                    observers.pos[b, p, 0],
                    observers.pos[b, p, 1],
                    observers.heading[b, p],
                    sensor.sensor_range[p],
                    sensor.sensor_half_angle[p],
                    targets.pos[b, q, 0],
                    targets.pos[b, q, 1],
                    memo[b, p],
                    sensor.sensor_cos_half[p],
                )
