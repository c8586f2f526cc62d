"""Predicted interception (SPEC 11.2): each defender's intercept time of each attacker, each
attacker's time to breach, and dominance.

For defender i at p (speed v, heading theta, turn rate omega) against attacker j at q moving
with velocity u: the intercept time is the smallest t >= 0 with |q + u t - p| = v t + r_c
(a quadratic in t; +inf without a root >= 0) plus the turn |wrap(phi - theta)| / omega
toward the intercept point's bearing phi; the time to breach is (|q - O| - R_E) / |u| (+inf
for an attacker at rest); i dominates j when its intercept time is below j's time to breach.
A prediction only: turn limits void any guarantee (SPEC 11.2).
"""

from __future__ import annotations

import math

from uavintercept.compile.jit import njit
from uavintercept.rules.primitives import wrap_angle


@njit(cache=True)
def intercept_time(
    px: float,
    py: float,
    speed: float,
    heading: float,
    turn_rate: float,
    qx: float,
    qy: float,
    ux: float,
    uy: float,
    capture_radius: float,
) -> float:
    """tau_ij, s: the earliest time defender (px, py) at ``speed`` km/s reaches within
    ``capture_radius`` km of an attacker at (qx, qy) moving at (ux, uy) km/s, plus the time
    to turn (``turn_rate`` rad/s; inf: none) toward the meeting point; inf if it never does."""
    dx, dy = qx - px, qy - py
    c = dx * dx + dy * dy - capture_radius * capture_radius
    if c <= 0.0:
        return 0.0  # within the capture radius already
    a = ux * ux + uy * uy - speed * speed
    h = dx * ux + dy * uy - speed * capture_radius  # (half the linear coefficient)
    if abs(a) < 1e-12 * max(speed * speed, 1e-300):  # equal speeds: 2 h t + c = 0
        t = -c / (2.0 * h) if h < 0.0 else math.inf
    else:
        disc = h * h - a * c
        if disc < 0.0:
            return math.inf
        root = math.sqrt(disc)
        t1, t2 = (-h - root) / a, (-h + root) / a
        lo, hi = min(t1, t2), max(t1, t2)
        t = lo if lo >= 0.0 else hi if hi >= 0.0 else math.inf
    if not math.isfinite(t):
        return math.inf
    mx, my = qx + ux * t - px, qy + uy * t - py
    turn = 0.0
    if mx * mx + my * my > 0.0 and turn_rate < math.inf:
        turn = abs(wrap_angle(math.atan2(my, mx) - heading)) / turn_rate
    return t + turn


@njit(cache=True)
def breach_time(qx: float, qy: float, ux: float, uy: float, cx: float, cy: float, radius: float):
    """T_j, s: the time an attacker at (qx, qy) flying straight at O = (cx, cy) at its speed
    |(ux, uy)| km/s needs to reach the protected area of ``radius`` km (0 inside; inf at
    rest)."""
    gap = math.hypot(qx - cx, qy - cy) - radius
    if gap <= 0.0:
        return 0.0
    speed = math.hypot(ux, uy)
    return gap / speed if speed > 0.0 else math.inf
