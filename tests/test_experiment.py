"""Paired experiments: pairing, resuming, refusing foreign directories, statistics."""

from __future__ import annotations

import json

import numpy as np
import pandas as pd
import pytest

from uavintercept import run_experiment, simulate
from uavintercept.experiments import paired as experiment
from uavintercept.experiments.stats import paired_statistics, wilson_interval
from uavintercept.records.output import OutputError


@pytest.fixture
def quick(montecarlo):
    return montecarlo.replace(t_max_s=900.0)


def test_pairs_share_initial_states(quick, tmp_path):
    res = run_experiment(quick, out=tmp_path / "x", episodes=6, chunk_size=4)
    ep = res.episodes
    on = ep[ep.arm == "evasion"].set_index("episode")
    off = ep[ep.arm == "no_evasion"].set_index("episode")
    np.testing.assert_array_equal(
        on["attacker_start_bearing_deg"], off["attacker_start_bearing_deg"]
    )
    # the no-evasion arm is the same as simulating the scenario with evasion disabled
    direct = simulate(
        quick.replace(**{"evasion.enabled": False}),
        episodes=6,
        record=0,
        seed=quick.experiment.seed,
    ).episodes
    np.testing.assert_array_equal(off["end_time_s"].to_numpy(), direct["end_time_s"].to_numpy())
    assert len(res.pairs) == 6
    assert json.loads((tmp_path / "x" / "statistics.json").read_text())["n_pairs"] == 6


def test_interrupted_run_resumes_to_the_same_table(quick, tmp_path, monkeypatch):
    whole = run_experiment(quick, out=tmp_path / "whole", episodes=6, chunk_size=2)

    def stop_after_two(done, total):
        if done == 2:
            raise KeyboardInterrupt

    with pytest.raises(KeyboardInterrupt):
        run_experiment(
            quick, out=tmp_path / "part", episodes=6, chunk_size=2, on_chunk=stop_after_two
        )
    chunks = sorted(p.name for p in (tmp_path / "part" / "chunks").iterdir())
    assert chunks == ["evasion-000000.parquet", "evasion-000002.parquet"]
    assert not (tmp_path / "part" / "episodes.parquet").exists()
    kept = {p: p.stat().st_mtime_ns for p in (tmp_path / "part" / "chunks").iterdir()}
    calls, simulated = [], []
    real_simulate = experiment.simulate
    monkeypatch.setattr(
        experiment, "simulate", lambda *a, **k: simulated.append(1) or real_simulate(*a, **k)
    )
    resumed = run_experiment(
        quick,
        out=tmp_path / "part",
        episodes=6,
        chunk_size=2,
        on_chunk=lambda d, t: calls.append(d),
    )
    pd.testing.assert_frame_equal(whole.episodes, resumed.episodes)
    assert calls == [1, 2, 3, 4, 5, 6]
    assert len(simulated) == 4  # only the four missing chunks ran again
    assert {p: p.stat().st_mtime_ns for p in kept} == kept  # the finished ones untouched


def test_refuses_other_experiment_unless_forced(quick, tmp_path):
    out = tmp_path / "x"
    run_experiment(quick, out=out, episodes=2)
    with pytest.raises(OutputError, match="another experiment.*--force"):
        run_experiment(quick.replace(capture_radius_km=2.0), out=out, episodes=2)
    res = run_experiment(quick.replace(capture_radius_km=2.0), out=out, episodes=2, force=True)
    assert len(res.pairs) == 2
    foreign = tmp_path / "foreign"
    foreign.mkdir()
    (foreign / "a.txt").write_text("x")
    with pytest.raises(OutputError, match="not written by uavintercept"):
        run_experiment(quick, out=foreign, episodes=2)


def test_paired_statistics_by_hand():
    pairs = pd.DataFrame(
        {
            "outcome_a": ["captured", "captured", "captured", "breached", "captured"],
            "outcome_b": ["captured", "captured", "captured", "captured", "breached"],
            "end_time_s_a": [10.0, 20.0, 30.0, 5.0, 7.0],
            "end_time_s_b": [9.0, 21.0, 25.0, 6.0, 8.0],
        }
    )
    st = paired_statistics(pairs, "a", "b")
    assert st["n_both_captured"] == 3
    assert st["delta_t_s"] == [1.0, -1.0, 5.0]
    assert st["p_positive"] == pytest.approx(2 / 3)
    assert st["max"] == 5.0 and st["median"] == 1.0
    assert st["p_le_5_84"] == 1.0
    assert st["outcome_table"]["captured"]["breached"] == 1
    assert st["outcome_table"]["breached"]["captured"] == 1
    lo, hi = wilson_interval(305, 330)
    assert lo == pytest.approx(0.8906, abs=1e-4) and hi == pytest.approx(0.9482, abs=1e-4)
