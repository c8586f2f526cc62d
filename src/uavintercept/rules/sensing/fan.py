"""Fan-sensor detection (SPEC 5(b)): range and bearing test, every pair, every episode."""

from __future__ import annotations

import math

import numpy as np
from numba import njit, prange

from uavintercept.rules.geom import wrap_angle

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


def cos_half_angles(half_angle: np.ndarray) -> np.ndarray:
    """cos(half_angle) for :func:`in_fan`: NaN where the half-angle is pi or more."""
    half_angle = np.asarray(half_angle, np.float64)
    return np.where(half_angle < math.pi, np.cos(half_angle), np.nan)


@njit(cache=True, parallel=True)
def fan_detect_batch(
    obs_pos: np.ndarray,
    obs_heading: np.ndarray,
    obs_active: np.ndarray,
    obs_range: np.ndarray,
    obs_half_angle: np.ndarray,
    tgt_pos: np.ndarray,
    tgt_active: np.ndarray,
    skip: np.ndarray,
) -> np.ndarray:
    """Which observers see which targets.

    Args:
        obs_pos: (B, P, 2) observer positions, km.
        obs_heading: (B, P) observer headings, rad.
        obs_active: (B, P) bool.
        obs_range: (P,) fan ranges, km.
        obs_half_angle: (P,) fan half-angles, rad.
        tgt_pos: (B, Q, 2) target positions, km.
        tgt_active: (B, Q) bool.
        skip: (B,) bool; skipped episodes report no detection.

    Returns:
        (B, P, Q) bool, True where observer p sees target q.
    """
    B, P = obs_heading.shape
    Q = tgt_pos.shape[1]
    seen = np.zeros((B, P, Q), dtype=np.bool_)
    no_memo = np.full((B, P, 3), np.nan)  # (the loop keeps no memo: the plain test)
    no_cos = np.full(P, np.nan)
    for pb in prange(B):
        b = np.int64(pb)  # (prange's index is uint64 in the gufunc: one helper signature)
        if not skip[b]:
            fan_detect_episode(
                b, obs_pos, obs_heading, obs_active, obs_range, obs_half_angle, tgt_pos,
                tgt_active, seen, no_memo, no_cos,
            )  # fmt: skip
    return seen


@njit(cache=True, _nrt=False, forceinline=True)
def fan_detect_episode(
    b: int,
    obs_pos: np.ndarray,
    obs_heading: np.ndarray,
    obs_active: np.ndarray,
    obs_range: np.ndarray,
    obs_half_angle: np.ndarray,
    tgt_pos: np.ndarray,
    tgt_active: np.ndarray,
    seen: np.ndarray,
    memo: np.ndarray,
    cos_half: np.ndarray,
) -> None:
    """Row ``b`` of :func:`fan_detect_batch`, written into ``seen`` (B, P, Q) (zeros in).

    ``memo`` (B, P, 3) and ``cos_half`` (P,) feed :func:`in_fan` (a NaN memo: the
    plain test).
    """
    P = obs_heading.shape[1]
    Q = tgt_pos.shape[1]
    for p in range(P):
        if not obs_active[b, p]:
            continue
        for q in range(Q):
            if tgt_active[b, q]:
                seen[b, p, q] = in_fan(
                    obs_pos[b, p, 0],
                    obs_pos[b, p, 1],
                    obs_heading[b, p],
                    obs_range[p],
                    obs_half_angle[p],
                    tgt_pos[b, q, 0],
                    tgt_pos[b, q, 1],
                    memo[b, p],
                    cos_half[p],
                )
