"""Constant-speed, heading-rate-limited motion inside the convex region (SPEC §0, 1(c)-12)."""

from __future__ import annotations

import math

import numpy as np

from uavintercept.compile.jit import kernel, njit
from uavintercept.config.options import Boundary
from uavintercept.config.params import GameParams, TeamParams
from uavintercept.rules.primitives import point_in_convex, wrap_angle
from uavintercept.rules.voronoi.polygon import project_into
from uavintercept.state import TeamState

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


@kernel
def move_episode(
    b: int,
    game: GameParams,
    team: TeamState,
    params: TeamParams,
    desired: np.ndarray,
    moved: TeamState,
    memo: np.ndarray,
) -> None:
    """Episode ``b``'s team turns toward its desired headings, then advances one step
    (SPEC §0 steps 3-4); inactive agents stay where they are.

    Args:
        b: the episode's row.
        game: the compiled scenario (dt, region, boundary rule: ``clamp`` projects onto the
            region, ``forbid`` refuses headings that leave it, then clamps if no reachable
            heading stays inside).
        team: the team at time t, TeamState (B, P, ...).
        params: its TeamParams (speeds km/s, turn steps rad).
        desired: (B, P) desired headings theta*, rad.
        moved: TeamState written at row ``b`` (positions and headings after the move; may
            be ``team`` itself: each agent is read before it is written).
        memo: (B, P, 3) ``HeadingMemos`` rows, out: (new heading, cos, sin) of each agent
            that moved.
    """
    for i in range(team.heading.shape[1]):
        x = team.pos[b, i, 0]
        y = team.pos[b, i, 1]
        if not team.active[b, i]:
            moved.pos[b, i, 0] = x
            moved.pos[b, i, 1] = y
            moved.heading[b, i] = team.heading[b, i]
            continue
        th = turn_toward(team.heading[b, i], desired[b, i], params.turn_step[i])
        step_km = params.speed[i] * game.dt
        if game.boundary == Boundary.FORBID:
            th = _forbid_heading(
                x, y, team.heading[b, i], th, params.turn_step[i], step_km, game.region
            )
        c, s = math.cos(th), math.sin(th)
        nx, ny = project_into(x + step_km * c, y + step_km * s, game.region)
        moved.pos[b, i, 0] = nx
        moved.pos[b, i, 1] = ny
        moved.heading[b, i] = th
        memo[b, i, 0], memo[b, i, 1], memo[b, i, 2] = th, c, s
