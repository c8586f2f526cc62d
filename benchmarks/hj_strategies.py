"""``hj-pursuit`` against ``vo-evasion`` beside ``voronoi-defense`` against ``vo-evasion``.

Usage:
    python benchmarks/hj_strategies.py [--episodes 660] [--repeats 5] [--grid 61,61,36]

Prints the machine (cores, load average), the HJ solve of the study's kinematics at the given
grid (from the cache, or solved now: its wall and CPU time and the load average when it ran),
then the agent-steps/s of the study's Monte Carlo (``seed-montecarlo``, one batch of
``--episodes``) with each defence against ``vo-evasion``, every one in the fused driver (all
the strategies here have kernels), measured in the same run: the repeats interleave the
defences (A B C A B C ...), so that a change of the shared machine's load falls on all of
them. ``hj-voronoi`` and ``pure-pursuit`` are printed for scale. Last: the ratio of the medians
hj-pursuit / voronoi-defense (the issue's target: >= 0.3), the ratio within each repeat, and
each run's outcome counts.
"""

from __future__ import annotations

import argparse
import os
import statistics

from uavintercept import load_scenario, simulate
from uavintercept.hj import cache
from uavintercept.hj.spec import DEFAULT_SHAPE, GridSpec, Kinematics, SolveSpec

TARGET = 0.3
DEFENCES = ("voronoi-defense", "hj-pursuit", "hj-voronoi", "pure-pursuit")


def load() -> str:
    """The 1-minute load average, for the printout."""
    return f"{os.getloadavg()[0]:.1f}"


def run_once(scenario, episodes: int, defenders: str):
    """One batch: (agent-steps/s, wall s, outcome counts)."""
    res = simulate(scenario, episodes=episodes, defenders=defenders, attacker="vo-evasion",
                   record=0, batch_size=episodes)  # fmt: skip
    counts = {k: int(v) for k, v in res.episodes["outcome"].value_counts().items()}
    return res.agent_steps / res.wall_s, res.wall_s, counts


def main(argv: list[str] | None = None) -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--episodes", type=int, default=660)
    ap.add_argument("--repeats", type=int, default=5)
    ap.add_argument("--grid", default=",".join(map(str, DEFAULT_SHAPE)))
    args = ap.parse_args(argv)
    scenario = load_scenario("seed-montecarlo")
    shape = tuple(int(v) for v in args.grid.split(","))
    spec = SolveSpec(Kinematics.from_scenario(scenario), grid=GridSpec(shape))
    print(f"machine: {os.cpu_count()} cores, load average {load()} at the start")
    table, cached = cache.solve_cached(spec)
    la = table.load_average
    print(
        f"HJ solve {args.grid} (T = {spec.horizon_s:g} s, {spec.accuracy}): "
        f"{table.solve_s:.1f} s wall, {table.cpu_s:.1f} s CPU, load average {la[0]:.1f} -> "
        f"{la[1]:.1f} on {table.cores} cores" + (" (from the cache)" if cached else "")
    )
    for name in DEFENCES:  # (compile or load each pairing's fused driver first)
        simulate(scenario, episodes=2, defenders=name, attacker="vo-evasion", record=0)
    rates: dict[str, list[float]] = {name: [] for name in DEFENCES}
    walls: dict[str, list[float]] = {name: [] for name in DEFENCES}
    outcomes = {}
    for r in range(args.repeats):
        for name in DEFENCES:
            rate, wall, outcomes[name] = run_once(scenario, args.episodes, name)
            rates[name].append(rate)
            walls[name].append(wall)
        print(f"repeat {r + 1}: done (load average {load()})")
    base = statistics.median(rates["voronoi-defense"])
    print(f"{args.episodes} episodes of seed-montecarlo against vo-evasion, fused, median of "
          f"{args.repeats}:")  # fmt: skip
    for name in DEFENCES:
        med = statistics.median(rates[name])
        print(
            f"{name:>16}: {med:.3e} agent-steps/s (wall {statistics.median(walls[name]):.2f} s)"
            f"  / voronoi-defense {med / base:.2f}"
        )
    ratio = statistics.median(rates["hj-pursuit"]) / base
    each = [h / v for h, v in zip(rates["hj-pursuit"], rates["voronoi-defense"], strict=True)]
    print(
        f"ratio hj-pursuit / voronoi-defense: {ratio:.2f} (target >= {TARGET}: "
        f"{'met' if ratio >= TARGET else 'NOT met'}); per repeat "
        + ", ".join(f"{x:.2f}" for x in each)
    )
    print(f"load average at the end: {load()}")
    for name in DEFENCES:
        print(f"{name:>16} outcomes: {outcomes[name]}")


if __name__ == "__main__":
    main()
