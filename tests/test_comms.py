"""Communication between defenders (SPEC 12.3, 12.5): perfect links in the limit are the
network of 5(b), message delivery against 1 - loss inside a 99% binomial interval, and
pictures spreading one hop per step plus the delay."""

from __future__ import annotations

import numpy as np
import pandas as pd
import pytest
from numba import njit
from scipy import stats

from uavintercept.config.loading import load_scenario
from uavintercept.config.params import GameParams
from uavintercept.game.simulate import simulate
from uavintercept.rules.sensing.pictures import (
    own_measurements_episode,
    receive_episode,
    send_episode,
)
from uavintercept.state import GameState, Pictures, TeamState


@pytest.fixture(scope="module")
def montecarlo():
    return load_scenario("seed-montecarlo")


def test_links_that_reach_everyone_at_once_are_the_network(montecarlo):
    """Limited links in name only (a range no two defenders exceed, no delay, no loss) play
    the pictures' rules, and give the episodes of perfect links bit for bit."""
    wide = montecarlo.replace(**{"comms.range_km": 1e6})
    assert GameParams.from_scenario(wide).comms_limited
    a = simulate(montecarlo, episodes=12, seed=3)
    b = simulate(wide, episodes=12, seed=3)
    pd.testing.assert_frame_equal(a.episodes, b.episodes)


def _state(d_pos, a_pos, t: float = 0.0) -> GameState:
    d_pos, a_pos = np.asarray(d_pos, float), np.asarray(a_pos, float)
    B = d_pos.shape[0]
    team = lambda p: TeamState(p, np.zeros(p.shape[:2]), np.ones(p.shape[:2], np.bool_))  # noqa: E731
    return GameState(team(d_pos), team(a_pos), np.full(B, t), np.zeros(B, np.bool_),
                     np.zeros(B, np.int8))  # fmt: skip


@njit
def _deliveries(game, state, keys, pics, steps):
    delivered = 0
    for step in range(steps):
        for b in range(keys.shape[0]):
            send_episode(b, game, state, keys[b], step, pics)
            delivered += pics.delivered[b, step % pics.delivered.shape[1]].sum()
    return delivered


@pytest.mark.parametrize("loss", [0.1, 0.5, 0.9])
def test_message_delivery_is_one_minus_loss(montecarlo, loss):
    """Every defender in range of every other: over 50 episodes x 200 steps x 12 messages,
    the share delivered is inside the 99% binomial interval of 1 - loss."""
    game = GameParams.from_scenario(montecarlo.replace(**{"comms.loss": loss}))
    B, N, steps = 50, 4, 200
    state = _state(np.random.default_rng(1).uniform(0, 10, (B, N, 2)), np.zeros((B, 1, 2)))
    pics = Pictures.empty(B, N, 1, game.comms_delay + 1)
    keys = np.random.default_rng(2).integers(0, 2**63, B).astype(np.uint64)
    delivered = _deliveries(game, state, keys, pics, steps)
    n = B * steps * N * (N - 1)
    low, high = stats.binom.interval(0.99, n, 1 - loss)
    assert low <= delivered <= high


@njit
def _spread(game, state, seen, pics, steps, heard):
    key = np.uint64(7)
    for step in range(steps):
        state.time_s[0] = step * game.dt
        own_measurements_episode(0, game, state, seen, key, step, pics)
        send_episode(0, game, state, key, step, pics)
        receive_episode(0, game, state, step, pics)
        for i in range(heard.shape[0]):
            if heard[i] < 0 and pics.known[0, i, 0]:
                heard[i] = step
        seen[0, 0, 0] = False  # seen at step 0 only


@pytest.mark.parametrize("delay_s", [0.0, 1.0, 2.5])
def test_pictures_spread_one_hop_per_step_plus_the_delay(montecarlo, delay_s):
    """Four defenders 15 km apart on a line, links of 20 km: only the first sees the
    attacker, at step 0; defender k hears of it at step (k - 1)(D + 1) + D, D the delay in
    whole steps, and every picture keeps the time of that one measurement."""
    sc = montecarlo.replace(**{"comms.range_km": 20.0, "comms.delay_s": delay_s})
    game = GameParams.from_scenario(sc)
    D = game.comms_delay
    assert int(np.ceil(delay_s / sc.dt_s)) == D
    state = _state([[[15.0 * k, 0.0] for k in range(4)]], [[[0.0, 5.0]]])
    seen = np.zeros((1, 4, 1), np.bool_)
    seen[0, 0, 0] = True
    pics = Pictures.empty(1, 4, 1, D + 1)
    heard = np.full(4, -1)
    _spread(game, state, seen, pics, 12 + 4 * D, heard)
    assert heard.tolist() == [0] + [(k - 1) * (D + 1) + D for k in (1, 2, 3)]
    np.testing.assert_array_equal(pics.meas_s[0, :, 0], 0.0)


def test_a_defender_out_of_range_knows_only_what_it_sees(montecarlo):
    """Links too short to reach anyone: at the first step some picture holds the attacker,
    exactly the defenders that see it hold it (recorded ``track_known``), and the episodes
    differ from those of perfect links, where every picture holds it at once."""
    short = montecarlo.replace(**{"comms.range_km": 1.0})
    a = simulate(montecarlo, episodes=6, seed=3, record=6)
    b = simulate(short, episodes=6, seed=3, record=6)
    for res, alone in ((a, False), (b, True)):
        tr = res.trajectories
        for e in range(6):
            known, seen = tr["track_known"][:, e, :, 0], tr["seen_by_defenders"][:, e, :, 0]
            if not known.any():  # (never detected)
                continue
            first = int(np.argmax(known.any(axis=1)))
            if alone:
                np.testing.assert_array_equal(known[first], seen[first])
            else:
                assert known[first].all()
    assert a.episodes["first_detection_by_defenders_s"].notna().sum() >= 3
    assert not a.episodes["end_time_s"].equals(b.episodes["end_time_s"])
