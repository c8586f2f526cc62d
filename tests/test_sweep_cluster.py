"""Sweeps on real Dask clusters of processes (slow: every worker process starts Python, imports
the package and loads the Numba cache).

The same tables from one process, a ``LocalCluster`` of two workers and an external cluster
(``dask scheduler`` and two ``dask worker`` processes on 127.0.0.1); a worker killed with
SIGKILL mid-sweep; the client killed with SIGKILL and the sweep resumed.
"""

from __future__ import annotations

import contextlib
import json
import logging
import os
import signal
import subprocess
import sys
import time
from pathlib import Path

import pandas as pd
import pytest

from uavintercept import run_sweep

pytestmark = pytest.mark.slow

SWEEP = """
[sweep]
scenario = "seed-montecarlo"
episodes = 12
seed = 5
block = 4
set = { t_max_s = 1200.0 }

[[sweep.axis]]
key = "defenders.max_turn_rate_deg_s"
values = [5, 10, 25]

[[sweep.axis]]
key = "capture_radius_km"
values = [1.0, 2.0]
"""  # 6 cells x 3 blocks = 18 tasks


@pytest.fixture(scope="module")
def sweep_file(tmp_path_factory):
    path = tmp_path_factory.mktemp("sweep") / "grid.toml"
    path.write_text(SWEEP)
    return path


@pytest.fixture(scope="module")
def reference(sweep_file, tmp_path_factory):
    """The sweep run in this process: the tables every engine must give."""
    return run_sweep(sweep_file, out=tmp_path_factory.mktemp("ref") / "o", workers=1, figures=False)


def cli(*args: str, **kwargs) -> subprocess.Popen:
    return subprocess.Popen([sys.executable, "-m", "uavintercept", *args], **kwargs)


def same_tables(out: Path, reference) -> None:
    pd.testing.assert_frame_equal(pd.read_parquet(out / "cells.parquet"), reference.cells)
    episodes = pd.read_parquet(out / "episodes")
    episodes["cell"] = episodes["cell"].astype("int64")
    episodes = episodes.sort_values(["cell", "arm", "episode"], kind="stable").reset_index(
        drop=True
    )
    pd.testing.assert_frame_equal(episodes, reference.episodes())


def test_two_local_workers_give_the_same_tables(sweep_file, reference, tmp_path):
    res = run_sweep(sweep_file, out=tmp_path / "o", workers=2, figures=False)
    assert res.tasks_run == 18
    same_tables(tmp_path / "o", reference)


def test_external_scheduler_and_two_workers(sweep_file, reference, tmp_path):
    info = tmp_path / "scheduler.json"
    dask = [sys.executable, "-m", "dask"]
    quiet = {"stdout": subprocess.DEVNULL, "stderr": subprocess.DEVNULL}
    procs = [
        subprocess.Popen(
            [*dask, "scheduler", "--host", "127.0.0.1", "--port", "0", "--no-dashboard"]
            + ["--scheduler-file", str(info)],
            **quiet,
        )
    ]
    try:
        for _ in range(600):
            if info.is_file() and info.stat().st_size:
                break
            time.sleep(0.1)
        address = json.loads(info.read_text())["address"]
        assert address.startswith("tcp://127.0.0.1:")
        for _ in range(2):
            procs.append(
                subprocess.Popen(
                    [*dask, "worker", address, "--nthreads", "1", "--host", "127.0.0.1"]
                    + ["--no-dashboard"],
                    **quiet,
                )
            )
        run = cli("sweep", str(sweep_file), "--out", str(tmp_path / "o"), "--scheduler", address)
        assert run.wait(timeout=600) == 0
        same_tables(tmp_path / "o", reference)
    finally:
        for p in reversed(procs):
            p.send_signal(signal.SIGTERM)
        for p in procs:
            try:
                p.wait(timeout=30)
            except subprocess.TimeoutExpired:
                p.kill()


def test_worker_killed_mid_sweep_still_gives_the_same_tables(sweep_file, reference, tmp_path):
    from distributed import Client, LocalCluster

    killed = []
    with (
        LocalCluster(
            n_workers=2,
            threads_per_worker=1,
            host="127.0.0.1",
            dashboard_address=None,
            silence_logs=logging.CRITICAL,
        ) as cluster,
        Client(cluster) as client,
    ):

        def kill_a_busy_worker(p):
            # From the second result on, kill the first worker found holding a task. No wait
            # here: the sweep submits its next task only after this returns, so the tasks in
            # flight can all finish while this waits, and then no worker would hold one.
            if p.tasks_done < 2 or killed:
                return
            busy = {w: keys for w, keys in client.processing().items() if keys}
            if not busy:
                return
            worker, keys = next(iter(busy.items()))
            pid = client.run(os.getpid, workers=[worker])[worker]
            os.kill(pid, signal.SIGKILL)
            killed.append((pid, keys))

        res = run_sweep(
            sweep_file,
            out=tmp_path / "o",
            scheduler=cluster.scheduler_address,
            figures=False,
            on_progress=kill_a_busy_worker,
        )
    assert killed, "no worker was killed"
    assert res.tasks_run == 18
    same_tables(tmp_path / "o", reference)


def test_client_killed_then_resumed(sweep_file, reference, tmp_path):
    import psutil

    out = tmp_path / "o"
    run = cli(
        "sweep", str(sweep_file), "--out", str(out), "--workers", "2", stderr=subprocess.DEVNULL
    )
    try:
        for _ in range(3000):
            if len(list(out.glob("episodes/*/*.parquet"))) >= 3 or run.poll() is not None:
                break
            time.sleep(0.05)
        children = psutil.Process(run.pid).children(recursive=True)
        os.kill(run.pid, signal.SIGKILL)
        for child in children:  # the local cluster's processes, which the client started
            with contextlib.suppress(psutil.NoSuchProcess):
                child.send_signal(signal.SIGKILL)
        run.wait(timeout=60)
    finally:
        if run.poll() is None:
            run.kill()
    assert run.returncode == -signal.SIGKILL
    kept = {p: p.stat().st_mtime_ns for p in out.glob("episodes/*/*.parquet")}
    assert 3 <= len(kept) < 18 and not (out / "cells.parquet").exists()
    again = cli(
        "sweep",
        str(sweep_file),
        "--out",
        str(out),
        "--workers",
        "1",
        stdout=subprocess.PIPE,
        text=True,
    )
    stdout, _ = again.communicate(timeout=600)
    assert again.returncode == 0
    assert f"{18 - len(kept)} tasks run, {len(kept)} already done" in stdout
    assert {p: p.stat().st_mtime_ns for p in kept} == kept
    same_tables(out, reference)
