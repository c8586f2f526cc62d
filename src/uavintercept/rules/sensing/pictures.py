"""Each defender's own picture, spread over limited links (SPEC 12.3).

With perfect links (the defaults) :func:`copy_network_episode` makes every picture the
network's track of 5(b) and 12.2 (the measurements of all defenders fused in one filter, as
a fusion centre would: with no range, delay or loss the links carry the measurements
themselves, [INTERP]). With limited links :func:`pictures_episode` plays SPEC 12.3:

1. **own measurements**: each defender's filter (``tracking.filter``) predicted to t and
   updated with its own detections only (started at the first one; the exact filter holds
   the true state of a known target, or coasts with ``track_loss``);
2. **sending**: every defender's picture after its own measurements is sent over each link
   (``‖x_i - x_k‖ <= comms.range_km``) and lost with probability ``comms.loss``, drawn per
   message (sender, receiver) and step from the episode's sensing stream
   (``draws.LOSS``); the messages wait ``comms.delay_s`` (whole steps) in a ring of the
   last D + 1 steps' pictures;
3. **receiving**: each defender takes, per target, an arrived estimate whose measurement is
   later than its own (latest wins; a tie keeps its own), predicted from the time it was
   sent to t. Messages are sent before any is received, so pictures spread one hop per step
   (plus the delay);
4. **the network fields** (SPEC 12.4): an attacker is tracked when some picture holds it,
   at the estimate with the latest measurement (the lowest-numbered defender's on a tie;
   with the exact filter that is the track of 5(b), kept as it was computed).

With ``track_loss`` (5(b)) a picture drops a target whose latest measurement is older than
``tracking.coast_s``. Defenders' own positions are known to all (beacons, 12.3).
"""

from __future__ import annotations

import math

import numpy as np

from uavintercept.compile.jit import kernel, njit
from uavintercept.config.options import DefenderTracks, TrackFilter
from uavintercept.config.params import GameParams
from uavintercept.rules.sensing.detect import measured
from uavintercept.rules.sensing.draws import LOSS, NOISE_BY_DEFENDERS, counter_uniform
from uavintercept.rules.sensing.kalman import MIN_SIGMA_KM, kf_predict, kf_start, kf_update
from uavintercept.state import GameState, Pictures, TrackState


@njit(cache=True)
def _true_state(est: np.ndarray, a_pos: np.ndarray, heading: float, speed: float) -> None:
    """``est`` (4,): the state at ``a_pos`` (2,) km, flying ``heading`` (rad) at ``speed``
    (km/s)."""
    est[0], est[1] = a_pos[0], a_pos[1]
    est[2], est[3] = speed * math.cos(heading), speed * math.sin(heading)


@kernel
def copy_network_episode(b: int, game: GameParams, tracks: TrackState, pics: Pictures) -> None:
    """Perfect links: every defender's picture of episode ``b`` is the network's track."""
    N, M = pics.known.shape[1], pics.known.shape[2]
    kalman = game.track_filter == TrackFilter.KALMAN
    for j in range(M):
        known = tracks.tracked[b, j]
        v = game.attackers.speed[j]
        for i in range(N):
            pics.known[b, i, j] = known
            if not known:
                continue
            e = pics.est[b, i, j]
            if kalman:
                for r in range(4):
                    e[r] = tracks.est[b, j, r]
                    for c in range(4):
                        pics.cov[b, i, j, r, c] = tracks.cov[b, j, r, c]
            else:
                _true_state(e, tracks.pos[b, j], tracks.heading[b, j], v)
            pics.est_s[b, i, j] = tracks.est_s[b, j] if kalman else tracks.last_seen_s[b, j]
            pics.meas_s[b, i, j] = tracks.last_seen_s[b, j]
    pics.shared[b] = True


@kernel
def own_measurements_episode(
    b: int, game: GameParams, state: GameState, seen: np.ndarray, key: np.uint64, step: int,
    pics: Pictures,
) -> None:  # fmt: skip
    """Step 1: every defender's picture predicted to t and updated with its own detections
    ``seen`` (B, N, M) (the measurements are the network filter's draws, ``detect.measured``)."""
    a = state.attackers
    N, M = seen.shape[1], seen.shape[2]
    t = state.time_s[b]
    kalman = game.track_filter == TrackFilter.KALMAN
    loss = game.defender_tracks == DefenderTracks.TRACK_LOSS
    v_top = 0.0
    for k in range(game.attackers.speed.shape[0]):
        v_top = max(v_top, game.attackers.speed[k])
    for i in range(N):
        sigma = game.defenders.noise_km[i]
        for j in range(M):
            known = pics.known[b, i, j]
            if not a.active[b, j] or (
                known and loss and not seen[b, i, j] and t - pics.meas_s[b, i, j] > game.coast_s
            ):
                pics.known[b, i, j] = False
                continue
            s, P = pics.est[b, i, j], pics.cov[b, i, j]
            if seen[b, i, j]:
                if kalman:
                    zx, zy = measured(key, step, NOISE_BY_DEFENDERS, i, j, sigma, a.pos[b, j, 0],
                                      a.pos[b, j, 1])  # fmt: skip
                    if known:
                        if pics.est_s[b, i, j] != t:
                            kf_predict(s, P, t - pics.est_s[b, i, j], game.process_noise)
                        floor = max(sigma, MIN_SIGMA_KM)
                        kf_update(s, P, zx, zy, floor * floor)
                    else:
                        kf_start(s, P, zx, zy, sigma, v_top)
                else:
                    _true_state(s, a.pos[b, j], a.heading[b, j], game.attackers.speed[j])
                pics.known[b, i, j] = True
                pics.meas_s[b, i, j] = t
                pics.est_s[b, i, j] = t
            elif known:
                _coast(b, i, j, game, state, pics, t, kalman, loss)


@njit(cache=True)
def _coast(b, i, j, game, state, pics, t, kalman, loss) -> None:
    """A known target not measured by its defender: predicted (Kalman), coasted at constant
    velocity (exact, ``track_loss``) or held at its true state (exact, persistent)."""
    s, P = pics.est[b, i, j], pics.cov[b, i, j]
    dt = t - pics.est_s[b, i, j]
    if kalman:
        if dt != 0.0:
            kf_predict(s, P, dt, game.process_noise)
    elif loss:
        s[0] += dt * s[2]
        s[1] += dt * s[3]
    else:
        a = state.attackers
        _true_state(s, a.pos[b, j], a.heading[b, j], game.attackers.speed[j])
    pics.est_s[b, i, j] = t


@kernel
def send_episode(b: int, game: GameParams, state: GameState, key: np.uint64, step: int,
                 pics: Pictures) -> None:  # fmt: skip
    """Step 2: this step's pictures into the ring's slot ``step mod (D + 1)``, with which
    messages get through (in range, not lost)."""
    d = state.defenders
    N, M = pics.known.shape[1], pics.known.shape[2]
    slot = step % pics.sent_known.shape[1]
    reach = game.comms_range * game.comms_range
    for k in range(N):
        for j in range(M):
            pics.sent_known[b, slot, k, j] = pics.known[b, k, j]
            if not pics.known[b, k, j]:
                continue
            for r in range(4):
                pics.sent_est[b, slot, k, j, r] = pics.est[b, k, j, r]
                for c in range(4):
                    pics.sent_cov[b, slot, k, j, r, c] = pics.cov[b, k, j, r, c]
            pics.sent_est_s[b, slot, k, j] = pics.est_s[b, k, j]
            pics.sent_meas_s[b, slot, k, j] = pics.meas_s[b, k, j]
    for i in range(N):
        for k in range(N):
            ok = i != k and d.active[b, i] and d.active[b, k]
            if ok:
                dx = d.pos[b, i, 0] - d.pos[b, k, 0]
                dy = d.pos[b, i, 1] - d.pos[b, k, 1]
                ok = dx * dx + dy * dy <= reach
            if ok and game.comms_loss > 0.0:
                ok = not counter_uniform(key, step, LOSS, k, i) < game.comms_loss
            pics.delivered[b, slot, i, k] = ok


@kernel
def receive_episode(b: int, game: GameParams, state: GameState, step: int, pics: Pictures) -> None:
    """Step 3: the messages sent D steps ago arrive (latest measurement wins), predicted to t."""
    D = pics.sent_known.shape[1] - 1
    if step < D:
        return
    slot = (step - D) % (D + 1)
    N, M = pics.known.shape[1], pics.known.shape[2]
    t = state.time_s[b]
    kalman = game.track_filter == TrackFilter.KALMAN
    loss = game.defender_tracks == DefenderTracks.TRACK_LOSS
    for i in range(N):
        for k in range(N):
            if not pics.delivered[b, slot, i, k]:
                continue
            for j in range(M):
                if not pics.sent_known[b, slot, k, j] or not state.attackers.active[b, j]:
                    continue
                got = pics.sent_meas_s[b, slot, k, j]
                if pics.known[b, i, j] and not got > pics.meas_s[b, i, j]:
                    continue
                if loss and t - got > game.coast_s:
                    continue
                s, P = pics.est[b, i, j], pics.cov[b, i, j]
                for r in range(4):
                    s[r] = pics.sent_est[b, slot, k, j, r]
                    for c in range(4):
                        P[r, c] = pics.sent_cov[b, slot, k, j, r, c]
                pics.known[b, i, j] = True
                pics.meas_s[b, i, j] = got
                pics.est_s[b, i, j] = pics.sent_est_s[b, slot, k, j]
                _coast(b, i, j, game, state, pics, t, kalman, loss)


@kernel
def network_from_pictures_episode(b: int, game: GameParams, tracks: TrackState,
                                  pics: Pictures) -> None:  # fmt: skip
    """Step 4: the network fields from the pictures (SPEC 12.4), and whether the pictures
    all agree (``shared``)."""
    N, M = pics.known.shape[1], pics.known.shape[2]
    kalman = game.track_filter == TrackFilter.KALMAN
    shared = True
    for j in range(M):
        best = -1
        for i in range(N):
            if pics.known[b, i, j] and (best < 0 or pics.meas_s[b, i, j] > pics.meas_s[b, best, j]):
                best = i
            if shared and i > 0 and not _same(b, 0, i, j, pics):
                shared = False
        tracks.tracked[b, j] = best >= 0
        if best < 0 or not kalman:  # (exact: the latest measurement's is 5(b)'s track)
            continue
        e = pics.est[b, best, j]
        tracks.pos[b, j, 0], tracks.pos[b, j, 1] = e[0], e[1]
        tracks.heading[b, j] = math.atan2(e[3], e[2])
        for r in range(4):
            tracks.est[b, j, r] = e[r]
            for c in range(4):
                tracks.cov[b, j, r, c] = pics.cov[b, best, j, r, c]
        tracks.est_s[b, j] = pics.est_s[b, best, j]
    pics.shared[b] = shared


@njit(cache=True)
def _same(b: int, i: int, k: int, j: int, pics: Pictures) -> bool:
    """Defenders i and k hold the same picture of attacker j (nothing, or the same estimate)."""
    if pics.known[b, i, j] != pics.known[b, k, j]:
        return False
    if not pics.known[b, i, j]:
        return True
    for r in range(4):  # noqa: SIM110 (a loop: compiled code takes no generator in all())
        if pics.est[b, i, j, r] != pics.est[b, k, j, r]:
            return False
    return True


@kernel
def pictures_episode(
    b: int, game: GameParams, state: GameState, seen: np.ndarray, key: np.uint64, step: int,
    tracks: TrackState, pics: Pictures,
) -> None:  # fmt: skip
    """Limited links: steps 1-4 of the module docstring for episode ``b`` at time t."""
    own_measurements_episode(b, game, state, seen, key, step, pics)
    send_episode(b, game, state, key, step, pics)
    receive_episode(b, game, state, step, pics)
    network_from_pictures_episode(b, game, tracks, pics)
