"""A batch of the capture and breach tests of one step (the resolution kernel's oracle)."""

from __future__ import annotations

import numpy as np
from numba import njit, prange

from uavintercept.rules.capture.segment import attacker_events


@njit(cache=True, parallel=True)
def step_events_batch(
    att_pos0: np.ndarray,
    att_pos1: np.ndarray,
    att_active: np.ndarray,
    def_pos0: np.ndarray,
    def_pos1: np.ndarray,
    def_active: np.ndarray,
    capture_radius: float,
    center: np.ndarray,
    area_radius: float,
    skip: np.ndarray,
) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Capture and breach fractions of the step for every active attacker.

    Args:
        att_pos0, att_pos1: (B, M, 2) attacker positions at the start and end of the step, km.
        att_active: (B, M) bool.
        def_pos0, def_pos1: (B, N, 2) defender positions at the start and end of the step, km.
        def_active: (B, N) bool.
        capture_radius: r_c, km.
        center: (2,) centre O of the protected area, km.
        area_radius: R_E, km.
        skip: (B,) bool.

    Returns:
        capture_s (B, M): first fraction of the step with some defender within r_c (inf: none);
        capturer (B, M) int64: that defender (-1: none; the lowest index on an exact tie);
        breach_s (B, M): first fraction with the attacker within R_E of O (inf: none).
    """
    B, M = att_active.shape
    capture_s = np.full((B, M), np.inf)
    capturer = np.full((B, M), -1, dtype=np.int64)
    breach_s = np.full((B, M), np.inf)
    for pb in prange(B):
        b = np.int64(pb)  # (prange's index is uint64 in the gufunc: one helper signature)
        if skip[b]:
            continue
        for j in range(M):
            if att_active[b, j]:
                capture_s[b, j], capturer[b, j], breach_s[b, j] = attacker_events(
                    b, j, att_pos0, att_pos1, def_pos0, def_pos1, def_active, capture_radius,
                    center, area_radius,
                )  # fmt: skip
    return capture_s, capturer, breach_s
