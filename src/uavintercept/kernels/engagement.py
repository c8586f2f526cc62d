"""Which episodes defend and which search, and the merge of their headings (SPEC 2.6, 4.4)."""

from __future__ import annotations

import math

import numpy as np
from numba import njit


@njit(cache=True)
def engagement_batch(
    tracked: np.ndarray, done: np.ndarray, was_engaged: np.ndarray, was_done: np.ndarray
) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
    """Which episodes defend, search, or go back to searching (SPEC 2.6, 4.4).

    Args:
        tracked: (B, M) bool, the network tracks attacker j.
        done: (B,) bool, finished episodes.
        was_engaged, was_done: (B,) bool, the episode defended / had ended at the previous
            step.

    Returns:
        engaged (some attacker tracked, not done), resume (a lost track: back to the
        nearest waypoint), searching (not engaged, not done), idle (not engaged), frozen
        (ended before the previous step: see ``defense_batch``), all (B,).
    """
    B, M = tracked.shape
    engaged = np.zeros(B, np.bool_)
    for b in range(B):
        for j in range(M):
            engaged[b] = engaged[b] or tracked[b, j]
        engaged[b] = engaged[b] and not done[b]
    resume = was_engaged & ~engaged
    searching = ~engaged & ~done
    return engaged, resume, searching, ~engaged, done & was_done


@njit(cache=True)
def combine_batch(
    engaged: np.ndarray,
    tracked: np.ndarray,
    desired: np.ndarray,
    wish: np.ndarray,
    area: np.ndarray,
    prev_area: np.ndarray,
    area_steps: np.ndarray,
    area_growth_steps: np.ndarray,
) -> tuple[np.ndarray, np.ndarray]:
    """Defence headings where engaged, search headings elsewhere; the cell-area record.

    Args:
        engaged: (B,) bool; tracked: (B, M) bool.
        desired, wish: (B, N) the defence and the search headings, rad.
        area: (B, M) cell areas on the tracks, km^2; prev_area: (B, M) last step's record.
        area_steps, area_growth_steps: (B,) int64, in/out: steps with a recorded cell area
            at both ends, and those in which some attacker's area grew (SPEC 2.2).

    Returns:
        headings (B, N) and the recorded areas (B, M) (nan where not tracked or not engaged).
    """
    B, M = tracked.shape
    N = desired.shape[1]
    heading = np.empty_like(desired)
    recorded = np.empty_like(area)
    for b in range(B):
        both = False
        grew = False
        for j in range(M):
            a = area[b, j] if tracked[b, j] and engaged[b] else np.nan
            recorded[b, j] = a
            prev = prev_area[b, j]
            if not math.isnan(a) and not math.isnan(prev):
                both = True
                grew = grew or a > prev * (1 + 1e-9)
        area_steps[b] += both
        area_growth_steps[b] += grew
        for i in range(N):
            heading[b, i] = desired[b, i] if engaged[b] else wish[b, i]
    return heading, recorded
