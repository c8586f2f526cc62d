"""Imperfect sensing (SPEC 12.1, 12.5): the sensing stream, detection frequency against
p_detect inside a 99% binomial interval, measurement noise, independence from the batch,
and the Kalman network track seen through the defenders' view."""

from __future__ import annotations

import math

import numpy as np
import pandas as pd
import pytest
from numba import njit
from scipy import stats

from uavintercept.config.loading import load_scenario
from uavintercept.config.params import GameParams
from uavintercept.game.initial import initial_state
from uavintercept.game.loop import Stepper
from uavintercept.game.seeding import stream_keys
from uavintercept.game.simulate import simulate
from uavintercept.rules.sensing.detect import measured, thin_episode
from uavintercept.rules.sensing.draws import DETECT_BY_DEFENDERS, NOISE_BY_DEFENDERS
from uavintercept.state import TeamState
from uavintercept.strategies import build_strategy

from reference.batches import sensor


@njit
def _thin_many(steps, keys, observers, params, targets, seen_in):
    """Detections kept over ``steps`` steps of every episode: (count kept, count tried)."""
    kept = 0
    tried = 0
    seen = seen_in.copy()
    for step in range(steps):
        for b in range(seen.shape[0]):
            seen[b] = seen_in[b]
            thin_episode(b, step, keys[b], DETECT_BY_DEFENDERS, observers, params, targets, seen)
            kept += seen[b].sum()
            tried += seen_in[b].sum()
    return kept, tried


def _team(pos):
    pos = np.asarray(pos, float)
    return TeamState(pos, np.zeros(pos.shape[:2]), np.ones(pos.shape[:2], np.bool_))


@pytest.mark.parametrize(
    ("p_near", "p_far", "fraction", "p"),
    [(0.7, 0.7, 0.5, 0.7), (0.9, 0.2, 0.5, 0.55), (1.0, 0.0, 0.75, 0.25), (0.3, 0.9, 1.0, 0.9)],
)
def test_detection_frequency_is_p_detect(p_near, p_far, fraction, p):
    """Over 40 episodes x 250 steps x 2 observers, the share of fan detections kept is
    inside the 99% binomial interval of p(r) (linear in range, SPEC 12.1)."""
    B, range_km = 40, 20.0
    params = sensor(np.full(2, range_km), np.full(2, 1.0))._replace(
        p_detect=np.full(2, p_near), p_detect_far=np.full(2, p_far)
    )
    observers = _team(np.zeros((B, 2, 2)))
    targets = _team(np.tile([[range_km * fraction, 0.0]], (B, 1, 1)))
    keys = stream_keys(7, np.arange(B), 1)
    kept, tried = _thin_many(250, keys, observers, params, targets, np.ones((B, 2, 1), bool))
    lo, hi = stats.binom.interval(0.99, tried, p)
    assert tried == 20000 and lo <= kept <= hi, (kept / tried, p)


def test_a_zero_probability_never_detects_and_one_always():
    params = sensor(np.full(1, 20.0), np.full(1, 1.0))
    keys = stream_keys(1, np.arange(5), 1)
    team = _team(np.zeros((5, 1, 2))), _team(np.full((5, 1, 2), 3.0))
    for p, want in ((0.0, 0), (1.0, 5 * 50)):
        near = params._replace(p_detect=np.full(1, p), p_detect_far=np.full(1, p))
        kept, tried = _thin_many(50, keys, team[0], near, team[1], np.ones((5, 1, 1), bool))
        assert (kept, tried) == (want, 250)


def test_measurement_noise_is_normal_with_sigma():
    sigma, n = 2.0, 20000
    keys = stream_keys(3, np.arange(n // 100), 1)
    z = np.array([measured(k, step, NOISE_BY_DEFENDERS, 1, 2, sigma, 5.0, -1.0)
                  for k in keys for step in range(100)])  # fmt: skip
    w = (z - [5.0, -1.0]) / sigma
    for axis in (0, 1):
        assert abs(w[:, axis].mean()) < stats.norm.ppf(0.995) / math.sqrt(n)
        lo, hi = stats.chi2.interval(0.99, n - 1)
        assert lo <= (n - 1) * w[:, axis].var(ddof=1) <= hi
    assert abs(np.corrcoef(w.T)[0, 1]) < 4 / math.sqrt(n)
    assert measured(keys[0], 0, NOISE_BY_DEFENDERS, 0, 0, 0.0, 5.0, -1.0) == (5.0, -1.0)


NOISY = {
    "defenders.sensor.p_detect": 0.6,
    "defenders.sensor.p_detect_far": 0.3,
    "defenders.sensor.noise_km": 1.0,
    "tracking.filter": "kalman",
    "attackers.sensor.p_detect": 0.5,
    "attackers.sensor.noise_km": 0.5,
    "tracking.attacker_memory": "last_seen",
}


def test_sensing_draws_do_not_depend_on_the_batch():
    s = load_scenario("seed-montecarlo").replace(**NOISY)
    whole = simulate(s, episodes=6, record=0, fuse=False)
    chunked = simulate(s, episodes=6, record=0, batch_size=4)
    tail = simulate(s, episodes=2, first_episode=4, total_episodes=6, record=0)
    for table in ("episodes", "attackers", "detections"):
        pd.testing.assert_frame_equal(getattr(chunked, table), getattr(whole, table))
    pd.testing.assert_frame_equal(
        tail.episodes.reset_index(drop=True), whole.episodes.iloc[4:].reset_index(drop=True)
    )


def test_defenders_with_p_detect_zero_never_track():
    s = load_scenario("seed-montecarlo").replace(**{"defenders.sensor.p_detect": 0.0})
    res = simulate(s, episodes=3, record=0)
    assert res.attackers["first_detection_by_defenders_s"].isna().all()
    assert (res.episodes["outcome"] == "breached").all()


def test_the_view_shows_the_kalman_estimate():
    """With noise, the tracked attackers the defenders see are the filter's estimates: not
    the truth, but nearer to it than a single measurement (the filter averages)."""
    sigma = 1.0
    s = load_scenario("seed-montecarlo").replace(
        **{"defenders.sensor.noise_km": sigma, "tracking.filter": "kalman"}
    )
    game = GameParams.from_scenario(s)
    d = build_strategy("voronoi-defense", "defenders", s)
    a = build_strategy("vo-evasion", "attackers", s)
    state, rngs = initial_state(s, game, np.arange(8), 8, s.seed)
    play = Stepper(game, d, a, state, rngs)
    errors = []
    while not play.over:
        view, _ = play.views()
        rows = view.tracked & ~view.done[:, None]
        truth = play.state.attackers.pos
        errors += list(np.hypot(*(view.target_pos - truth)[rows].T))
        play.step()
    errors = np.asarray(errors)
    assert len(errors) > 100 and np.all(errors > 0)
    assert np.median(errors) < 0.6 * sigma * math.sqrt(math.pi / 2)  # (one measurement's)
