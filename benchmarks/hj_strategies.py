"""``hj-pursuit`` against ``vo-evasion`` beside ``voronoi-defense`` against ``vo-evasion``.

Usage:
    python benchmarks/hj_strategies.py [--episodes 660] [--repeats 3] [--grid 61,61,36]

Prints the HJ solve (the study's kinematics at the given grid, from the cache or solved now:
its wall and CPU time), then the agent-steps/s of the study's Monte Carlo (``seed-montecarlo``,
one batch of ``--episodes``) with each defence against ``vo-evasion``, measured in the same
run, and their ratio (the issue's target: >= 0.3). ``voronoi-defense`` plays the fused kernel;
``hj-pursuit`` plays the Python step loop (it has no fused kernel; its decision is a Numba
batch kernel, ``hj.decide``), so the loop's own baseline, ``pure-pursuit`` against
``vo-evasion``, is printed too, and so is ``hj-pursuit`` on its NumPy reference path
(registered here for the run as ``hj-pursuit-numpy``). The outcome counts of each come last.
Timings are medians; the machine is shared, so the ratios are the figures to compare.
"""

from __future__ import annotations

import argparse
import dataclasses
import os
import statistics

from uavintercept import load_scenario, simulate
from uavintercept.hj import cache
from uavintercept.hj.spec import DEFAULT_SHAPE, GridSpec, Kinematics, SolveSpec
from uavintercept.hj.strategies import HJPursuit
from uavintercept.strategies import REGISTRY, StrategyInfo

TARGET = 0.3


class NumpyPursuit(HJPursuit):
    """``hj-pursuit`` on its NumPy reference path (``kernel=False``)."""

    @classmethod
    def from_scenario(cls, scenario):
        return dataclasses.replace(super().from_scenario(scenario), kernel=False)


REGISTRY["hj-pursuit-numpy"] = StrategyInfo("defenders", "hj-pursuit, NumPy path", NumpyPursuit)


def measure(scenario, episodes: int, repeats: int, defenders: str) -> tuple[float, float, dict]:
    """Median wall (s) and agent-steps/s of one batch, and its outcome counts."""
    kwargs = dict(defenders=defenders, attacker="vo-evasion", record=0, batch_size=episodes)
    simulate(scenario, episodes=2, **kwargs)  # (compile or load the kernels)
    walls, rates = [], []
    for _ in range(repeats):
        res = simulate(scenario, episodes=episodes, **kwargs)
        walls.append(res.wall_s)
        rates.append(res.agent_steps / res.wall_s)
    return statistics.median(walls), statistics.median(rates), counts(res)


def counts(res) -> dict:
    """Outcome counts of a run."""
    return {k: int(v) for k, v in res.episodes["outcome"].value_counts().items()}


def main(argv: list[str] | None = None) -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--episodes", type=int, default=660)
    ap.add_argument("--repeats", type=int, default=3)
    ap.add_argument("--grid", default=",".join(map(str, DEFAULT_SHAPE)))
    args = ap.parse_args(argv)
    scenario = load_scenario("seed-montecarlo")
    shape = tuple(int(v) for v in args.grid.split(","))
    spec = SolveSpec(Kinematics.from_scenario(scenario), grid=GridSpec(shape))
    table, cached = cache.solve_cached(spec)
    print(f"machine: {os.cpu_count()} cores, load average {os.getloadavg()[0]:.1f}")
    print(
        f"HJ solve {args.grid} (T = {spec.horizon_s:g} s, {spec.accuracy}): "
        f"{table.solve_s:.1f} s wall, {table.cpu_s:.1f} s CPU"
        + (" (from the cache; solved earlier)" if cached else "")
    )
    rows = {}
    for name in ("voronoi-defense", "hj-pursuit", "hj-pursuit-numpy", "pure-pursuit"):
        rows[name] = measure(scenario, args.episodes, args.repeats, name)
        wall, rate, _ = rows[name]
        print(f"{name:>16} vs vo-evasion: {rate:.3e} agent-steps/s (wall {wall:.2f} s)")
    ratio = rows["hj-pursuit"][1] / rows["voronoi-defense"][1]
    base = rows["voronoi-defense"][1]
    print(
        f"ratio hj-pursuit / voronoi-defense: {ratio:.2f} (target >= {TARGET}: "
        f"{'met' if ratio >= TARGET else 'NOT met'}); NumPy path "
        f"{rows['hj-pursuit-numpy'][1] / base:.2f}; pure-pursuit (the loop's) "
        f"{rows['pure-pursuit'][1] / base:.2f}"
    )
    for name, (_, _, counts) in rows.items():
        print(f"{name:>16} outcomes: {counts}")


if __name__ == "__main__":
    main()
