"""Sweep throughput and memory: Dask workers against ``simulate`` in one process, same episodes.

The sweep is ``examples/sweeps/turn-rate-capture-radius.toml`` (40 cells x 330 episodes) unless
``--file`` names another. In one run, on the same machine:

1. baseline: ``simulate`` on every cell's episodes (the cell's scenario and seed) in this
   process, its kernel on all of Numba's threads (one per core), and on one thread; then
   ``run_sweep(workers=1)``, in this process without Dask (tasks, files and tables alone);
2. ``run_sweep(workers=2)``, as the command line runs it: LocalCluster start, workers loading
   the Numba cache, tasks, files, ``cells.parquet`` (figures off);
3. ``run_sweep`` on an already started and warmed LocalCluster of 1 worker, then of 2 workers
   (one thread each): the cost of tasks, scheduling and writing alone;
4. memory: the workers' peak RSS and the client's RSS growth, for this sweep and for one of
   ``--small-cells`` of its cells (the same task size): bounded by the task, not the cells.

Targets (issue 16): 2 workers >= 1.6x one worker; the sweep's agent-steps/s >= 0.8x the
baseline's. Usage::

    python benchmarks/sweep_scaling.py [--file SWEEP.toml] [--small-cells 8]
"""

from __future__ import annotations

import argparse
import logging
import os
import resource
import shutil
import tempfile
import threading
import time
from pathlib import Path

import psutil

from uavintercept.experiments.sweep import load_design, run_sweep
from uavintercept.experiments.sweep.model import read_sweep
from uavintercept.game.simulate import simulate

EXAMPLE = Path(__file__).resolve().parents[1] / "examples/sweeps/turn-rate-capture-radius.toml"


def warm() -> int:
    """Load the package and its Numba cache in a worker (outside the timings)."""
    from uavintercept import load_scenario
    from uavintercept.game.simulate import simulate as sim

    sim(load_scenario("seed-montecarlo").replace(t_max_s=60.0), episodes=1, record=0)
    return 0


def peak_rss_mb() -> float:
    """This process's peak resident memory, MB."""
    return resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024


class RssSampler:
    """The largest RSS of this process while the block runs (sampled every 50 ms), MB."""

    def __enter__(self):
        self.proc, self.start, self.peak = psutil.Process(), 0.0, 0.0
        self.start = self.peak = self.proc.memory_info().rss / 2**20
        self.stop = threading.Event()
        self.thread = threading.Thread(target=self._run, daemon=True)
        self.thread.start()
        return self

    def _run(self):
        while not self.stop.wait(0.05):
            self.peak = max(self.peak, self.proc.memory_info().rss / 2**20)

    def __exit__(self, *exc):
        self.stop.set()
        self.thread.join()


def baseline(path: Path, threads: int | None = None) -> tuple[float, int]:
    """Wall time and agent-steps of ``simulate`` on every cell's episodes, in this process,
    on ``threads`` Numba threads (default: all)."""
    import numba

    design, _ = load_design(path)
    n = design.sweep.episodes
    previous = numba.get_num_threads()
    numba.set_num_threads(threads or previous)
    try:
        started, steps = time.perf_counter(), 0
        for cell in design.cells:
            for _, scenario in cell.arms:
                steps += simulate(scenario, episodes=n, seed=cell.seed, record=0).agent_steps
    finally:
        numba.set_num_threads(previous)
    return time.perf_counter() - started, steps


def on_cluster(path: Path, out: Path, workers: int) -> dict:
    """``run_sweep`` on a started, warmed LocalCluster: wall, agent-steps, memory."""
    import dask
    from distributed import Client, LocalCluster

    from uavintercept.experiments.sweep.engines import LOCAL_WORKER_CONFIG

    with (
        dask.config.set(LOCAL_WORKER_CONFIG),  # as run_sweep starts its LocalCluster
        LocalCluster(
            n_workers=workers,
            threads_per_worker=1,
            host="127.0.0.1",
            dashboard_address=None,
            silence_logs=logging.ERROR,
        ) as cluster,
        Client(cluster) as client,
    ):
        client.run(warm)
        with RssSampler() as rss:
            started = time.perf_counter()
            res = run_sweep(path, out=out, scheduler=cluster.scheduler_address, figures=False)
            wall = time.perf_counter() - started
        worker_mb = max(client.run(peak_rss_mb).values())
    return {
        "wall": wall,
        "steps": res.agent_steps,
        "worker_mb": worker_mb,
        "client_mb": rss.peak - rss.start,
    }


def smaller(path: Path, cells: int, folder: Path) -> Path:
    """The sweep cut to its first axis's first values, about ``cells`` cells, same tasks."""
    model, text = read_sweep(path)
    axis = model.sweep.axis
    per = len(load_design(path)[0].cells) // len(axis[0].points())
    keep = max(1, cells // per)
    values = axis[0].points()[:keep]
    first = axis[0].model_copy(update={"values": values, "linspace": None, "logspace": None})
    sweep = model.sweep.model_copy(update={"axis": [first, *axis[1:]]})
    import tomli_w

    data = model.model_copy(update={"sweep": sweep}).model_dump(mode="json", exclude_none=True)
    beside = path.parent / model.sweep.scenario
    data["sweep"]["scenario"] = str(beside.resolve()) if beside.is_file() else model.sweep.scenario
    small = folder / "small.toml"
    small.write_text(tomli_w.dumps(data))
    return small


def load(when: str) -> str:
    """The machine's load average (other work on the cores moves every figure)."""
    one, five, fifteen = os.getloadavg()
    return f"load average at the {when} (1, 5, 15 min): {one:.1f} {five:.1f} {fifteen:.1f}"


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--file", type=Path, default=EXAMPLE)
    parser.add_argument("--small-cells", type=int, default=8)
    args = parser.parse_args()
    work = Path(tempfile.mkdtemp(prefix="sweep-bench-"))
    try:
        design, _ = load_design(args.file)
        cells, n = len(design.cells), design.sweep.episodes
        print(f"sweep {args.file.name}: {cells} cells x {n} episodes x {len(design.arms)} arm(s)")
        print(load("start"))
        warm()
        base_s, base_steps = baseline(args.file)
        base1_s, _ = baseline(args.file, threads=1)
        started = time.perf_counter()
        run_sweep(args.file, out=work / "here", workers=1, figures=False)
        here_s = time.perf_counter() - started
        started = time.perf_counter()
        cold = run_sweep(args.file, out=work / "cold", workers=2, figures=False)
        cold_s = time.perf_counter() - started
        one = on_cluster(args.file, work / "one", 1)
        two = on_cluster(args.file, work / "two", 2)
        small = on_cluster(smaller(args.file, args.small_cells, work), work / "small", 2)
        small_cells = len(load_design(work / "small.toml")[0].cells)
        assert cold.agent_steps == one["steps"] == two["steps"] == base_steps
        rate = base_steps / base_s
        print(f"agent-steps: {base_steps:.4g}")
        rows = [
            ("simulate, one process (baseline)", base_s, rate),
            ("simulate, one process, one Numba thread", base1_s, base_steps / base1_s),
            ("sweep, --workers 1 (in-process, no Dask)", here_s, base_steps / here_s),
            ("sweep, --workers 2 (cluster start included)", cold_s, base_steps / cold_s),
            ("sweep, warm LocalCluster, 1 worker", one["wall"], base_steps / one["wall"]),
            ("sweep, warm LocalCluster, 2 workers", two["wall"], base_steps / two["wall"]),
        ]
        for name, wall, r in rows:
            print(f"  {name:46s} {wall:8.1f} s  {r:10.4g} agent-steps/s  {r / rate:5.2f}x baseline")
        speedup = one["wall"] / two["wall"]
        verdict = "met" if speedup >= 1.6 else "NOT met"
        print(f"2 workers / 1 worker: {speedup:.2f}x (target 1.6x: {verdict})")
        ratio = (base_steps / two["wall"]) / rate
        verdict = "met" if ratio >= 0.8 else "NOT met"
        print(f"sweep (warm, 2 workers) / simulate: {ratio:.2f}x (target 0.8x: {verdict})")
        print(f"sweep, 1 worker / simulate, one thread: {base1_s / one['wall']:.2f}x")
        print(f"sweep, in-process / simulate: {base_s / here_s:.2f}x")
        cold_ratio = (base_steps / cold_s) / rate
        print(f"sweep (--workers 2, from cold) / simulate: {cold_ratio:.2f}x")
        print(load("end"))
        for m, c in ((two, cells), (small, small_cells)):
            print(
                f"memory, {c:4d} cells: worker peak RSS {m['worker_mb']:.0f} MB, "
                f"client RSS growth {m['client_mb']:.0f} MB"
            )
    finally:
        shutil.rmtree(work, ignore_errors=True)


if __name__ == "__main__":
    main()
