"""Kill tests (issue 14): ``uavintercept experiment`` killed with SIGKILL at random moments,
then run again to the end, gives the tables of an uninterrupted run: no episode lost or counted
twice. Slow: each round starts a real process."""

from __future__ import annotations

import os
import signal
import subprocess
import sys
import time

import numpy as np
import pandas as pd
import pytest

from uavintercept import load_scenario, run_experiment

PAIRS, CHUNK = 12, 2


def command(scenario, out) -> list[str]:
    return [
        sys.executable, "-m", "uavintercept", "experiment", str(scenario),
        "--episodes", str(PAIRS), "--chunk-size", str(CHUNK), "--out", str(out),
    ]  # fmt: skip


@pytest.mark.slow
@pytest.mark.parametrize("seed", [1, 2])
def test_sigkill_at_random_moments_then_resume(tmp_path, seed):
    sc = load_scenario("seed-montecarlo").replace(t_max_s=600.0)
    scenario = tmp_path / "quick.toml"
    scenario.write_text(sc.to_toml())
    whole = run_experiment(sc, out=tmp_path / "whole", episodes=PAIRS, chunk_size=CHUNK)
    # how long one uninterrupted process takes here, to spread the kills over it
    started = time.perf_counter()
    subprocess.run(command(scenario, tmp_path / "timing"), check=True, capture_output=True)
    span = time.perf_counter() - started
    rng = np.random.default_rng(seed)
    out = tmp_path / "killed"
    kills = 0
    for delay in sorted(rng.uniform(0.3, 1.0, 6) * span):
        proc = subprocess.Popen(
            command(scenario, out), stdout=subprocess.DEVNULL, stderr=subprocess.PIPE
        )
        time.sleep(delay)
        if proc.poll() is None:
            os.kill(proc.pid, signal.SIGKILL)
            kills += 1
        proc.wait()
        if proc.returncode not in (0, -signal.SIGKILL):
            pytest.fail(f"the process failed: {proc.stderr.read().decode()}")
    assert kills >= 1
    final = subprocess.run(command(scenario, out), capture_output=True, text=True)
    assert final.returncode == 0, final.stderr
    episodes = pd.read_parquet(out / "episodes.parquet")
    assert len(episodes) == 2 * PAIRS
    assert not episodes.duplicated(["arm", "episode"]).any()
    for table in ("episodes.parquet", "pairs.parquet"):
        pd.testing.assert_frame_equal(
            pd.read_parquet(out / table), pd.read_parquet(tmp_path / "whole" / table)
        )
    assert len(whole.episodes) == 2 * PAIRS
    shown = sorted(p.name for p in out.iterdir() if not p.name.startswith("."))
    assert shown == [
        "chunks",
        "episodes.parquet",
        "experiment.json",
        "pairs.parquet",
        "statistics.json",
    ]
    assert (
        len([p for p in (out / "chunks").iterdir() if not p.name.startswith(".")])
        == 2 * PAIRS // CHUNK
    )
