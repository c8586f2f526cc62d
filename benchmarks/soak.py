"""Soak: many random episodes of random valid scenarios, checked for NaN, inf and broken limits.

Usage:
    python benchmarks/soak.py [--episodes 100000] [--per-scenario 2000] [--seed 0]

Each scenario is seed-montecarlo with random team sizes (1-5 defenders, 1-4 attackers),
speeds, turn rates (or none), sensors, radii, time step, time limit, what a breach does,
a random convex region and one of every strategy pairing in turn; each runs
``--per-scenario`` episodes. Every episode's table row and every attacker's row is checked:
finite end times, times in a fan and clearances, no infinite attacker time, end times within
``t_max_s``, known outcomes. The script prints the wall time, the episodes per second and the
count of failures, and exits with status 1 if there is any.
"""

from __future__ import annotations

import argparse
import math
import sys
import time
import warnings

import numpy as np

from uavintercept import ScenarioError, load_scenario, simulate
from uavintercept.config.validation import edge_distances
from uavintercept.strategies import known_strategies

BUILT_IN = {k: v for k, v in known_strategies().items() if v.origin == "built-in"}
DEFENDERS = sorted(k for k, v in BUILT_IN.items() if v.team == "defenders")
ATTACKERS = sorted(k for k, v in BUILT_IN.items() if v.team == "attackers")
PAIRINGS = [(d, a) for d in DEFENDERS for a in ATTACKERS]


def random_scenario(rng: np.random.Generator, pairing: tuple[str, str]):
    """A random valid scenario (drawn again until one validates)."""
    base = load_scenario("seed-montecarlo")
    while True:
        k = int(rng.integers(3, 9))
        angles = np.sort(rng.uniform(0, 2 * math.pi, k))
        gaps = np.diff(np.r_[angles, angles[0] + 2 * math.pi])
        if gaps.max() >= 0.9 * math.pi or gaps.min() < 0.05:
            continue
        size = rng.uniform(60, 250)
        vertices = np.stack(
            [size * rng.uniform(0.6, 1.6) * np.cos(angles), size * np.sin(angles)], 1
        )
        vertices = vertices + 2 * size
        center = vertices.mean(axis=0)
        margin = float(edge_distances(vertices, center[None, :]).min())
        if margin < 15:
            continue
        n, m = int(rng.integers(1, 6)), int(rng.integers(1, 5))
        radius = rng.uniform(0.15, 0.4) * margin
        start = radius + rng.uniform(0.2, 0.55) * (margin - radius)  # on the approach arc
        cap = float(rng.uniform(0.3, 3.0))
        changes = {
            "region.vertices_km": vertices.round(3).tolist(),
            "protected_area.center_km": center.round(3).tolist(),
            "protected_area.radius_km": float(radius),
            "protected_area.on_breach": str(rng.choice(["end", "end", "continue", "ignore"])),
            "attackers.start_radius_km": float(start),
            "attackers.approach_bearing_deg": sorted(rng.uniform(0, 360, 2).round(2).tolist()),
            "defenders.count": n,
            "attackers.count": m,
            "defenders.start_km": None,
            "defenders.strategy": pairing[0],
            "attackers.strategy": pairing[1],
            "dt_s": float(rng.choice([0.5, 1.0, 2.0])),
            "t_max_s": float(rng.uniform(100, 900)),
            "capture_radius_km": cap,
            "threat_radius_km": cap + float(rng.uniform(0.5, 6.0)),
        }
        for team in ("defenders", "attackers"):
            rate = rng.uniform(1, 40)
            changes[f"{team}.speed_km_s"] = float(rng.uniform(0.1, 0.5))
            changes[f"{team}.max_turn_rate_deg_s"] = "inf" if rng.random() < 0.15 else rate
            changes[f"{team}.sensor.range_km"] = float(rng.uniform(3, 50))
            changes[f"{team}.sensor.half_angle_deg"] = float(rng.uniform(5, 180))
        try:
            with warnings.catch_warnings():
                warnings.simplefilter("ignore")  # (SPEC 10.2 kinematics warnings)
                return base.replace(**changes)
        except ScenarioError:
            continue


def problems(res, sc) -> list[str]:
    """What is wrong with one batch's tables (empty: nothing)."""
    ep, att = res.episodes, res.attackers
    bad = []
    for col in ("end_time_s", "in_fan_time_s", "min_clearance_km"):
        if not np.isfinite(ep[col]).all():
            bad.append(f"{col} not finite")
    if np.isinf(att["end_time_s"]).any():
        bad.append("an attacker's end time is infinite")
    if (ep["end_time_s"] > sc.t_max_s + 1e-9).any():
        bad.append("an episode ends after t_max_s")
    if not set(ep["outcome"]) <= {"captured", "breached", "timeout"}:
        bad.append(f"outcomes {set(ep['outcome'])}")
    return bad


def soak(episodes: int, per_scenario: int, seed: int = 0, say=print) -> dict:
    """Run ``episodes`` random episodes; returns the counts and the wall time."""
    rng = np.random.default_rng(seed)
    done, failures, scenarios, started = 0, [], 0, time.perf_counter()
    while done < episodes:
        pairing = PAIRINGS[scenarios % len(PAIRINGS)]
        sc = random_scenario(rng, pairing)
        count = min(per_scenario, episodes - done)
        with warnings.catch_warnings():
            warnings.simplefilter("ignore")  # (SPEC 10.2 kinematics warnings)
            try:
                res = simulate(sc, episodes=count, seed=int(rng.integers(0, 2**62)), record=0)
                bad = problems(res, sc)
            except ScenarioError as err:  # a strategy refusing the geometry: one clear line
                bad, count = [], 0
                say(f"refused: {err}")
            except Exception as err:  # noqa: BLE001 (a soak reports every failure)
                bad = [f"{type(err).__name__}: {err}"]
        if bad:
            failures.append((sc.to_toml(), bad))
            say(f"FAIL {pairing}: {bad}")
        done += count
        scenarios += 1
        say(f"{done:>8} episodes, {scenarios} scenarios, {time.perf_counter() - started:.0f} s")
    wall = time.perf_counter() - started
    return {"episodes": done, "scenarios": scenarios, "failures": failures, "wall_s": wall}


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--episodes", type=int, default=100_000)
    ap.add_argument("--per-scenario", type=int, default=2000)
    ap.add_argument("--seed", type=int, default=0)
    args = ap.parse_args(argv)
    out = soak(args.episodes, args.per_scenario, args.seed)
    print(
        f"soak: {out['episodes']} episodes of {out['scenarios']} random scenarios in "
        f"{out['wall_s']:.0f} s ({out['episodes'] / out['wall_s']:.0f} episodes/s), "
        f"{len(out['failures'])} failure(s)"
    )
    return 1 if out["failures"] else 0


if __name__ == "__main__":
    sys.exit(main())
