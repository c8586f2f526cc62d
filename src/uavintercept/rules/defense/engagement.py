"""Which episodes defend and which search, and the merge of their headings (SPEC 2.6, 4.4)."""

from __future__ import annotations

import math

import numpy as np

from uavintercept.compile.jit import kernel


@kernel
def engaged_episode(b: int, tracked: np.ndarray) -> bool:
    """Episode ``b`` defends: some attacker is tracked (``tracked`` (B, M) bool)."""
    engaged = False
    for j in range(tracked.shape[1]):
        engaged = engaged or tracked[b, j]
    return engaged


@kernel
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
    """Episode ``b``'s headings: the defence's where engaged, the search's elsewhere; and
    the cell-area record (SPEC 2.2 under turn limits).

    Args:
        b: the episode's row; engaged: some attacker is tracked.
        tracked: (B, M) bool.
        desired, wish: (B, N) the defence and the search headings, rad.
        area: (B, M) cell areas on the tracks, km^2; prev_area: (B, M) last step's record.
        area_steps, area_growth_steps: (B,) int64, in/out: steps with a recorded cell area
            at both ends, and those in which some attacker's area grew.
        heading: (B, N) out; recorded: (B, M) out, nan where not tracked or not engaged
            (it may be ``prev_area`` itself: each entry is read before it is written).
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
