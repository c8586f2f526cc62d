"""Sub-step event tests (SPEC 6(b)): first time within a step that a distance reaches a radius."""

from __future__ import annotations

import math

import numpy as np

from uavintercept.compile.jit import njit


@njit(cache=True)
def first_contact(r0x: float, r0y: float, drx: float, dry: float, radius: float) -> float:
    """First s in [0, 1] with |r0 + s dr| <= radius, or inf if the segment never gets there.

    Straight-line relative motion within a step (SPEC 6(b) capture test).
    """
    c = r0x * r0x + r0y * r0y - radius * radius
    if c <= 0.0:
        return 0.0
    a = drx * drx + dry * dry
    if a == 0.0:
        return math.inf
    half_b = r0x * drx + r0y * dry
    if half_b >= 0.0:  # not closing at the start; a convex distance never comes back
        return math.inf
    disc = half_b * half_b - a * c
    if disc < 0.0:
        return math.inf
    # numerically stable smaller root of a s^2 + 2 half_b s + c = 0
    s = c / (-half_b + math.sqrt(disc))
    return s if s <= 1.0 else math.inf


@njit(cache=True)
def attacker_events(
    b: int,
    j: int,
    att_pos0: np.ndarray,
    att_pos1: np.ndarray,
    def_pos0: np.ndarray,
    def_pos1: np.ndarray,
    def_active: np.ndarray,
    capture_radius: float,
    center: np.ndarray,
    area_radius: float,
) -> tuple[float, int, float]:
    """When, within the step, active attacker j of episode b is first captured or breaches.

    Args:
        b, j: the episode's row and the attacker.
        att_pos0, att_pos1: (B, M, 2) attacker positions at the start and end of the step, km.
        def_pos0, def_pos1: (B, N, 2) defender positions at the start and end of the step, km.
        def_active: (B, N) bool; inactive defenders capture nothing.
        capture_radius: r_c, km.
        center: (2,) centre O of the protected area, km.
        area_radius: R_E, km.

    Returns:
        (capture_s, capturer, breach_s): the first fraction of the step with some defender
        within r_c (inf: none), that defender (-1: none; the lowest index on an exact
        tie), and the first fraction with the attacker within R_E of O (inf: none).
    """
    N = def_active.shape[1]
    ax0 = att_pos0[b, j, 0]
    ay0 = att_pos0[b, j, 1]
    dax = att_pos1[b, j, 0] - ax0
    day = att_pos1[b, j, 1] - ay0
    breach = first_contact(ax0 - center[0], ay0 - center[1], dax, day, area_radius)
    capture = math.inf
    who = -1
    for i in range(N):
        if not def_active[b, i]:
            continue
        s = first_contact(
            def_pos0[b, i, 0] - ax0,
            def_pos0[b, i, 1] - ay0,
            def_pos1[b, i, 0] - def_pos0[b, i, 0] - dax,
            def_pos1[b, i, 1] - def_pos0[b, i, 1] - day,
            capture_radius,
        )
        if s < capture:
            capture = s
            who = i
    return capture, who, breach
