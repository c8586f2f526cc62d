"""The limits of ``config.limits``, as the library applies them (the command line's are in the
fuzz corpus)."""

from __future__ import annotations

import warnings

import numpy as np
import pytest

from uavintercept import ScenarioError, load_scenario, run_experiment, simulate
from uavintercept.config import limits


def test_seeds_are_integers_below_2_to_the_63():
    assert limits.check_seed(np.int64(5)) == 5 and limits.check_seed(2**63 - 1) == 2**63 - 1
    for bad in (2**63, -1, True, 7.0, "7", None, np.float64(3)):
        with pytest.raises(ScenarioError, match=r"seed: must be an integer in \[0, 2\*\*63\)"):
            limits.check_seed(bad)


@pytest.mark.parametrize(
    "kwargs,words",
    [
        ({"seed": 2**63}, "seed: must be an integer in [0, 2**63)"),
        ({"episodes": 10**12}, "episodes: must be an integer from 1 to 10,000,000"),
        ({"batch_size": 0}, "batch_size: must be an integer from 1 to 100,000"),
        ({"record": -1}, "record: must be an integer from 0 to 10,000"),
        ({"record": [1, 1]}, "with repeats"),
        ({"record": "all"}, "record: must be a count or a list"),
        ({"first_episode": 2**63}, "first_episode"),
        ({"total_episodes": 0}, "total_episodes"),
    ],
)
def test_simulate_refuses_before_any_work(kwargs, words):
    with pytest.raises(ScenarioError) as err:
        simulate(load_scenario("seed-fig8"), **kwargs)
    assert words in str(err.value)


def test_run_experiment_refuses_before_writing(tmp_path):
    sc = load_scenario("seed-montecarlo")
    for kwargs in ({"seed": 2**63}, {"episodes": 0}, {"chunk_size": 10**9}):
        with pytest.raises(ScenarioError):
            run_experiment(sc, out=tmp_path / "x", **kwargs)
    assert not (tmp_path / "x").exists()


def test_a_large_run_warns_with_its_estimate():
    with pytest.warns(UserWarning, match=r"large: up to 1\.5e\+11 agent-steps .* about 4\.2 h"):
        work = limits.warn_if_large(episodes=10_000_000, steps=3000, agents=5)
    assert work == 1.5e11
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        limits.warn_if_large(episodes=660, steps=3000, agents=5)  # the study's: no warning


def test_steps_bound_and_the_scenario_limits():
    sc = load_scenario("seed-fig8")
    exact = sc.replace(dt_s=2.0**-10, t_max_s=limits.MAX_STEPS * 2.0**-10)  # (exact in binary)
    assert exact.steps == limits.MAX_STEPS
    for changes, words in (
        ({"dt_s": 1e-12}, "t_max_s / dt_s: at most 10,000,000 time steps"),
        ({"experiment.seed": 2**63}, "beyond 64 bits"),
        ({"experiment.pairs": limits.MAX_EPISODES + 1}, "experiment.pairs"),
        ({"defenders.count": limits.MAX_AGENTS + 1}, "defenders.count"),
        ({"t_max_s": 2e9}, "at most 1e9 in magnitude"),
        ({"seed": np.float64(1.0)}, "seed: Input should be a valid integer"),
    ):
        with pytest.raises(ScenarioError, match=words.replace("(", r"\(").replace("+", r"\+")):
            sc.replace(**changes)
