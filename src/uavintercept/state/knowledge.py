"""What each side knows (SPEC 5(b)): this step's detections, the defenders' shared tracks and
the attackers' known sets. Batched buffers, updated in place by ``rules.sensing.tracks``."""

from __future__ import annotations

from typing import NamedTuple

import numpy as np


class Detections(NamedTuple):
    """One step's detections: ``by_defenders`` (B, N, M), ``by_attackers`` (B, M, N) bool,
    and ``key`` (B,) uint64, each episode's sensing stream (SPEC 12.1): the detection draws
    and the measurement noise of a step are counter-based functions of it
    (``rules.sensing.draws``), so they depend on the episode alone."""

    by_defenders: np.ndarray
    by_attackers: np.ndarray
    key: np.ndarray

    @classmethod
    def empty(cls, B: int, N: int, M: int, key: np.ndarray | None = None) -> Detections:
        """Nobody sees anybody; ``key`` (B,) uint64 (default zeros: for perfect sensors,
        which draw nothing)."""
        key = np.zeros(B, np.uint64) if key is None else np.array(key, np.uint64, order="C")
        if key.shape != (B,):
            raise ValueError(f"expected {B} sensing keys, got shape {key.shape}")
        return cls(np.zeros((B, N, M), np.bool_), np.zeros((B, M, N), np.bool_), key)


class TrackState(NamedTuple):
    """The defenders' shared tracks of the attackers (SPEC 5(b)).

    Attributes:
        tracked: (B, M) bool, the network holds a track of attacker j.
        pos, heading: (B, M, 2) km, (B, M) rad: the track (valid where tracked).
        last_seen_s: (B, M) last time some defender saw j, s (nan: never).
        first_s: (B, M) first detection time t_det,D of j, s (nan: not yet).
        first_detector: (B, M) int64, the nearest defender among j's first detectors (-1).
        pair_first_s: (B, N, M) first time defender i saw attacker j, s (nan: never).
        est: (B, M, 4) the Kalman filter's mean (x, y, vx, vy), km and km/s (SPEC 12.2;
            with ``tracking.filter = "kalman"`` only).
        cov: (B, M, 4, 4) its covariance, km^2, km^2/s, km^2/s^2.
        est_s: (B, M) time of the estimate, s (nan: no filter running for j).
    """

    tracked: np.ndarray
    pos: np.ndarray
    heading: np.ndarray
    last_seen_s: np.ndarray
    first_s: np.ndarray
    first_detector: np.ndarray
    pair_first_s: np.ndarray
    est: np.ndarray
    cov: np.ndarray
    est_s: np.ndarray

    @classmethod
    def empty(cls, B: int, N: int, M: int) -> TrackState:
        """No attacker detected yet."""
        nan = np.full((B, M), np.nan)
        return cls(
            np.zeros((B, M), np.bool_),
            np.zeros((B, M, 2)),
            np.zeros((B, M)),
            nan.copy(),
            nan.copy(),
            np.full((B, M), -1, np.int64),
            np.full((B, N, M), np.nan),
            np.zeros((B, M, 4)),
            np.zeros((B, M, 4, 4)),
            nan.copy(),
        )


class AttackerKnowledge(NamedTuple):
    """The attackers' known sets K_j and their estimates of the defenders (SPEC 5(b)).

    Attributes:
        known: (B, M, N) bool, defender i is in attacker j's known set.
        pos, heading: (B, M, N, 2) km, (B, M, N) rad: j's estimate of defender i.
        memo: (B, M, N, 3) a ``HeadingMemos`` row for each estimated heading (NaN: none).
        seen_pos, seen_heading, seen_s: (B, M, N, 2), (B, M, N), (B, M, N): the last
            observation (position, estimated heading, time; nan time: never).
        pair_first_s: (B, M, N) first time attacker j itself saw defender i, s.
    """

    known: np.ndarray
    pos: np.ndarray
    heading: np.ndarray
    memo: np.ndarray
    seen_pos: np.ndarray
    seen_heading: np.ndarray
    seen_s: np.ndarray
    pair_first_s: np.ndarray

    @classmethod
    def empty(cls, B: int, M: int, N: int) -> AttackerKnowledge:
        """No defender seen yet."""
        return cls(
            np.zeros((B, M, N), np.bool_),
            np.zeros((B, M, N, 2)),
            np.zeros((B, M, N)),
            np.full((B, M, N, 3), np.nan),
            np.zeros((B, M, N, 2)),
            np.zeros((B, M, N)),
            np.full((B, M, N), np.nan),
            np.full((B, M, N), np.nan),
        )
