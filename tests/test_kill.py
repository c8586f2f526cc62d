"""Kill tests (issue 14): ``uavintercept experiment`` killed with SIGKILL at random moments,
then run again to the end, gives the tables of an uninterrupted run: no episode lost or counted
twice. Slow: each round starts a real process."""

from __future__ import annotations

import contextlib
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


SWEEP = """
[sweep]
scenario = "seed-montecarlo"
episodes = 6
seed = 11
block = 2
set = { t_max_s = 600.0 }

[[sweep.axis]]
key = "capture_radius_km"
values = [1.0, 2.0]
"""  # 2 cells x 3 blocks = 6 tasks


@pytest.mark.slow
def test_sweep_sigkill_at_random_moments_then_resume(tmp_path):
    """The same for ``uavintercept sweep`` run in its own process (``--workers 1``: no
    cluster processes outlive a killed client)."""
    from uavintercept import run_sweep

    f = tmp_path / "grid.toml"
    f.write_text(SWEEP)
    whole = run_sweep(f, out=tmp_path / "whole", workers=1, figures=False)
    args = [sys.executable, "-m", "uavintercept", "sweep", str(f), "--workers", "1", "--no-figures"]
    started = time.perf_counter()
    subprocess.run([*args, "--out", str(tmp_path / "timing")], check=True, capture_output=True)
    span = time.perf_counter() - started
    out, kills = tmp_path / "killed", 0
    for delay in sorted(np.random.default_rng(3).uniform(0.3, 1.0, 5) * span):
        proc = subprocess.Popen([*args, "--out", str(out)], stdout=subprocess.DEVNULL)
        time.sleep(delay)
        if proc.poll() is None:
            os.kill(proc.pid, signal.SIGKILL)
            kills += 1
        proc.wait()
        assert proc.returncode in (0, -signal.SIGKILL)
    assert kills >= 1
    subprocess.run([*args, "--out", str(out)], check=True, capture_output=True)
    pd.testing.assert_frame_equal(pd.read_parquet(out / "cells.parquet"), whole.cells)
    episodes = pd.read_parquet(out / "episodes")
    episodes["cell"] = episodes["cell"].astype("int64")
    episodes = episodes.sort_values(["cell", "arm", "episode"], kind="stable")
    pd.testing.assert_frame_equal(episodes.reset_index(drop=True), whole.episodes())
    assert not episodes.duplicated(["cell", "arm", "episode"]).any()


def _kill_with_children(proc: subprocess.Popen) -> None:
    """SIGKILL the client and then the local cluster's processes it started (a killed
    client's workers would outlive it)."""
    import psutil

    try:
        children = psutil.Process(proc.pid).children(recursive=True)
    except psutil.NoSuchProcess:
        children = []
    os.kill(proc.pid, signal.SIGKILL)
    for child in children:
        with contextlib.suppress(psutil.NoSuchProcess):
            child.send_signal(signal.SIGKILL)


@pytest.mark.slow
def test_sweep_on_a_local_cluster_sigkill_at_random_moments_then_resume(tmp_path):
    """``uavintercept sweep --workers 2`` (a Dask LocalCluster of two worker processes),
    killed with its cluster at random moments, then run to the end: the tables of an
    uninterrupted sweep, every episode once."""
    from uavintercept import run_sweep

    f = tmp_path / "grid.toml"
    f.write_text(SWEEP)
    whole = run_sweep(f, out=tmp_path / "whole", workers=1, figures=False)
    args = [sys.executable, "-m", "uavintercept", "sweep", str(f), "--workers", "2", "--no-figures"]
    started = time.perf_counter()
    subprocess.run([*args, "--out", str(tmp_path / "timing")], check=True, capture_output=True)
    span = time.perf_counter() - started
    out, kills = tmp_path / "killed", 0
    for delay in sorted(np.random.default_rng(5).uniform(0.4, 1.0, 4) * span):
        proc = subprocess.Popen(
            [*args, "--out", str(out)], stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL
        )
        time.sleep(delay)
        if proc.poll() is None:
            _kill_with_children(proc)
            kills += 1
        proc.wait(timeout=60)
        assert proc.returncode in (0, -signal.SIGKILL)
    assert kills >= 1
    final = subprocess.run([*args, "--out", str(out)], capture_output=True, text=True)
    assert final.returncode == 0, final.stderr[-2000:]
    pd.testing.assert_frame_equal(pd.read_parquet(out / "cells.parquet"), whole.cells)
    episodes = pd.read_parquet(out / "episodes")
    episodes["cell"] = episodes["cell"].astype("int64")
    episodes = episodes.sort_values(["cell", "arm", "episode"], kind="stable")
    pd.testing.assert_frame_equal(episodes.reset_index(drop=True), whole.episodes())
    assert not episodes.duplicated(["cell", "arm", "episode"]).any()
