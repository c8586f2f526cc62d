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


def test_the_other_commands_limits_are_documented_beside_runs():
    """docs/model.md#limits states every limit of sweep, calibrate, hj and replay with the
    value the code checks (a changed constant fails here until the table is changed)."""
    from pathlib import Path

    from uavintercept.hj.spec import SOLVE_BYTES_PER_NODE, SOLVE_BYTES_PER_NODE_SLICE

    text = (Path(__file__).parents[1] / "docs" / "model.md").read_text()
    section = text[text.index("## Limits") : text.index("## Errors and exit status")]
    for value in (
        limits.MAX_SWEEP_CELLS,
        limits.MAX_CELL_EPISODES,
        limits.MAX_SWEEP_TASKS,
        limits.MAX_TRIALS,
        limits.MAX_FINAL,
        limits.MAX_PARAMS,
        limits.MAX_HJ_STARTS,
        limits.MAX_REPLAY_AGENT_STEPS,
        limits.MAX_EPISODES,
    ):
        assert f"{value:,}" in section, value
    assert limits.MAX_SWEEP_EPISODES == 10**8 and "10⁸" in section
    assert limits.MAX_CALIBRATION_EPISODES == 10**8
    assert f"{limits.WORKERS_PER_CORE} per core" in section
    assert f"1 to {limits.MAX_RUNGS} strictly increasing" in section
    assert f"at most {limits.MAX_HJ_BYTES >> 30} GiB" in section
    assert f"{SOLVE_BYTES_PER_NODE} + {SOLVE_BYTES_PER_NODE_SLICE} × (slices + 1)" in section
    assert f"at most {limits.MAX_HJ_SOLVES - 1} rows" in section
    assert f"{limits.MAX_HJ_SLICES} headings" in section
    assert f"at most {limits.MAX_PAIRINGS} pairings" in section
    assert f"at most {limits.MAX_REPLAY_EPISODES};" in section


def test_an_hj_solve_is_refused_by_its_memory_before_jax():
    """The estimate (nodes x (bytes a node + bytes a node and slice)) against the limit:
    the default grid fits, the issue's 10^5-cubed grid and a 10^9 s horizon do not."""
    from uavintercept.hj import HJError
    from uavintercept.hj.spec import GridSpec, Kinematics, SolveSpec

    k = Kinematics.from_scenario(load_scenario("seed-fig8"))
    default = SolveSpec(k)
    assert default.memory_bytes() == 61 * 61 * 36 * (320 + 16 * 61) < limits.MAX_HJ_BYTES
    with pytest.raises(HJError, match=r"1,000,000,000,000,000 nodes x 61 slices.*at most 8 GiB"):
        SolveSpec(k, grid=GridSpec((100_000, 100_000, 100_000)))
    with pytest.raises(HJError, match="at most 8 GiB"):
        SolveSpec(k, horizon_s=1e9)


def test_a_calibration_is_bounded_by_its_episodes(tmp_path):
    """The bound counts every rung's pairs of every trial, then the final stage; above 10^8
    the file is refused before anything is written."""
    from calibrate_files import tiny_file

    from uavintercept.experiments.calibrate.model import CalibrationError, load_calibration
    from uavintercept.experiments.calibrate.size import check_size, episodes_bound

    with warnings.catch_warnings():
        warnings.simplefilter("ignore", UserWarning)
        cal, mc, _ = load_calibration(tiny_file(tmp_path, trials=3))
    bound = episodes_bound(cal, 3)  # rungs [3, 6], final: top 1 x 2 seeds x 4 pairs
    assert bound["search"] == 3 * (2 * (3 + 6) + 2)
    assert bound["final"] == 1 * 2 * (2 * 4 + 1)
    assert bound["total"] == bound["search"] + bound["final"] + bound["sensitivity"]
    assert check_size(cal, 3, mc, "tiny.toml") == bound["total"]
    with pytest.raises(CalibrationError, match="at most 100,000,000 episodes"):
        check_size(cal.model_copy(update={"budget": cal.budget.model_copy(
            update={"rungs": [3, 9_000_000]})}), 10, mc, "tiny.toml")  # fmt: skip
