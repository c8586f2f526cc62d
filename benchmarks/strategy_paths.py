"""Throughput of users' strategies beside the built-ins, measured in the same run.

- A user's strategy written as a Numba kernel (``examples/intercept_point.py``'s
  ``InterceptPointKernel``) against a built-in of similar work (``pure-pursuit``: the nearest
  tracked attacker, one arctangent), both in the fused driver against ``vo-evasion``.
  Target: the user's kernel at >= 0.8x the built-in's agent-steps/s.
- The same strategy in NumPy (``InterceptPointNumpy``, the Python loop) at B = 660 on two
  cores with the machine otherwise busy: a second process spins on one core while it runs.
  Target: >= 2e6 agent-steps/s.
- The study's pairing (``voronoi-defense`` against ``vo-evasion``) for reference.

Each row is the median of ``--repeats`` timed runs after one warm-up (which compiles).

Usage:
    python benchmarks/strategy_paths.py [--episodes 660] [--repeats 5]
"""

from __future__ import annotations

import argparse
import multiprocessing
import statistics
import sys
import time
from pathlib import Path

sys.path.insert(0, str(Path(__file__).parents[1] / "examples"))

from intercept_point import InterceptPointKernel, InterceptPointNumpy  # noqa: E402

from uavintercept import load_scenario, simulate  # noqa: E402

ROWS_KERNEL = ("pure-pursuit", InterceptPointKernel())  # the built-in, the user's of like work


def _spin(stop) -> None:
    x = 0
    while not stop.is_set():
        x += 1


def rate(scenario, defenders, episodes: int, repeats: int, fuse: bool = True) -> float:
    """Median agent-steps/s of ``simulate`` over ``repeats`` runs (after a warm-up)."""
    simulate(scenario, episodes=episodes, defenders=defenders, record=0, fuse=fuse)
    rates = []
    for _ in range(repeats):
        started = time.perf_counter()
        res = simulate(scenario, episodes=episodes, defenders=defenders, record=0, fuse=fuse)
        rates.append(res.summary()["agent_steps"] / (time.perf_counter() - started))
    return statistics.median(rates)


def main(argv: list[str] | None = None) -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--episodes", type=int, default=660)
    ap.add_argument("--repeats", type=int, default=5)
    args = ap.parse_args(argv)
    sc = load_scenario("seed-montecarlo")
    n, r = args.episodes, args.repeats
    study = rate(sc, "voronoi-defense", n, r)
    builtin = rate(sc, ROWS_KERNEL[0], n, r)
    user = rate(sc, ROWS_KERNEL[1], n, r)
    ctx = multiprocessing.get_context("spawn")
    stop = ctx.Event()
    busy = ctx.Process(target=_spin, args=(stop,), daemon=True)
    busy.start()
    try:
        numpy_busy = rate(sc, InterceptPointNumpy(), n, r)
    finally:
        stop.set()
        busy.join()
    numpy_idle = rate(sc, InterceptPointNumpy(), n, r)
    print(f"B = {n}, seed-montecarlo against vo-evasion, median of {r} runs, agent-steps/s")
    print(f"{'voronoi-defense (the study), fused':54s} {study:10.3e}")
    print(f"{'pure-pursuit (built-in kernel), fused':54s} {builtin:10.3e}")
    ok = "met" if user >= 0.8 * builtin else "NOT met"
    print(f"{'intercept point (user kernel), fused':54s} {user:10.3e}  "
          f"{user / builtin:.2f}x the built-in (target 0.8x: {ok})")  # fmt: skip
    ok = "met" if numpy_busy >= 2e6 else "NOT met"
    print(f"{'intercept point (user NumPy), loop, other core busy':54s} {numpy_busy:10.3e}  "
          f"(target 2e6: {ok})")  # fmt: skip
    print(f"{'intercept point (user NumPy), loop, machine idle':54s} {numpy_idle:10.3e}")


if __name__ == "__main__":
    main()
