"""Track keeping after fan detection (SPEC 5(b)): what each side believes about the other.

Both kernels update their arrays in place (they are the tracker's own buffers) and loop over
episodes with ``prange``. Modes are small ints resolved from the enums in ``options.py``.
"""

from __future__ import annotations

import math

import numpy as np
from numba import njit, prange

from uavintercept.jit import PRANGE_ONLY
from uavintercept.rules.sensing.fan import fan_detect_episode

# attacker memory (options.AttackerMemory) / defender tracks (options.DefenderTracks)
MEMORY_PERSISTENT = 0
MEMORY_LAST_SEEN = 1  # attackers: last seen state, extrapolated at constant velocity
MEMORY_VISIBLE_ONLY = 2
MEMORY_TRACK_LOSS = 3  # defenders: coast on the last estimate for coast_s, then drop

VELOCITY_EXACT = 0
VELOCITY_FINITE_DIFFERENCE = 1


@njit(cache=True)
def _extrapolate(px: float, py: float, heading: float, speed: float, age: float):
    return px + speed * age * math.cos(heading), py + speed * age * math.sin(heading)


@njit(cache=True, parallel=True)
def update_defender_tracks(
    seen: np.ndarray,
    att_pos: np.ndarray,
    att_heading: np.ndarray,
    att_active: np.ndarray,
    att_speed: np.ndarray,
    def_pos: np.ndarray,
    time_s: np.ndarray,
    skip: np.ndarray,
    mode: int,
    coast_s: float,
    dt: float,
    tracked: np.ndarray,
    est_pos: np.ndarray,
    est_heading: np.ndarray,
    last_seen_s: np.ndarray,
    first_s: np.ndarray,
    first_detector: np.ndarray,
    pair_first_s: np.ndarray,
) -> None:
    """The defenders' shared tracks of the attackers, updated in place.

    Args:
        seen: (B, N, M) bool, defender i sees attacker j this step.
        att_pos, att_heading, att_active: attackers' true state, (B, M, 2), (B, M), (B, M).
        att_speed: (M,) km/s.
        def_pos: (B, N, 2) defender positions (to name the nearest first detector).
        time_s: (B,) current time, s.
        skip: (B,) bool, finished episodes.
        mode: MEMORY_PERSISTENT or MEMORY_TRACK_LOSS.
        coast_s: coasting time of MEMORY_TRACK_LOSS, s.
        dt: time step, s (one step of constant-velocity coasting).
        tracked: (B, M) bool, out: the defenders hold a track of attacker j.
        est_pos, est_heading: (B, M, 2), (B, M), out: the track's position and heading.
        last_seen_s: (B, M), out: last time some defender saw j (nan: never).
        first_s: (B, M), out: first detection time t_det,D of attacker j (nan: not yet).
        first_detector: (B, M) int64, out: the nearest defender among the first detectors.
        pair_first_s: (B, N, M), out: first time defender i saw attacker j.
    """
    for pb in prange(seen.shape[0]):
        b = np.int64(pb)  # (prange's index is uint64 in the gufunc: one helper signature)
        if not skip[b]:
            defender_tracks_episode(
                b, seen, att_pos, att_heading, att_active, att_speed, def_pos, time_s, mode,
                coast_s, dt, tracked, est_pos, est_heading, last_seen_s, first_s,
                first_detector, pair_first_s,
            )  # fmt: skip


@njit(cache=True, _nrt=False, forceinline=True)
def defender_tracks_episode(
    b, seen, att_pos, att_heading, att_active, att_speed, def_pos, time_s, mode, coast_s, dt,
    tracked, est_pos, est_heading, last_seen_s, first_s, first_detector, pair_first_s,
) -> None:  # fmt: skip
    """Episode ``b`` of :func:`update_defender_tracks` (same arguments, ``skip`` aside)."""
    N, M = seen.shape[1], seen.shape[2]
    t = time_s[b]
    for j in range(M):
        if not att_active[b, j]:
            tracked[b, j] = False
            continue
        nearest = -1
        best = np.inf
        for i in range(N):
            if seen[b, i, j]:
                if math.isnan(pair_first_s[b, i, j]):
                    pair_first_s[b, i, j] = t
                dd = (def_pos[b, i, 0] - att_pos[b, j, 0]) ** 2
                dd += (def_pos[b, i, 1] - att_pos[b, j, 1]) ** 2
                if dd < best:
                    best = dd
                    nearest = i
        if nearest >= 0:
            if math.isnan(first_s[b, j]):
                first_s[b, j] = t
                first_detector[b, j] = nearest
            last_seen_s[b, j] = t
        visible = nearest >= 0
        if visible or (mode == MEMORY_PERSISTENT and not math.isnan(first_s[b, j])):
            tracked[b, j] = True
            est_pos[b, j, 0] = att_pos[b, j, 0]
            est_pos[b, j, 1] = att_pos[b, j, 1]
            est_heading[b, j] = att_heading[b, j]
        elif tracked[b, j] and t - last_seen_s[b, j] <= coast_s:
            # track_loss: coast one step further at constant velocity
            x, y = _extrapolate(
                est_pos[b, j, 0], est_pos[b, j, 1], est_heading[b, j], att_speed[j], dt
            )
            est_pos[b, j, 0] = x
            est_pos[b, j, 1] = y
        else:
            tracked[b, j] = False


@njit(cache=True, parallel=True)
def update_attacker_memory(
    seen: np.ndarray,
    def_pos: np.ndarray,
    def_heading: np.ndarray,
    def_speed: np.ndarray,
    att_pos: np.ndarray,
    time_s: np.ndarray,
    skip: np.ndarray,
    mode: int,
    velocity: int,
    share: bool,
    known: np.ndarray,
    est_pos: np.ndarray,
    est_heading: np.ndarray,
    seen_pos: np.ndarray,
    seen_heading: np.ndarray,
    seen_s: np.ndarray,
    pair_first_s: np.ndarray,
) -> None:
    """The attackers' known sets K_j and their estimates of the defenders, updated in place.

    Args:
        seen: (B, M, N) bool, attacker j sees defender i this step.
        def_pos, def_heading: defenders' true state, (B, N, 2), (B, N).
        def_speed: (N,) km/s.
        att_pos: (B, M, 2), attackers' positions (for the finite-difference fallback).
        time_s, skip: (B,).
        mode: MEMORY_PERSISTENT, MEMORY_LAST_SEEN or MEMORY_VISIBLE_ONLY.
        velocity: VELOCITY_EXACT or VELOCITY_FINITE_DIFFERENCE (heading from the last two
            positions of the track; with a single observation the defender is assumed to fly
            straight at the attacker, the worst case).
        share: attackers pool what they see (SPEC 10.1).
        known: (B, M, N) bool, out: defender i is in K_j.
        est_pos, est_heading: (B, M, N, 2), (B, M, N), out: j's estimate of defender i.
        seen_pos, seen_heading, seen_s: (B, M, N, 2), (B, M, N), (B, M, N), out: the last
            observation (position, estimated heading, time; nan time: never).
        pair_first_s: (B, M, N), out: first time attacker j itself saw defender i.
    """
    for pb in prange(seen.shape[0]):
        b = np.int64(pb)  # (prange's index is uint64 in the gufunc: one helper signature)
        if not skip[b]:
            attacker_memory_episode(
                b, seen, def_pos, def_heading, def_speed, att_pos, time_s, mode, velocity,
                share, known, est_pos, est_heading, seen_pos, seen_heading, seen_s,
                pair_first_s,
            )  # fmt: skip


@njit(cache=True, _nrt=False, forceinline=True)
def attacker_memory_episode(
    b, seen, def_pos, def_heading, def_speed, att_pos, time_s, mode, velocity, share, known,
    est_pos, est_heading, seen_pos, seen_heading, seen_s, pair_first_s,
) -> None:  # fmt: skip
    """Episode ``b`` of :func:`update_attacker_memory` (same arguments, ``skip`` aside)."""
    M, N = seen.shape[1], seen.shape[2]
    t = time_s[b]
    for i in range(N):
        any_seen = False
        for j in range(M):
            if seen[b, j, i]:
                any_seen = True
                if math.isnan(pair_first_s[b, j, i]):
                    pair_first_s[b, j, i] = t
        for j in range(M):
            visible = any_seen if share else seen[b, j, i]
            was_known = known[b, j, i]
            if visible:
                known[b, j, i] = True
            elif mode == MEMORY_VISIBLE_ONLY:
                known[b, j, i] = False
            if not known[b, j, i]:
                continue
            if mode == MEMORY_LAST_SEEN and not visible:
                x, y = _extrapolate(
                    seen_pos[b, j, i, 0],
                    seen_pos[b, j, i, 1],
                    seen_heading[b, j, i],
                    def_speed[i],
                    t - seen_s[b, j, i],
                )
                est_pos[b, j, i, 0] = x
                est_pos[b, j, i, 1] = y
                est_heading[b, j, i] = seen_heading[b, j, i]
                continue
            # a persistent track, or visible now: the true position (SPEC 5(b))
            heading = def_heading[b, i]
            if velocity == VELOCITY_FINITE_DIFFERENCE:
                if was_known:  # from the last two positions of the track
                    heading = math.atan2(
                        def_pos[b, i, 1] - est_pos[b, j, i, 1],
                        def_pos[b, i, 0] - est_pos[b, j, i, 0],
                    )
                else:  # one observation only: assume it flies straight at the attacker
                    heading = math.atan2(
                        att_pos[b, j, 1] - def_pos[b, i, 1],
                        att_pos[b, j, 0] - def_pos[b, i, 0],
                    )
            est_pos[b, j, i, 0] = def_pos[b, i, 0]
            est_pos[b, j, i, 1] = def_pos[b, i, 1]
            est_heading[b, j, i] = heading
            if visible:
                seen_pos[b, j, i, 0] = def_pos[b, i, 0]
                seen_pos[b, j, i, 1] = def_pos[b, i, 1]
                seen_heading[b, j, i] = heading
                seen_s[b, j, i] = t


@njit(cache=True, parallel=PRANGE_ONLY)
def sense_batch(
    def_pos, def_heading, def_active, def_range, def_half_angle, def_speed,
    att_pos, att_heading, att_active, att_range, att_half_angle, att_speed,
    time_s, skip, defender_mode, coast_s, dt, attacker_mode, velocity, share,
    tracked, trk_pos, trk_heading, trk_last_seen_s, trk_first_s, trk_first_detector,
    trk_pair_first_s,
    known, kn_pos, kn_heading, kn_seen_pos, kn_seen_heading, kn_seen_s, kn_pair_first_s,
) -> tuple[np.ndarray, np.ndarray]:  # fmt: skip
    """Both sides' fan detections and knowledge updates of one step, in one pass.

    Episode by episode, exactly ``fan_detect_batch`` for the defenders and for the
    attackers, then :func:`update_defender_tracks` and :func:`update_attacker_memory` (the
    argument groups of those kernels, in that order; the track and knowledge buffers are
    updated in place).

    Returns:
        (seen by defenders (B, N, M), seen by attackers (B, M, N)), bool.
    """
    B, N = def_heading.shape
    M = att_heading.shape[1]
    by_d = np.zeros((B, N, M), dtype=np.bool_)
    by_a = np.zeros((B, M, N), dtype=np.bool_)
    no_memo_d = np.full((B, N, 3), np.nan)  # (the loop keeps no memo: the plain fan test)
    no_memo_a = np.full((B, M, 3), np.nan)
    no_cos = np.full(max(N, M), np.nan)
    for pb in prange(B):
        b = np.int64(pb)  # (prange's index is uint64 in the gufunc: one helper signature)
        if skip[b]:
            continue
        fan_detect_episode(
            b, def_pos, def_heading, def_active, def_range, def_half_angle, att_pos,
            att_active, by_d, no_memo_d, no_cos,
        )  # fmt: skip
        fan_detect_episode(
            b, att_pos, att_heading, att_active, att_range, att_half_angle, def_pos,
            def_active, by_a, no_memo_a, no_cos,
        )  # fmt: skip
        defender_tracks_episode(
            b, by_d, att_pos, att_heading, att_active, att_speed, def_pos, time_s,
            defender_mode, coast_s, dt, tracked, trk_pos, trk_heading, trk_last_seen_s,
            trk_first_s, trk_first_detector, trk_pair_first_s,
        )  # fmt: skip
        attacker_memory_episode(
            b, by_a, def_pos, def_heading, def_speed, att_pos, time_s, attacker_mode,
            velocity, share, known, kn_pos, kn_heading, kn_seen_pos, kn_seen_heading,
            kn_seen_s, kn_pair_first_s,
        )  # fmt: skip
    return by_d, by_a
