"""The swarm figures of issue 25 (SPEC 11), measured in one run against their targets.

1. Setting up 1,000 defenders (the anchored partition, the sweeps, the first step) and one
   60 s episode of 1,000 defenders against one attacker (its set-up included), warm (the
   kernels compiled and loaded by a smaller run first), each in a fresh process; 4,096
   defenders (the limit) for one 10 s episode.
2. Throughput of the full stack at B = 660: ``swarm-32v16-waves`` beside the study's 4 v 1
   (``seed-montecarlo``), agent-steps per second, in the same run.
3. Per-step cost against N defenders and M attackers, N = 2M from 8 v 4 to 256 v 128
   (``scaling.scenario_for``: defenders on the chord, searching the whole region; the
   attackers ``vo-evasion``, the defence ``voronoi-defense`` with ``matching``): the fitted
   exponent of the cost against N·M (target: no faster than N·M, exponent <= ~1.1 with the
   N log N of the partition's and cells' sorting).

Usage:
    python3 benchmarks/swarms.py [--quick]

Timings are medians of three; the machine is shared, so the ratios of the same run are the
figures to compare. Nothing here asserts: it reports.
"""

from __future__ import annotations

import argparse
import os
import statistics
import subprocess
import sys
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parent))
from scaling import scenario_for  # noqa: E402
from throughput import met  # noqa: E402

from uavintercept import load_scenario  # noqa: E402
from uavintercept.game.simulate import simulate  # noqa: E402

SETUP_TARGET_S = 1.0
EPISODE_TARGET_S = 10.0
SWARM_TARGET = 1e6  # agent-steps/s, swarm-32v16-waves at B = 660


THOUSAND_CODE = """
import sys, time
sys.path.insert(0, {here!r})
from scaling import scenario_for
from uavintercept.game.simulate import simulate
simulate(scenario_for(8, 1).replace(t_max_s=2.0), episodes=1, record=0)  # the kernels loaded
big = scenario_for({n}, 1)
t = time.perf_counter()
simulate(big.replace(t_max_s=big.dt_s), episodes=1, record=0)  # plan, start and one step
setup = time.perf_counter() - t
t = time.perf_counter()
simulate(big.replace(t_max_s={t_max}), episodes=1, record=0)  # (its set-up included)
print(setup, time.perf_counter() - t)
"""


def thousand(quick: bool) -> None:
    """Each figure in a fresh process whose kernels are compiled and loaded first; the
    episode's time includes its own set-up."""
    print("== 1. A thousand defenders and more (one attacker) ==")
    here = str(Path(__file__).resolve().parent)
    rows = []
    for _ in range(1 if quick else 3):
        out = subprocess.run(
            [sys.executable, "-c", THOUSAND_CODE.format(here=here, n=1000, t_max=60.0)],
            capture_output=True, text=True, check=True,
        ).stdout  # fmt: skip
        rows.append([float(x) for x in out.split()])
    setup = statistics.median(r[0] for r in rows)
    episode = statistics.median(r[1] for r in rows)
    print(f"  1,000 defenders: set-up (partition, sweeps) and first step {setup:6.2f} s "
          f"(target < {SETUP_TARGET_S:.0f} s: {met(setup < SETUP_TARGET_S)})")  # fmt: skip
    print(f"  1,000 defenders: one 60 s episode, set-up included {episode:6.2f} s "
          f"(target < {EPISODE_TARGET_S:.0f} s: {met(episode < EPISODE_TARGET_S)})")  # fmt: skip
    out = subprocess.run(
        [sys.executable, "-c", THOUSAND_CODE.format(here=here, n=4096, t_max=10.0)],
        capture_output=True, text=True, check=True,
    ).stdout  # fmt: skip
    setup, episode = (float(x) for x in out.split())
    print(f"  4,096 defenders (the limit): set-up and first step {setup:6.2f} s, "
          f"one 10 s episode, set-up included {episode:6.2f} s")  # fmt: skip


def rate(scenario, batch: int, repeats: int) -> float:
    """Agent-steps per second of one batch of ``batch`` episodes (median of ``repeats``)."""
    simulate(scenario, episodes=4, record=0)
    rates = []
    for _ in range(repeats):
        r = simulate(scenario, episodes=batch, batch_size=batch, record=0)
        rates.append(r.agent_steps / r.wall_s)
    return statistics.median(rates)


def throughput(quick: bool) -> None:
    b = 660
    print(f"\n== 2. Full stack at B = {b}, agent-steps/s ==")
    repeats = 1 if quick else 3
    study = rate(load_scenario("seed-montecarlo"), b, repeats)
    swarm = rate(load_scenario("swarm-32v16-waves"), b, repeats)
    print(f"  seed-montecarlo (4 v 1)        {study:12.3g}")
    print(f"  swarm-32v16-waves (32 v 16)    {swarm:12.3g}   ({swarm / study:.2f}x the study's; "
          f"target >= {SWARM_TARGET:.0e}: {met(swarm >= SWARM_TARGET)})")  # fmt: skip


def scaling(quick: bool) -> None:
    b = 8 if quick else 16
    points = [(8, 4), (16, 8), (32, 16), (64, 32), (128, 64), (256, 128)]
    print(f"\n== 3. Per-step cost against N and M (N = 2M, B = {b}, 300 s episodes) ==")
    print(f"  {'N':>5s} {'M':>4s} {'N*M':>7s} {'ms/step':>9s} {'us/episode-step':>16s}")
    xs, ys = [], []
    for n, m in points:
        sc = scenario_for(n, m).replace(t_max_s=300.0, **{"defense.assignment": "matching"})
        simulate(sc.replace(t_max_s=2.0), episodes=2, record=0)  # first-call costs
        walls = []
        for _ in range(1 if quick else 3):
            r = simulate(sc, episodes=b, batch_size=b, record=0)
            steps = int(round(r.episodes["end_time_s"].max() / sc.dt_s))
            walls.append(r.wall_s / steps)
        ms = statistics.median(walls) * 1e3
        print(f"  {n:5d} {m:4d} {n * m:7d} {ms:9.3f} {ms * 1e3 / b:16.1f}")
        xs.append(n * m)
        ys.append(ms)
    slope = np.polyfit(np.log(xs), np.log(ys), 1)[0]
    tail = np.polyfit(np.log(xs[-3:]), np.log(ys[-3:]), 1)[0]
    print(f"  fitted exponent against N*M: {slope:.2f} over all points, {tail:.2f} over the "
          f"last three (target: no faster than N*M, <= ~1.1: {met(tail <= 1.1)})")  # fmt: skip


def main(argv: list[str] | None = None) -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--quick", action="store_true", help="one repeat, smaller batches")
    args = ap.parse_args(argv)
    print(f"{os.cpu_count()} cores, load average {os.getloadavg()[0]:.2f}")
    thousand(args.quick)
    throughput(args.quick)
    scaling(args.quick)


if __name__ == "__main__":
    main()
