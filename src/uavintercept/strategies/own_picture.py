"""Strategies acting per defender on its own picture (SPEC 12.3-12.4).

With perfect links every picture is the network's (``DefenderView.pictures_shared``) and a
strategy plans once on the network fields, as in 5(b). With limited links the pictures may
differ: a defence that plans for the whole team (the Voronoi roles) is then planned once per
distinct picture, each defender flying its own part of the plan made on its own picture
(:func:`load_picture` writes defender i's picture into a view of the network's shape, so the
same kernels plan on it). A defender whose picture holds no attacker keeps searching.
"""

from __future__ import annotations

import math
from typing import NamedTuple

import numpy as np

from uavintercept.compile.jit import njit
from uavintercept.state import DefenderView


class PictureScratch(NamedTuple):
    """One thread's scratch for planning on pictures, (B, ...) each.

    Attributes:
        tracked, pos, heading: (B, M), (B, M, 2), (B, M): the picture planned on, in the
            network fields' shapes.
        leader: (B, N) int64, the lowest-numbered defender with the same picture.
        heading_out: (B, N) the plan's headings, rad.
        role, target: (B, N) int8 and int64, each defender's own part of its plan.
    """

    tracked: np.ndarray
    pos: np.ndarray
    heading: np.ndarray
    leader: np.ndarray
    heading_out: np.ndarray
    role: np.ndarray
    target: np.ndarray

    @classmethod
    def empty(cls, batch: int, N: int, M: int) -> PictureScratch:
        """Scratch for ``batch`` episodes of N defenders and M attackers."""
        return cls(
            np.zeros((batch, M), np.bool_),
            np.zeros((batch, M, 2)),
            np.zeros((batch, M)),
            np.zeros((batch, N), np.int64),
            np.zeros((batch, N)),
            np.zeros((batch, N), np.int8),
            np.zeros((batch, N), np.int64),
        )


@njit(cache=True)
def picture_view(view: DefenderView, ps: PictureScratch) -> DefenderView:
    """``view`` with its network fields read from ``ps`` (a picture loaded by
    :func:`load_picture`)."""
    return DefenderView(
        view.own, view.heading_memo, view.time_s, view.done, ps.tracked, ps.pos, ps.heading,
        view.first_detector, view.seen, view.own_tracked, view.own_target_pos,
        view.own_target_vel, view.own_target_cov, view.pictures_shared,
    )  # fmt: skip


@njit(cache=True)
def load_picture(b: int, i: int, view: DefenderView, ps: PictureScratch) -> None:
    """Defender ``i``'s picture of episode ``b`` into ``ps`` row ``b`` (heading from the
    estimated velocity)."""
    for j in range(view.own_tracked.shape[2]):
        ps.tracked[b, j] = view.own_tracked[b, i, j]
        ps.pos[b, j, 0] = view.own_target_pos[b, i, j, 0]
        ps.pos[b, j, 1] = view.own_target_pos[b, i, j, 1]
        vel = view.own_target_vel[b, i, j]
        ps.heading[b, j] = math.atan2(vel[1], vel[0])


@njit(cache=True)
def same_picture(b: int, i: int, k: int, view: DefenderView) -> bool:
    """Defenders ``i`` and ``k`` of episode ``b`` hold the same picture."""
    for j in range(view.own_tracked.shape[2]):
        if view.own_tracked[b, i, j] != view.own_tracked[b, k, j]:
            return False
        if view.own_tracked[b, i, j]:
            for c in range(2):
                if view.own_target_pos[b, i, j, c] != view.own_target_pos[b, k, j, c]:
                    return False
                if view.own_target_vel[b, i, j, c] != view.own_target_vel[b, k, j, c]:
                    return False
    return True


@njit(cache=True)
def group_by_picture(b: int, view: DefenderView, leader: np.ndarray) -> None:
    """``leader[b, i]``: the lowest-numbered defender whose picture is defender i's."""
    N = leader.shape[1]
    for i in range(N):
        leader[b, i] = i
        for k in range(i):
            if leader[b, k] == k and same_picture(b, i, k, view):
                leader[b, i] = k
                break
