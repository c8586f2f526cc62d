"""The limit proxy of ``uavintercept bench``: bare kinematics with pure pursuit, the whole
rollout fused in one Numba kernel (no sensing, no strategies, no Python per step).
"""

from __future__ import annotations

import math

import numpy as np
from numba import njit, prange

from uavintercept.rules.capture.segment import first_contact
from uavintercept.rules.motion import turn_toward
from uavintercept.rules.voronoi.polygon import project_into


@njit(cache=True, parallel=True)
def pursuit_rollout(
    def_pos: np.ndarray,
    def_heading: np.ndarray,
    att_pos: np.ndarray,
    att_heading: np.ndarray,
    def_speed: np.ndarray,
    def_turn: np.ndarray,
    att_speed: np.ndarray,
    att_turn: np.ndarray,
    dt: float,
    steps: int,
    region: np.ndarray,
    center: np.ndarray,
    area_radius: float,
    capture_radius: float,
) -> np.ndarray:
    """The limit proxy: every episode played to its end in one fused loop.

    Defenders fly at the nearest active attacker, attackers at O, with the game's turn limit,
    region clamp and segment capture / breach tests; an episode ends when every attacker is
    captured, on a breach, or after ``steps``. Positions and headings are updated in place.

    Returns:
        (B,) steps played per episode.
    """
    B, N = def_heading.shape
    M = att_heading.shape[1]
    played = np.zeros(B, np.int64)
    for b in prange(B):
        active = np.ones(M, np.bool_)
        old_d = np.empty((N, 2))
        old_a = np.empty((M, 2))
        for step in range(steps):
            for i in range(N):  # pure pursuit of the nearest active attacker
                best, target = np.inf, -1
                for j in range(M):
                    if active[j]:
                        gx = att_pos[b, j, 0] - def_pos[b, i, 0]
                        gy = att_pos[b, j, 1] - def_pos[b, i, 1]
                        d = math.hypot(gx, gy)
                        if d < best:
                            best, target = d, j
                want = def_heading[b, i]
                if target >= 0:
                    want = math.atan2(
                        att_pos[b, target, 1] - def_pos[b, i, 1],
                        att_pos[b, target, 0] - def_pos[b, i, 0],
                    )
                th = turn_toward(def_heading[b, i], want, def_turn[i])
                old_d[i, 0], old_d[i, 1] = def_pos[b, i, 0], def_pos[b, i, 1]
                x = def_pos[b, i, 0] + def_speed[i] * dt * math.cos(th)
                y = def_pos[b, i, 1] + def_speed[i] * dt * math.sin(th)
                def_pos[b, i, 0], def_pos[b, i, 1] = project_into(x, y, region)
                def_heading[b, i] = th
            for j in range(M):  # straight at O
                old_a[j, 0], old_a[j, 1] = att_pos[b, j, 0], att_pos[b, j, 1]
                if not active[j]:
                    continue
                want = math.atan2(center[1] - att_pos[b, j, 1], center[0] - att_pos[b, j, 0])
                th = turn_toward(att_heading[b, j], want, att_turn[j])
                x = att_pos[b, j, 0] + att_speed[j] * dt * math.cos(th)
                y = att_pos[b, j, 1] + att_speed[j] * dt * math.sin(th)
                att_pos[b, j, 0], att_pos[b, j, 1] = project_into(x, y, region)
                att_heading[b, j] = th
            breached = False
            left = 0
            for j in range(M):  # events on the segment of the step
                if not active[j]:
                    continue
                dax = att_pos[b, j, 0] - old_a[j, 0]
                day = att_pos[b, j, 1] - old_a[j, 1]
                for i in range(N):
                    s = first_contact(
                        old_d[i, 0] - old_a[j, 0],
                        old_d[i, 1] - old_a[j, 1],
                        def_pos[b, i, 0] - old_d[i, 0] - dax,
                        def_pos[b, i, 1] - old_d[i, 1] - day,
                        capture_radius,
                    )
                    if s < math.inf:
                        active[j] = False
                if active[j]:
                    s = first_contact(
                        old_a[j, 0] - center[0], old_a[j, 1] - center[1], dax, day, area_radius
                    )
                    breached = breached or s < math.inf
                    left += 1
            played[b] = step + 1
            if breached or left == 0:
                break
    return played
