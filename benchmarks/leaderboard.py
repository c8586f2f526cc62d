"""The standard suite for the built-in defences: wall time on 1 and on 2 Dask workers.

Runs ``uavintercept leaderboard`` (``experiments.leaderboard``) over the standard suite
(standard-v2) at its own episode counts for the built-in defences, on a warm
``distributed.LocalCluster`` of one worker and then of two (one thread each; the same run,
the cache warmed by a first small play), and prints each wall time beside the one-worker
baseline. Targets (issue 27): under 10 minutes, and at least 1.5x faster on two workers
than on one.

Usage: python3 benchmarks/leaderboard.py [--episodes N]
"""

from __future__ import annotations

import argparse
import os
import tempfile
import time
from pathlib import Path

from uavintercept.experiments.leaderboard import STANDARD, load_suite, make_plan, play


def timed(plan, out: Path, workers: int) -> float:
    from distributed import LocalCluster

    with LocalCluster(n_workers=workers, threads_per_worker=1, processes=True,
                      host="127.0.0.1", dashboard_address=None) as cluster:  # fmt: skip
        play(make_plan(plan.suite, plan.side, list(plan.entries), None, 2),
             out=out / f"warm-{workers}", scheduler=cluster.scheduler_address)  # fmt: skip
        began = time.perf_counter()
        play(plan, out=out / f"run-{workers}", scheduler=cluster.scheduler_address)
        return time.perf_counter() - began


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--episodes", type=int, default=None, help="episodes per task")
    args = ap.parse_args()
    plan = make_plan(load_suite(STANDARD), "defenders", None, None, args.episodes)
    print(f"{STANDARD}, {', '.join(plan.entries)}: {len(plan.cells)} cells, "
          f"{len(plan.blocks())} blocks; load average {os.getloadavg()[0]:.1f}")  # fmt: skip
    with tempfile.TemporaryDirectory() as tmp:
        one = timed(plan, Path(tmp), 1)
        two = timed(plan, Path(tmp), 2)
    print(f"{'run':<34} {'wall':>8} {'x 1 worker':>10}")
    print(f"{'LocalCluster, 1 worker (baseline)':<34} {one:7.1f}s {1.0:10.2f}")
    print(f"{'LocalCluster, 2 workers':<34} {two:7.1f}s {one / two:10.2f}")
    print(f"targets: under 600 s ({'met' if max(one, two) < 600 else 'NOT met'}), 2 workers "
          f">= 1.5x ({'met' if one / two >= 1.5 else 'NOT met'}); load average "
          f"{os.getloadavg()[0]:.1f} at the end")  # fmt: skip


if __name__ == "__main__":
    main()
