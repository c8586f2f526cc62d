"""Each defender's own picture of the attackers, and the messages in flight (SPEC 12.3-12.4).

Batched buffers, updated in place by ``rules.sensing.pictures``. With perfect links (the
defaults) every picture is the network's track (``TrackState``), copied each step, and no
message is kept; with limited links each defender keeps its own, and a ring of the last
``delay + 1`` steps' sent pictures carries the messages until they arrive.
"""

from __future__ import annotations

from typing import NamedTuple

import numpy as np


class Pictures(NamedTuple):
    """Every defender's picture of every attacker, and the messages in flight.

    Attributes:
        known: (B, N, M) bool, defender i's picture holds attacker j.
        est: (B, N, M, 4) its estimate (x, y, vx, vy), km and km/s, at time ``est_s``.
        cov: (B, N, M, 4, 4) the estimate's covariance (zeros with the exact filter).
        est_s: (B, N, M) time of the estimate, s.
        meas_s: (B, N, M) time of the latest measurement behind it, s (nan: none).
        shared: (B,) bool, every picture is the network's this step (always with perfect
            links; with limited links, when the pictures happen to agree).
        sent_known, sent_est, sent_cov, sent_est_s, sent_meas_s: (B, D + 1, N, M, ...), the
            pictures sent at each of the last D + 1 steps (slot: step mod (D + 1)); D the
            delay in steps; no slot with perfect links.
        delivered: (B, D + 1, N, N) bool, the message from defender k sent at that step
            reaches defender i (``[b, slot, i, k]``: in range and not lost).
    """

    known: np.ndarray
    est: np.ndarray
    cov: np.ndarray
    est_s: np.ndarray
    meas_s: np.ndarray
    shared: np.ndarray
    sent_known: np.ndarray
    sent_est: np.ndarray
    sent_cov: np.ndarray
    sent_est_s: np.ndarray
    sent_meas_s: np.ndarray
    delivered: np.ndarray

    @classmethod
    def empty(cls, B: int, N: int, M: int, slots: int = 0) -> Pictures:
        """Nothing known yet; ``slots`` steps of messages (delay + 1; 0: perfect links)."""
        return cls(
            np.zeros((B, N, M), np.bool_),
            np.zeros((B, N, M, 4)),
            np.zeros((B, N, M, 4, 4)),
            np.full((B, N, M), np.nan),
            np.full((B, N, M), np.nan),
            np.ones(B, np.bool_),
            np.zeros((B, slots, N, M), np.bool_),
            np.zeros((B, slots, N, M, 4)),
            np.zeros((B, slots, N, M, 4, 4)),
            np.full((B, slots, N, M), np.nan),
            np.full((B, slots, N, M), np.nan),
            np.zeros((B, slots, N, N), np.bool_),
        )

    @property
    def nbytes(self) -> int:
        """Bytes held by the arrays."""
        return sum(a.nbytes for a in self)
