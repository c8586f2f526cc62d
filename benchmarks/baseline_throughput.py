"""Wall time and agent-steps/s of the study's 660 Monte Carlo episodes with given strategies.

Usage:
    python benchmarks/baseline_throughput.py [--episodes 660] [--attacker direct]
        [--defenders pure-pursuit] [--repeats 3]

The first call compiles (or loads cached) kernels and is reported separately; the figures
quoted are the median of the repeats that follow.
"""

from __future__ import annotations

import argparse
import os
import platform
import statistics
import time

from uavintercept import load_scenario, simulate


def main(argv: list[str] | None = None) -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--episodes", type=int, default=660)
    ap.add_argument("--attacker", default="direct")
    ap.add_argument("--defenders", default="pure-pursuit")
    ap.add_argument("--repeats", type=int, default=3)
    args = ap.parse_args(argv)
    scenario = load_scenario("seed-montecarlo")
    kwargs = dict(
        episodes=args.episodes, attacker=args.attacker, defenders=args.defenders, record=0
    )
    t0 = time.perf_counter()
    simulate(scenario, **{**kwargs, "episodes": 2})
    first = time.perf_counter() - t0
    walls, rates = [], []
    for _ in range(args.repeats):
        res = simulate(scenario, **kwargs)
        walls.append(res.wall_s)
        rates.append(res.agent_steps / res.wall_s)
    print(f"machine: {platform.processor() or platform.machine()}, {os.cpu_count()} cores")
    print(f"strategies: defenders={args.defenders}, attacker={args.attacker}")
    print(f"first call (compile or cache load, 2 episodes): {first:.2f} s")
    print(
        f"{args.episodes} episodes: wall median {statistics.median(walls):.3f} s "
        f"(min {min(walls):.3f}, max {max(walls):.3f}) over {args.repeats} runs"
    )
    print(f"agent-steps/s: median {statistics.median(rates):.3e}")
    print(f"agent-steps per run: {res.agent_steps}")
    print(res.episodes["outcome"].value_counts().to_string())


if __name__ == "__main__":
    main()
