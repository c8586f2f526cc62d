"""Each episode's draws: the batch computation and the lazy generators against NumPy's own."""

from __future__ import annotations

import numpy as np
import pytest

from uavintercept import load_scenario, simulate
from uavintercept.config.params import GameParams
from uavintercept.game.initial import EpisodeRngs, episode_rng, initial_state
from uavintercept.game.seeding import first_uniforms, int_words, stream_keys

SEEDS = [0, 1, 2023, 2**31 - 1, 2**32, 2**32 + 5, 2**40 + 3, 2**64 - 1, 2**64, 2**130 + 17]
EPISODES = [0, 1, 2, 659, 10**6, 2**32 - 1, 2**32, 2**32 + 7, 2**40, 2**63 - 1]


@pytest.mark.parametrize("seed", SEEDS)
def test_first_uniforms_equal_numpys_generators(seed):
    ks = np.array(EPISODES, np.int64)
    got = first_uniforms(seed, ks, 5)
    want = np.stack(
        [np.random.default_rng(np.random.SeedSequence([seed, int(k)])).random(5) for k in ks]
    )
    assert np.array_equal(got, want)


def test_first_uniforms_on_many_episodes_and_no_episode():
    ks = np.arange(3000, dtype=np.int64)
    got = first_uniforms(77, ks, 2)
    want = np.stack([episode_rng(77, k).random(2) for k in ks])
    assert np.array_equal(got, want)
    assert first_uniforms(77, ks[:0], 3).shape == (0, 3)


def test_stream_keys_are_the_episodes_seed_sequences():
    """Episode k's sensing key (SPEC 12.1) is SeedSequence([seed, k, 1])'s first 64-bit word,
    for episode numbers of one and of two entropy words."""
    episodes = np.array([0, 1, 9, 2**32 - 1, 2**32, 2**40 + 3])
    for seed in (0, 2023, 2**63 - 1):
        want = [np.random.SeedSequence([seed, int(k), 1]).generate_state(1, np.uint64)[0]
                for k in episodes]  # fmt: skip
        np.testing.assert_array_equal(stream_keys(seed, episodes, 1), want)
        rngs = EpisodeRngs(seed, episodes, 0)
        np.testing.assert_array_equal(rngs.sense_keys, want)
    assert stream_keys(5, np.zeros(0, np.int64), 1).shape == (0,)


def test_int_words_match_numpys_entropy_and_refuse_negatives():
    for seed in SEEDS:
        ss = np.random.SeedSequence([seed])
        assert np.array_equal(np.random.SeedSequence(int_words(seed)).pool, ss.pool)
    with pytest.raises(ValueError, match="non-negative"):
        int_words(-1)


@pytest.mark.parametrize("drawn", [0, 1, 3])
def test_episode_rngs_continue_each_stream(drawn):
    ks = np.array([4, 0, 2**33], np.int64)
    rngs = EpisodeRngs(9, ks, drawn)
    assert len(rngs) == 3 and rngs[-1] is rngs[2] and rngs[0:2] == [rngs[0], rngs[1]]
    for b, k in enumerate(ks):
        whole = episode_rng(9, k).random(drawn + 4)
        assert np.array_equal(rngs[b].random(4), whole[drawn:])
    with pytest.raises(IndexError):
        rngs[3]


def test_initial_state_draws_what_one_generator_per_episode_draws():
    s = load_scenario("seed-montecarlo").replace(**{"attackers.count": 3})
    params = GameParams.from_scenario(s)
    ks = np.arange(5, 12)
    state, rngs = initial_state(s, params, ks, 40, 11)
    lo, hi = np.radians(s.attackers.approach_bearing_deg)
    u = np.stack([episode_rng(11, k).random(3) for k in ks])
    beta = lo + (hi - lo) * u
    beta[:, 0] = lo + (hi - lo) * (ks + u[:, 0]) / 40
    want = params.center + s.attackers.start_radius_km * np.stack([np.cos(beta), np.sin(beta)], -1)
    assert np.array_equal(state.attackers.pos, want)
    assert rngs.drawn == 3 and np.array_equal(rngs[1].random(2), episode_rng(11, 6).random(5)[3:])


def test_randomized_search_phase_draws_after_the_start():
    s = load_scenario("seed-montecarlo").replace(**{"search.randomize_phase": True})
    a = simulate(s, episodes=6, record=0, batch_size=6).episodes
    b = simulate(s, episodes=6, record=0, batch_size=2).episodes
    assert a.equals(b)
    plain = simulate(load_scenario("seed-montecarlo"), episodes=6, record=0).episodes
    assert not a["end_time_s"].equals(plain["end_time_s"])


def test_negative_seed_is_refused():
    from uavintercept import ScenarioError

    with pytest.raises(
        ScenarioError, match=r"seed: must be an integer in \[0, 2\*\*63\) \(got -4\)"
    ):
        simulate(load_scenario("seed-fig8"), seed=-4)
