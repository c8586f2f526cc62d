"""The sensing figures of issue 26 (SPEC 12), measured in one run against their targets.

1. Speed: the full stack (``seed-montecarlo``: voronoi-defense against vo-evasion) at
   B = 660 with imperfect sensing, Kalman tracks and limited links (``p_detect 0.8,
   noise_km 0.5, comms.range_km 60, delay_s 2, loss 0.1``) beside the perfect game, in
   the same run: agent-steps per second, median of three (target: at least 0.4x).
2. Memory at B = 4096 with per-defender pictures (the same settings): the bytes of the
   world's pictures and the process's peak resident memory after playing them, each in a
   fresh process (target: under 1 GB), for the study's 4 v 1 and for ``swarm-8v4``.

Usage:
    python3 benchmarks/sensing.py [--quick]

The machine is shared: the ratio of the same run is the figure to compare. Nothing here
asserts: it reports.
"""

from __future__ import annotations

import argparse
import json
import os
import statistics
import subprocess
import sys

from uavintercept import load_scenario
from uavintercept.experiments.leaderboard import load_suite
from uavintercept.game.simulate import simulate

# issue 26's settings, as the standard suite's task plays them (p_detect 0.8, noise 0.5 km,
# Kalman tracks, links of 60 km, 2 s delay, 10% lost)
(_TASK,) = load_suite("standard-v2").select(["sensing-links"])
IMPERFECT = dict(_TASK.spec.set)
SPEED_TARGET = 0.4
MEMORY_TARGET_BYTES = 1 << 30

MEMORY_CODE = """
import json, resource, sys
from uavintercept import load_scenario
from uavintercept.experiments.leaderboard import load_suite
from uavintercept.config.params import GameParams
from uavintercept.game.simulate import simulate
from uavintercept.state import Pictures
changes = json.loads(sys.argv[2])
sc = load_scenario(sys.argv[1]).replace(**changes)
game = GameParams.from_scenario(sc)
B, N, M = int(sys.argv[3]), game.defenders.count, game.attackers.count
pictures = Pictures.empty(B, N, M, game.comms_delay + 1).nbytes
simulate(sc, episodes=B, batch_size=B, record=0)
peak = resource.getrusage(resource.RUSAGE_SELF).ru_maxrss * 1024
print(json.dumps({"pictures": pictures, "peak": peak}))
"""


def rate(scenario, batch: int) -> float:
    """Agent-steps per second of ``batch`` episodes in one batch, median of three (warm)."""
    simulate(scenario.replace(t_max_s=20.0), episodes=2, record=0)  # compiled and loaded
    rates = []
    for _ in range(3):
        r = simulate(scenario, episodes=batch, batch_size=batch, record=0)
        rates.append(r.agent_steps / r.wall_s)
    return statistics.median(rates)


def memory(preset: str, batch: int) -> dict:
    """The pictures' bytes and the peak resident bytes of a fresh process playing them."""
    out = subprocess.run(
        [sys.executable, "-c", MEMORY_CODE, preset, json.dumps(IMPERFECT), str(batch)],
        check=True, capture_output=True, text=True,
    )  # fmt: skip
    return json.loads(out.stdout.strip().splitlines()[-1])


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--quick", action="store_true", help="B = 66 and 512: a smoke run")
    args = ap.parse_args()
    b, big = (66, 512) if args.quick else (660, 4096)
    print(f"load average {os.getloadavg()[0]:.1f}")
    print(f"\n== 1. Full stack at B = {b}: imperfect sensing and links beside the perfect game ==")
    base = load_scenario("seed-montecarlo")
    perfect = rate(base, b)
    imperfect = rate(base.replace(**IMPERFECT), b)
    print(f"{'game':<52} {'agent-steps/s':>14} {'x perfect':>10}")
    print(f"{'perfect (the defaults, baseline)':<52} {perfect:14.3e} {1.0:10.2f}")
    label = "p 0.8, noise 0.5 km, Kalman, links 60 km / 2 s / 10%"
    ratio = imperfect / perfect
    print(f"{label:<52} {imperfect:14.3e} {ratio:10.2f}")
    print(f"target: at least {SPEED_TARGET}x ({'met' if ratio >= SPEED_TARGET else 'NOT met'})")
    print(f"\n== 2. Memory at B = {big} with per-defender pictures (fresh processes) ==")
    print(f"{'scenario':<18} {'pictures MB':>12} {'peak RSS MB':>12}")
    worst = 0
    for preset in ("seed-montecarlo", "swarm-8v4"):
        m = memory(preset, big)
        worst = max(worst, m["peak"])
        print(f"{preset:<18} {m['pictures'] / 1e6:12.1f} {m['peak'] / 1e6:12.1f}")
    print(f"target: under 1 GB ({'met' if worst < MEMORY_TARGET_BYTES else 'NOT met'}); "
          f"load average {os.getloadavg()[0]:.1f} at the end")  # fmt: skip


if __name__ == "__main__":
    main()
