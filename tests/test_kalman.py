"""The defenders' Kalman filter (SPEC 12.2, 12.5) against ``filterpy.kalman.KalmanFilter``:
the same means and covariances, to 1e-9, on random measurement sequences with gaps."""

from __future__ import annotations

import numpy as np
import pytest
from filterpy.kalman import KalmanFilter

from uavintercept.rules.sensing.kalman import MIN_SIGMA_KM, kf_predict, kf_start, kf_update


def _filterpy(dt: float, q: float, r: float) -> KalmanFilter:
    kf = KalmanFilter(dim_x=4, dim_z=2)
    eye = np.eye(2)
    kf.F = np.block([[eye, dt * eye], [np.zeros((2, 2)), eye]])
    kf.H = np.hstack([eye, np.zeros((2, 2))])
    kf.Q = q * np.block([[dt**3 / 3 * eye, dt**2 / 2 * eye], [dt**2 / 2 * eye, dt * eye]])
    kf.R = r * eye
    return kf


@pytest.mark.parametrize("seed", range(6))
def test_the_filter_is_filterpys(seed):
    rng = np.random.default_rng(seed)
    dt = float(rng.choice([0.1, 1.0, 2.5]))
    q = float(10.0 ** rng.uniform(-6, -1))
    sigma = float(rng.choice([0.0, 0.05, 0.5, 3.0]))
    v_top = float(rng.uniform(0.1, 0.5))
    r = max(sigma, MIN_SIGMA_KM) ** 2
    truth = rng.uniform(0, 100, 2) + np.outer(np.arange(80) * dt, rng.uniform(-0.3, 0.3, 2))
    z = truth + sigma * rng.standard_normal(truth.shape)
    measured = rng.random(80) < 0.7
    measured[0] = True
    s, P = np.empty(4), np.empty((4, 4))
    kf_start(s, P, z[0, 0], z[0, 1], sigma, v_top)
    kf = _filterpy(dt, q, r)
    kf.x = np.array([[z[0, 0]], [z[0, 1]], [0.0], [0.0]])
    kf.P = np.diag([sigma**2, sigma**2, v_top**2, v_top**2])
    for k in range(1, 80):
        kf_predict(s, P, dt, q)
        kf.predict()
        if measured[k]:
            kf_update(s, P, z[k, 0], z[k, 1], r)
            kf.update(z[k])
        np.testing.assert_allclose(s, kf.x[:, 0], rtol=0, atol=1e-9)
        np.testing.assert_allclose(P, kf.P, rtol=0, atol=1e-9)
    assert np.abs(P).max() > 1e-6  # (a covariance that is there to compare)


def test_two_updates_in_one_step_are_two_filterpy_updates():
    """Several defenders measuring one attacker in a step: sequential updates."""
    s, P = np.empty(4), np.empty((4, 4))
    kf_start(s, P, 10.0, 20.0, 0.5, 0.3)
    kf = _filterpy(1.0, 1e-4, 0.25)
    kf.x = np.array([[10.0], [20.0], [0.0], [0.0]])
    kf.P = np.diag([0.25, 0.25, 0.09, 0.09])
    kf_predict(s, P, 1.0, 1e-4)
    kf.predict()
    for z in ((10.4, 20.1), (10.2, 19.7)):
        kf_update(s, P, z[0], z[1], 0.25)
        kf.update(np.array(z))
    np.testing.assert_allclose(s, kf.x[:, 0], rtol=0, atol=1e-9)
    np.testing.assert_allclose(P, kf.P, rtol=0, atol=1e-9)
