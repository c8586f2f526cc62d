"""Constant-speed, heading-rate-limited motion inside the convex region (SPEC §0, 1(c)-12)."""

from __future__ import annotations

import math

import numpy as np
from numba import njit, prange

from uavintercept.jit import PRANGE_ONLY
from uavintercept.rules.geom import point_in_convex, wrap_angle
from uavintercept.rules.voronoi.polygon import project_into

BOUNDARY_CLAMP = 0
BOUNDARY_FORBID = 1
FORBID_SAMPLES = 32  # candidate headings per side tried by the "forbid" boundary rule


@njit(cache=True)
def turn_toward(heading: float, desired: float, max_step: float) -> float:
    """SPEC §0 step 3: theta + clip(wrap(theta* - theta), -max_step, +max_step), wrapped.

    An error of exactly +-pi turns counter-clockwise (``wrap_angle`` maps -pi to +pi).
    """
    err = wrap_angle(desired - heading)
    if err > max_step:
        err = max_step
    elif err < -max_step:
        err = -max_step
    return wrap_angle(heading + err)


@njit(cache=True)
def _forbid_heading(
    x: float,
    y: float,
    heading: float,
    new_heading: float,
    max_step: float,
    step_km: float,
    region: np.ndarray,
) -> float:
    """The reachable heading nearest ``new_heading`` whose next position stays in the region."""
    span = min(max_step, math.pi)
    for k in range(2 * FORBID_SAMPLES + 1):
        # try offsets 0, +s, -s, +2s, -2s, ... from the wished heading, within reach
        off = ((k + 1) // 2) * (span / FORBID_SAMPLES) * (1.0 if k % 2 == 1 else -1.0)
        cand = wrap_angle(new_heading + off)
        if abs(wrap_angle(cand - heading)) > span + 1e-12:
            continue
        if point_in_convex(x + step_km * math.cos(cand), y + step_km * math.sin(cand), region, 0.0):
            return cand
    return new_heading


@njit(cache=True, parallel=True)
def move_batch(
    pos: np.ndarray,
    heading: np.ndarray,
    active: np.ndarray,
    desired: np.ndarray,
    speed: np.ndarray,
    turn_step: np.ndarray,
    dt: float,
    region: np.ndarray,
    boundary: int,
    skip: np.ndarray,
) -> tuple[np.ndarray, np.ndarray]:
    """Turn toward the desired headings, then advance one step (SPEC §0 steps 3-4).

    Args:
        pos: (B, N, 2) positions, km.
        heading: (B, N) headings, rad.
        active: (B, N) bool; inactive agents do not move.
        desired: (B, N) desired headings theta*, rad.
        speed: (N,) km/s.
        turn_step: (N,) largest heading change per step, rad (may be inf).
        dt: time step, s.
        region: (K, 2) convex CCW region, km.
        boundary: BOUNDARY_CLAMP (project onto the region) or BOUNDARY_FORBID (refuse
            headings that leave it, then clamp if no reachable heading stays inside).
        skip: (B,) bool; skipped (finished) episodes are copied unchanged.

    Returns:
        New positions (B, N, 2) and headings (B, N).
    """
    new_pos = pos.copy()
    new_heading = heading.copy()
    trig = np.empty((heading.shape[0], heading.shape[1], 3))  # (not kept by the loop)
    for pb in prange(heading.shape[0]):
        b = np.int64(pb)  # (prange's index is uint64 in the gufunc: one helper signature)
        if not skip[b]:
            move_episode(
                b, pos, heading, active, desired, speed, turn_step, dt, region, boundary,
                new_pos, new_heading, trig,
            )  # fmt: skip
    return new_pos, new_heading


@njit(cache=True, _nrt=False, forceinline=True)
def move_episode(
    b: int,
    pos: np.ndarray,
    heading: np.ndarray,
    active: np.ndarray,
    desired: np.ndarray,
    speed: np.ndarray,
    turn_step: np.ndarray,
    dt: float,
    region: np.ndarray,
    boundary: int,
    new_pos: np.ndarray,
    new_heading: np.ndarray,
    trig: np.ndarray,
) -> None:
    """Episode ``b`` of :func:`move_batch`, written into ``new_pos`` and ``new_heading``.

    ``trig`` (B, P, 3), out: (new heading, its cosine, its sine) of each agent that moved,
    for ``geom.cos_sin`` next step.
    """
    for i in range(heading.shape[1]):
        if not active[b, i]:
            continue
        th = turn_toward(heading[b, i], desired[b, i], turn_step[i])
        step_km = speed[i] * dt
        x = pos[b, i, 0]
        y = pos[b, i, 1]
        if boundary == BOUNDARY_FORBID:
            th = _forbid_heading(x, y, heading[b, i], th, turn_step[i], step_km, region)
        c, s = math.cos(th), math.sin(th)
        nx, ny = project_into(x + step_km * c, y + step_km * s, region)
        new_pos[b, i, 0] = nx
        new_pos[b, i, 1] = ny
        new_heading[b, i] = th
        trig[b, i, 0], trig[b, i, 1], trig[b, i, 2] = th, c, s


@njit(cache=True, parallel=PRANGE_ONLY)
def move_teams_batch(
    def_pos, def_heading, def_active, def_desired, def_speed, def_turn_step,
    att_pos, att_heading, att_active, att_desired, att_speed, att_turn_step,
    dt, region, boundary, skip,
) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:  # fmt: skip
    """:func:`move_batch` of the defenders and of the attackers in one pass over the episodes.

    Returns:
        The defenders' new positions and headings, then the attackers'.
    """
    d_pos = def_pos.copy()
    d_heading = def_heading.copy()
    a_pos = att_pos.copy()
    a_heading = att_heading.copy()
    B = def_heading.shape[0]
    d_trig = np.empty((B, def_heading.shape[1], 3))  # (not kept by the loop)
    a_trig = np.empty((B, att_heading.shape[1], 3))
    for pb in prange(B):
        b = np.int64(pb)  # (prange's index is uint64 in the gufunc: one helper signature)
        if skip[b]:
            continue
        move_episode(
            b, def_pos, def_heading, def_active, def_desired, def_speed, def_turn_step, dt,
            region, boundary, d_pos, d_heading, d_trig,
        )  # fmt: skip
        move_episode(
            b, att_pos, att_heading, att_active, att_desired, att_speed, att_turn_step, dt,
            region, boundary, a_pos, a_heading, a_trig,
        )  # fmt: skip
    return d_pos, d_heading, a_pos, a_heading
