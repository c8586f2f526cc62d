"""Track keeping after fan detection (SPEC 5(b)): what each side believes about the other.

:func:`sense_episode` is one episode's sensing step (both sides' fan tests and their
detection draws, ``detect``, then the defenders' tracks, with the Kalman filters of
``kalman`` where ``tracking.filter = "kalman"``, and the attackers' known sets, updated in
place), the first stage of the step (``game.step``). Modes are the ``Choice`` codes of
``config.options`` (``DefenderTracks``, ``AttackerMemory``, ``VelocityKnowledge``), read
from ``GameParams``.
"""

from __future__ import annotations

import math

import numpy as np

from uavintercept.compile.jit import kernel, njit
from uavintercept.config.options import (
    AttackerMemory,
    DefenderTracks,
    TrackFilter,
    VelocityKnowledge,
)
from uavintercept.config.params import GameParams
from uavintercept.rules.sensing.detect import measured, thin_episode
from uavintercept.rules.sensing.draws import (
    DETECT_BY_ATTACKERS,
    DETECT_BY_DEFENDERS,
    NOISE_BY_ATTACKERS,
    step_index,
)
from uavintercept.rules.sensing.fan import fan_detect_episode
from uavintercept.rules.sensing.kalman import kalman_tracks_episode
from uavintercept.rules.sensing.pictures import copy_network_episode, pictures_episode
from uavintercept.state import (
    AttackerKnowledge,
    Detections,
    GameState,
    HeadingMemos,
    Pictures,
    TrackState,
)


@njit(cache=True)
def _extrapolate(px: float, py: float, heading: float, speed: float, age: float):
    return px + speed * age * math.cos(heading), py + speed * age * math.sin(heading)


@kernel
def defender_tracks_episode(
    b: int, game: GameParams, state: GameState, seen: np.ndarray, tracks: TrackState
) -> None:
    """The defenders' shared tracks of episode ``b``'s attackers, updated in place.

    Args:
        b: the episode's row.
        game: the compiled scenario (track mode, coasting time, dt, attackers' speeds).
        state: the game at time t (true attacker states; defender positions name the
            nearest first detector).
        seen: (B, N, M) bool, defender i sees attacker j this step.
        tracks: the defenders' TrackState, in/out. With ``persistent`` tracks a detected
            attacker stays tracked at its true state; with ``track_loss`` a track coasts
            at constant velocity for ``coast_s`` after the last sighting, then is dropped.
    """
    d_pos = state.defenders.pos
    a = state.attackers
    N, M = seen.shape[1], seen.shape[2]
    t = state.time_s[b]
    for j in range(M):
        if not a.active[b, j]:
            tracks.tracked[b, j] = False
            continue
        nearest = -1
        best = np.inf
        for i in range(N):
            if seen[b, i, j]:
                if math.isnan(tracks.pair_first_s[b, i, j]):
                    tracks.pair_first_s[b, i, j] = t
                dd = (d_pos[b, i, 0] - a.pos[b, j, 0]) ** 2
                dd += (d_pos[b, i, 1] - a.pos[b, j, 1]) ** 2
                if dd < best:
                    best = dd
                    nearest = i
        if nearest >= 0:
            if math.isnan(tracks.first_s[b, j]):
                tracks.first_s[b, j] = t
                tracks.first_detector[b, j] = nearest
            tracks.last_seen_s[b, j] = t
        visible = nearest >= 0
        persistent = game.defender_tracks == DefenderTracks.PERSISTENT
        if visible or (persistent and not math.isnan(tracks.first_s[b, j])):
            tracks.tracked[b, j] = True
            tracks.pos[b, j, 0] = a.pos[b, j, 0]
            tracks.pos[b, j, 1] = a.pos[b, j, 1]
            tracks.heading[b, j] = a.heading[b, j]
        elif tracks.tracked[b, j] and t - tracks.last_seen_s[b, j] <= game.coast_s:
            # track_loss: coast one step further at constant velocity
            x, y = _extrapolate(
                tracks.pos[b, j, 0],
                tracks.pos[b, j, 1],
                tracks.heading[b, j],
                game.attackers.speed[j],
                game.dt,
            )
            tracks.pos[b, j, 0] = x
            tracks.pos[b, j, 1] = y
        else:
            tracks.tracked[b, j] = False


@kernel
def attacker_memory_episode(
    b: int,
    game: GameParams,
    state: GameState,
    seen: np.ndarray,
    memo: np.ndarray,
    know: AttackerKnowledge,
    key: np.uint64,
    step: int,
) -> None:
    """The known sets K_j of episode ``b``'s attackers and their estimates, updated in place.

    Args:
        b: the episode's row.
        game: the compiled scenario (attacker memory and velocity modes, knowledge sharing,
            defenders' speeds).
        state: the game at time t.
        seen: (B, M, N) bool, attacker j sees defender i this step.
        memo: (B, N, 3) the defenders' ``HeadingMemos``: an estimate that is a defender's
            true heading takes its memo row, any other estimate a NaN row.
        know: the attackers' AttackerKnowledge, in/out. ``persistent``: a seen defender
            stays known at its true state; ``last_seen``: at its last seen state,
            extrapolated at constant velocity; ``visible_only``: known while seen. With
            ``finite_difference`` velocity the heading comes from the last two positions of
            the track (with a single observation the defender is assumed to fly straight at
            the attacker, the worst case). With shared knowledge the attackers pool what
            they see (SPEC 10.1). A visible defender's position is the one measured
            (SPEC 12.1: with shared knowledge, the lowest-numbered seeing attacker's).
        key: the episode's sensing key (uint64); step: the step number (the draws of the
            measurement noise, ``detect.measured``).
    """
    d = state.defenders
    a_pos = state.attackers.pos
    M, N = seen.shape[1], seen.shape[2]
    t = state.time_s[b]
    mode = game.attacker_memory
    for i in range(N):
        first_seer = -1
        for j in range(M):
            if seen[b, j, i]:
                if first_seer < 0:
                    first_seer = j
                if math.isnan(know.pair_first_s[b, j, i]):
                    know.pair_first_s[b, j, i] = t
        for j in range(M):
            seer = first_seer if game.share_knowledge else (j if seen[b, j, i] else -1)
            if seer >= 0 and seer != j and game.share_knowledge:
                seer = _seer_in_range(b, j, i, seen, a_pos, game.attackers_comms_range)
            visible = seer >= 0
            was_known = know.known[b, j, i]
            if visible:
                know.known[b, j, i] = True
            elif mode == AttackerMemory.VISIBLE_ONLY:
                know.known[b, j, i] = False
            if not know.known[b, j, i]:
                continue
            if mode == AttackerMemory.LAST_SEEN and not visible:
                x, y = _extrapolate(
                    know.seen_pos[b, j, i, 0],
                    know.seen_pos[b, j, i, 1],
                    know.seen_heading[b, j, i],
                    game.defenders.speed[i],
                    t - know.seen_s[b, j, i],
                )
                know.pos[b, j, i, 0] = x
                know.pos[b, j, i, 1] = y
                know.heading[b, j, i] = know.seen_heading[b, j, i]
                _no_memo(b, j, i, know.memo)
                continue
            # a persistent track: the true position (SPEC 5(b)); visible now: the measured
            px, py = d.pos[b, i, 0], d.pos[b, i, 1]
            if visible:
                sigma = game.attackers.noise_km[seer]
                px, py = measured(key, step, NOISE_BY_ATTACKERS, seer, i, sigma, px, py)
            heading = d.heading[b, i]
            if game.velocity == VelocityKnowledge.FINITE_DIFFERENCE:
                if was_known:  # from the last two positions of the track
                    heading = math.atan2(py - know.pos[b, j, i, 1], px - know.pos[b, j, i, 0])
                else:  # one observation only: assume it flies straight at the attacker
                    heading = math.atan2(a_pos[b, j, 1] - py, a_pos[b, j, 0] - px)
                _no_memo(b, j, i, know.memo)
            else:
                for k in range(3):
                    know.memo[b, j, i, k] = memo[b, i, k]
            know.pos[b, j, i, 0] = px
            know.pos[b, j, i, 1] = py
            know.heading[b, j, i] = heading
            if visible:
                know.seen_pos[b, j, i, 0] = px
                know.seen_pos[b, j, i, 1] = py
                know.seen_heading[b, j, i] = heading
                know.seen_s[b, j, i] = t


@njit(cache=True)
def _seer_in_range(b: int, j: int, i: int, seen: np.ndarray, a_pos: np.ndarray, reach: float):
    """The lowest-numbered attacker seeing defender ``i`` that shares with attacker ``j``:
    ``j`` itself or one within ``comms.attackers_range_km`` (SPEC 12.3); -1 if none."""
    for k in range(seen.shape[1]):
        if seen[b, k, i]:
            if k == j or reach == np.inf:
                return k
            dx, dy = a_pos[b, k, 0] - a_pos[b, j, 0], a_pos[b, k, 1] - a_pos[b, j, 1]
            if dx * dx + dy * dy <= reach * reach:
                return k
    return -1


@njit(cache=True)
def _no_memo(b: int, j: int, i: int, memo: np.ndarray) -> None:
    for k in range(3):
        memo[b, j, i, k] = np.nan


@kernel
def sense_episode(
    b: int,
    game: GameParams,
    state: GameState,
    memos: HeadingMemos,
    seen: Detections,
    tracks: TrackState,
    know: AttackerKnowledge,
    pics: Pictures,
    imperfect: bool | None,
) -> None:
    """Episode ``b``'s sensing step at time t: both sides' fan tests (into ``seen``, whose
    row holds zeros on entry), then the defenders' tracks, each defender's picture and the
    attackers' known sets.

    ``imperfect`` (``World.imperfect``) is None where everything of SPEC 12 is perfect: the
    branches it guards are then pruned before compiling, so a driver of the study's game
    holds none of 12's code. Otherwise each detection is kept with its probability (12.1),
    the tracks are Kalman-filtered (12.2) and the pictures spread over limited links (12.3,
    ``pictures``), each where the scenario asks for it.
    """
    d, a = state.defenders, state.attackers
    key, step = seen.key[b], step_index(state.time_s[b], game.dt)
    fan_detect_episode(b, d, game.defenders, memos.defenders, a, seen.by_defenders)
    fan_detect_episode(b, a, game.attackers, memos.attackers, d, seen.by_attackers)
    if imperfect is not None:
        thin_episode(b, step, key, DETECT_BY_DEFENDERS, d, game.defenders, a, seen.by_defenders)
        thin_episode(b, step, key, DETECT_BY_ATTACKERS, a, game.attackers, d, seen.by_attackers)
    defender_tracks_episode(b, game, state, seen.by_defenders, tracks)
    if imperfect is None:
        copy_network_episode(b, game, tracks, pics)
    else:
        imperfect_pictures_episode(b, game, state, seen.by_defenders, key, step, tracks, pics)
    attacker_memory_episode(b, game, state, seen.by_attackers, memos.defenders, know, key, step)


@kernel
def imperfect_pictures_episode(
    b: int, game: GameParams, state: GameState, seen: np.ndarray, key: np.uint64, step: int,
    tracks: TrackState, pics: Pictures,
) -> None:  # fmt: skip
    """The network's Kalman filters (12.2) and the pictures (12.3): over limited links each
    defender's own, else the network's copied."""
    if game.comms_limited:
        pictures_episode(b, game, state, seen, key, step, tracks, pics)
        return
    if game.track_filter == TrackFilter.KALMAN:
        kalman_tracks_episode(b, game, state, seen, key, step, tracks)
    copy_network_episode(b, game, tracks, pics)
