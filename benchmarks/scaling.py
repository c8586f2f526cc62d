"""Per-step cost of the full stack against the numbers of defenders N and attackers M.

``per_step_cost(N, M)`` runs B episodes of ``seed-montecarlo`` with N defenders (started on
the protected area's chord, searching the whole region from their starts projected onto its
boundary) and M attackers, and returns the wall time per step of the batch. Called by
``benchmarks/run.py``, one fresh process per point.

Usage:
    python benchmarks/scaling.py N M [--episodes 64]
"""

from __future__ import annotations

import argparse
import json

from uavintercept.config.loading import load_scenario
from uavintercept.game.simulate import simulate
from uavintercept.rules.search.partition import chord_anchors


def scenario_for(n: int, m: int):
    """seed-montecarlo with n defenders on the chord and m attackers."""
    mc = load_scenario("seed-montecarlo")
    lo, hi = mc.attackers.approach_bearing_deg
    starts = chord_anchors(mc.protected_area.center_km, mc.protected_area.radius_km, lo, hi, n)
    return mc.replace(
        **{
            "search.region": "whole",
            "search.anchors": "start_projected",
            "defenders.count": n,
            "defenders.start_km": starts.round(6).tolist(),
            "attackers.count": m,
        }
    )


def per_step_cost(n: int, m: int, episodes: int = 64, repeats: int = 3) -> dict:
    """Median wall time per step (ms) of a batch of ``episodes`` with n defenders, m attackers."""
    sc = scenario_for(n, m)
    simulate(sc, episodes=2, record=0)  # cache load and first-call costs
    rows = []
    for _ in range(repeats):
        r = simulate(sc, episodes=episodes, batch_size=episodes, record=0)
        steps = int(round(r.episodes["end_time_s"].max() / sc.dt_s))
        episode_steps = r.agent_steps / (n + m)
        rows.append((r.wall_s / steps * 1e3, r.wall_s / episode_steps * 1e6, steps))
    rows.sort()
    ms, us, steps = rows[len(rows) // 2]  # the median run
    return {"ms_per_step": ms, "us_per_episode_step": us, "steps": steps}


def main(argv: list[str] | None = None) -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("n", type=int)
    ap.add_argument("m", type=int)
    ap.add_argument("--episodes", type=int, default=64)
    args = ap.parse_args(argv)
    print(json.dumps(per_step_cost(args.n, args.m, args.episodes)))


if __name__ == "__main__":
    main()
