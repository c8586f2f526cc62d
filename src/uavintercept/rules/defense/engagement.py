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
    engaged = np.zeros(tracked.shape[0], np.bool_)
    for b in range(tracked.shape[0]):
        engaged[b] = engaged_episode(b, tracked, done[b])
    resume = was_engaged & ~engaged
    searching = ~engaged & ~done
    return engaged, resume, searching, ~engaged, done & was_done


@njit(cache=True, _nrt=False, forceinline=True)
def engaged_episode(b: int, tracked: np.ndarray, done: bool) -> bool:
    """Episode ``b`` defends: some attacker is tracked and the episode has not ended."""
    engaged = False
    for j in range(tracked.shape[1]):
        engaged = engaged or tracked[b, j]
    return engaged and not done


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
    heading = np.empty_like(desired)
    recorded = np.empty_like(area)
    for b in range(tracked.shape[0]):
        combine_episode(
            b, engaged[b], tracked, desired, wish, area, prev_area, area_steps,
            area_growth_steps, heading, recorded,
        )  # fmt: skip
    return heading, recorded


@njit(cache=True, _nrt=False, forceinline=True)
def combine_episode(
    b: int,
    engaged: bool,
    tracked: np.ndarray,
    desired: np.ndarray,
    wish: np.ndarray,
    area: np.ndarray,
    prev_area: np.ndarray,
    area_steps: np.ndarray,
    area_growth_steps: np.ndarray,
    heading: np.ndarray,
    recorded: np.ndarray,
) -> None:
    """Row ``b`` of :func:`combine_batch`: ``heading[b]`` and ``recorded[b]`` written.

    ``recorded`` may be ``prev_area`` itself (each entry is read before it is written).
    """
    M = tracked.shape[1]
    both = False
    grew = False
    for j in range(M):
        a = area[b, j] if tracked[b, j] and engaged else np.nan
        prev = prev_area[b, j]
        recorded[b, j] = a
        if not math.isnan(a) and not math.isnan(prev):
            both = True
            grew = grew or a > prev * (1 + 1e-9)
    area_steps[b] += both
    area_growth_steps[b] += grew
    for i in range(desired.shape[1]):
        heading[b, i] = desired[b, i] if engaged else wish[b, i]
