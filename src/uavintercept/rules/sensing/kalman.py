"""The defenders' network track as a constant-velocity Kalman filter (SPEC 12.2).

State s = (x, y, vx, vy) (km, km/s) and covariance P per tracked attacker, in the tracks'
``est`` and ``cov`` rows, updated in place without allocating (the per-episode kernels run
without reference counting). The equations are the textbook ones [Bar-Shalom, Li and
Kirubarajan, *Estimation with Applications to Tracking and Navigation*, ch. 6], as
``filterpy.kalman.KalmanFilter`` computes them (``tests/test_kalman.py`` compares the two to
1e-9):

- predict: s <- F s, P <- F P F^T + Q, F = [[I, dt I], [0, I]],
  Q = q [[dt^3/3 I, dt^2/2 I], [dt^2/2 I, dt I]];
- update with z: y = z - H s, S = H P H^T + R, K = P H^T S^-1, s <- s + K y,
  P <- (I - K H) P (I - K H)^T + K R K^T (Joseph form), H = [I 0], R = r I,
  r = max(σ, 1e-3 km)^2;
- start: s = (z, 0, 0), P = diag(σ², σ², v², v²), v the attackers' top speed.
"""

from __future__ import annotations

import math

import numpy as np

from uavintercept.compile.jit import kernel, njit
from uavintercept.config.params import GameParams
from uavintercept.rules.sensing.detect import measured
from uavintercept.rules.sensing.draws import NOISE_BY_DEFENDERS
from uavintercept.state import GameState, TrackState

MIN_SIGMA_KM = 1e-3  # R's floor: a noiseless sensor still gives S > 0


@njit(cache=True)
def kf_start(s: np.ndarray, P: np.ndarray, zx: float, zy: float, sigma: float, v: float):
    """Start a filter at the first measurement z (km): s = (z, 0, 0), P = diag(σ², σ², v²,
    v²) with σ the sensor's noise (km) and v the target team's top speed (km/s)."""
    s[0], s[1], s[2], s[3] = zx, zy, 0.0, 0.0
    for r in range(4):
        for c in range(4):
            P[r, c] = 0.0
    P[0, 0] = P[1, 1] = sigma * sigma
    P[2, 2] = P[3, 3] = v * v


@njit(cache=True)
def kf_predict(s: np.ndarray, P: np.ndarray, dt: float, q: float) -> None:
    """Predict by ``dt`` (s) with process noise ``q`` (km^2/s^3), in place: s (4,), P (4, 4).

    With P in 2x2 blocks [[A, B], [C, D]], F P F^T = [[A + dt (B + C) + dt^2 D, B + dt D],
    [C + dt D, D]]: the A block first (it reads the old B and C), then B and C.
    """
    s[0] += dt * s[2]
    s[1] += dt * s[3]
    for r in range(2):
        for c in range(2):
            P[r, c] += dt * (P[r, c + 2] + P[r + 2, c]) + dt * dt * P[r + 2, c + 2]
    for r in range(2):
        for c in range(2):
            P[r, c + 2] += dt * P[r + 2, c + 2]
            P[r + 2, c] += dt * P[r + 2, c + 2]
    q_pp, q_pv, q_vv = q * dt**3 / 3.0, q * dt**2 / 2.0, q * dt
    for k in range(2):
        P[k, k] += q_pp
        P[k, k + 2] += q_pv
        P[k + 2, k] += q_pv
        P[k + 2, k + 2] += q_vv


@njit(cache=True)
def kf_update(s: np.ndarray, P: np.ndarray, zx: float, zy: float, r: float) -> None:
    """Update with the position measurement z = (zx, zy) (km), R = r I (km^2), in place.

    (I - K H) X = X - K X[:2, :] and X (I - K H)^T = X - X[:, :2] K^T: rows (then columns)
    2 and 3 first, which read rows (columns) 0 and 1 before those change.
    """
    y0 = zx - s[0]
    y1 = zy - s[1]
    s00, s01 = P[0, 0] + r, P[0, 1]  # S = H P H^T + R
    s10, s11 = P[1, 0], P[1, 1] + r
    det = s00 * s11 - s01 * s10
    i00, i01, i10, i11 = s11 / det, -s01 / det, -s10 / det, s00 / det
    k0 = (P[0, 0] * i00 + P[0, 1] * i10, P[0, 0] * i01 + P[0, 1] * i11)  # K = P H^T S^-1
    k1 = (P[1, 0] * i00 + P[1, 1] * i10, P[1, 0] * i01 + P[1, 1] * i11)
    k2 = (P[2, 0] * i00 + P[2, 1] * i10, P[2, 0] * i01 + P[2, 1] * i11)
    k3 = (P[3, 0] * i00 + P[3, 1] * i10, P[3, 0] * i01 + P[3, 1] * i11)
    s[0] += k0[0] * y0 + k0[1] * y1
    s[1] += k1[0] * y0 + k1[1] * y1
    s[2] += k2[0] * y0 + k2[1] * y1
    s[3] += k3[0] * y0 + k3[1] * y1
    for c in range(4):  # (I - K H) P: rows 2, 3, then 0 and 1 together
        a, b = P[0, c], P[1, c]
        P[2, c] -= k2[0] * a + k2[1] * b
        P[3, c] -= k3[0] * a + k3[1] * b
        P[0, c] = a - (k0[0] * a + k0[1] * b)
        P[1, c] = b - (k1[0] * a + k1[1] * b)
    for row in range(4):  # ... (I - K H)^T: columns 2, 3, then 0 and 1 together
        a, b = P[row, 0], P[row, 1]
        P[row, 2] -= a * k2[0] + b * k2[1]
        P[row, 3] -= a * k3[0] + b * k3[1]
        P[row, 0] = a - (a * k0[0] + b * k0[1])
        P[row, 1] = b - (a * k1[0] + b * k1[1])
    ks = (k0, k1, k2, k3)
    for row in range(4):  # + K R K^T
        for c in range(4):
            P[row, c] += r * (ks[row][0] * ks[c][0] + ks[row][1] * ks[c][1])


@kernel
def kalman_tracks_episode(
    b: int, game: GameParams, state: GameState, seen: np.ndarray, key: np.uint64, step: int,
    tracks: TrackState,
) -> None:  # fmt: skip
    """The Kalman filters of episode ``b``'s network tracks at time t, in place, after the
    track rules of 5(b) (``tracks.defender_tracks_episode``) said which are tracked.

    A tracked attacker's filter is predicted to t, then updated with every detecting
    defender's measurement in defender order (started at the first); the track's position
    and heading become the estimate's (the heading atan2(vy, vx)). A track that is not held
    (dropped by ``track_loss``, or its attacker out of play) stops its filter; a new
    detection starts it afresh.

    Args:
        b: the episode's row.
        game: the compiled scenario (dt, q, the defenders' noise, the attackers' speeds).
        state: the game at time t (true attacker positions, measured with noise).
        seen: (B, N, M) bool, this step's detections.
        key: the episode's sensing key (uint64); step: the step number.
        tracks: the defenders' TrackState, in/out (``est``, ``cov``, ``est_s``, ``pos``,
            ``heading``).
    """
    N, M = seen.shape[1], seen.shape[2]
    t = state.time_s[b]
    a_pos = state.attackers.pos
    v_top = 0.0
    for k in range(game.attackers.speed.shape[0]):
        v_top = max(v_top, game.attackers.speed[k])
    for j in range(M):
        if not tracks.tracked[b, j]:
            tracks.est_s[b, j] = np.nan
            continue
        s, P = tracks.est[b, j], tracks.cov[b, j]
        started = not math.isnan(tracks.est_s[b, j])
        if started and tracks.est_s[b, j] != t:
            kf_predict(s, P, game.dt, game.process_noise)
        for i in range(N):
            if not seen[b, i, j]:
                continue
            sigma = game.defenders.noise_km[i]
            zx, zy = measured(key, step, NOISE_BY_DEFENDERS, i, j, sigma, a_pos[b, j, 0],
                              a_pos[b, j, 1])  # fmt: skip
            if started:
                floor = max(sigma, MIN_SIGMA_KM)
                kf_update(s, P, zx, zy, floor * floor)
            else:
                kf_start(s, P, zx, zy, sigma, v_top)
                started = True
        if not started:
            continue
        tracks.est_s[b, j] = t
        tracks.pos[b, j, 0] = s[0]
        tracks.pos[b, j, 1] = s[1]
        tracks.heading[b, j] = math.atan2(s[3], s[2])
