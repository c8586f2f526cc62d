"""``docs/swarms.md``: the assignment methods of SPEC 11.3 on four swarm layouts (SPEC 11).

For each layout, each attacker strategy (``saturation``, ``vo-evasion``) and each method of
``defense.assignment`` (the ``voronoi-defense`` family's roles and the three of 11.3), one
run of ``episodes`` episodes from the layout's seed: the mean number of attackers breached
per episode with its 95% interval, the median interception time of the captured attackers,
and the attackers the assignment predicts stopped (11.2-11.3: at the first detection and
the largest over the episode) against those actually captured.

Run ``python3 -m uavintercept.experiments.swarm_report`` (``--episodes``, ``--out``) to
write ``swarms.md`` and ``swarms.json`` (the figures and the settings) into ``docs/``. The
slow test ``tests/test_swarm_report.py`` fails when they are stale: it plays again a sample
of the cells (:func:`sample`: every method against both attackers, each attacker in every
layout), compares each to its committed figures exactly, and renders the page again from
the committed figures. Regenerating and ``git diff docs/swarms.*`` checks every cell.
"""

from __future__ import annotations

import argparse
import json
import math
import time
from pathlib import Path

import numpy as np

from uavintercept.config.loading import load_scenario
from uavintercept.config.scenario import Scenario
from uavintercept.experiments.swarm_verdict import METHODS, figure, verdict, why

COMMAND = "python3 -m uavintercept.experiments.swarm_report"
ATTACKERS = ("saturation", "vo-evasion")
EPISODES = 100


def layouts() -> dict[str, tuple[str, Scenario]]:
    """The four layouts: name -> (what it is, its scenario)."""
    eight = load_scenario("swarm-8v4")
    waves = load_scenario("swarm-32v16-waves")
    return {
        "swarm-8v4": (
            "the preset: 8 defenders, 4 attackers spread evenly, launched at once",
            eight,
        ),
        "swarm-32v16-waves": (
            "the preset: 32 defenders, 16 attackers in four waves of four, 120 s apart",
            waves,
        ),
        "4v4": (
            "`swarm-8v4` with as many defenders as attackers (4 against 4)",
            eight.replace(**{"name": "swarm-4v4", "defenders.count": 4}),
        ),
        "16v8-waves": (
            "16 defenders, 8 attackers spread evenly in two waves of four, 200 s apart",
            eight.replace(
                **{
                    "name": "swarm-16v8-waves",
                    "defenders.count": 16,
                    "attackers.count": 8,
                    "attackers.launch_s": [0.0] * 4 + [200.0] * 4,
                }
            ),
        ),
    }


def sample() -> list[tuple[str, str, str]]:
    """(layout, attacker, method) cells to play again: method i against attacker a in the
    layout (i + 2a) mod 4, so that every method meets both attackers and each attacker
    every layout."""
    names = list(layouts())
    return [
        (names[(i + 2 * a) % len(names)], attacker, method)
        for i, method in enumerate(METHODS)
        for a, attacker in enumerate(ATTACKERS)
    ]


def check_sample(recorded: dict) -> list[str]:
    """Play the :func:`sample` cells again (at the recorded episodes); what differs from the
    recorded figures (none: the sample is current)."""
    bases = layouts()
    differ = []
    for name, attacker, method in sample():
        s = bases[name][1].replace(**{"attackers.strategy": attacker, "defense.assignment": method})
        got, want = cell(s, recorded["episodes"]), recorded["cells"][name][attacker][method]
        if got != want:
            keys = sorted(k for k in {*got, *want} if got.get(k) != want.get(k))
            differ.append(f"{name} / {attacker} / {method}: {', '.join(keys)}")
    return differ


def ordered(cells: dict) -> dict:
    """``cells`` (read back from ``swarms.json``, its keys sorted) in the page's order: the
    layouts', then ``ATTACKERS``' and ``METHODS``'."""
    return {
        name: {a: {m: cells[name][a][m] for m in METHODS} for a in ATTACKERS} for name in layouts()
    }


def _interval(values: np.ndarray) -> tuple[float, float, float]:
    """Mean and its 95% interval (normal approximation, as ``summary.json``)."""
    mean = float(values.mean())
    half = 1.959963984540054 * float(values.std(ddof=1)) / math.sqrt(len(values))
    return mean, mean - half, mean + half


def cell(scenario: Scenario, episodes: int) -> dict:
    """One run's figures (the module docstring)."""
    from uavintercept.game.simulate import simulate

    res = simulate(scenario, episodes=episodes, record=episodes)
    ep, att = res.episodes, res.attackers
    cover = coverage(res.trajectories)
    mean, lo, hi = _interval(ep["attackers_breached"].to_numpy(float))
    caught = att["interception_time_s"].dropna()
    out = {
        "breached_mean": mean,
        "breached_ci95": [lo, hi],
        "captured_mean": float(ep["attackers_captured"].mean()),
        "median_interception_s": float(caught.median()) if len(caught) else None,
        "attackers": int(scenario.attackers.count),
        "alone": cover[0],
        "paired": cover[1],
    }
    if "matched_at_detection" in ep:
        out["predicted_at_detection"] = float(ep["matched_at_detection"].mean())
        out["predicted_max"] = float(ep["matched_max"].mean())
    return out


def coverage(tr) -> tuple[float, float]:
    """Over the recorded steps and the tracked attackers: the share with no defender acting
    on it, and the share with two or more (a hunter and a guard at least), from
    ``defenders.target`` and ``tracked``."""
    target, tracked = tr["defenders.target"], tr["tracked"]  # (T, E, N), (T, E, M)
    M = tracked.shape[-1]
    counts = np.stack([(target == j).sum(axis=-1) for j in range(M)], axis=-1)  # (T, E, M)
    n = max(int(tracked.sum()), 1)
    return float((tracked & (counts == 0)).sum() / n), float((tracked & (counts >= 2)).sum() / n)


def compute(episodes: int = EPISODES) -> dict:
    """Every cell: layout -> attacker strategy -> method -> figures."""
    facts = {}
    for name, (_, base) in layouts().items():
        for attacker in ATTACKERS:
            for method in METHODS:
                s = base.replace(**{"attackers.strategy": attacker, "defense.assignment": method})
                facts.setdefault(name, {}).setdefault(attacker, {})[method] = cell(s, episodes)
    return facts


def render(facts: dict, episodes: int) -> str:
    """The Markdown page of ``facts`` (see ``compute``)."""
    lines = [
        "# Swarm against swarm: which assignment wins where",
        "",
        f"Generated by `{COMMAND} --episodes {episodes}` (the figures are in `swarms.json`;",
        "`tests/test_swarm_report.py` reruns it in the slow suite and fails when a figure",
        "differs). The rules are SPEC §11 ([`SPEC.md`](SPEC.md#11-swarm-against-swarm)); the",
        "defence is `voronoi-defense` throughout, its roles played per attacker by the",
        "defenders each method assigns to it (11.3). Every cell is one run of",
        f"{episodes} episodes from the layout's seed (2023), with",
        '`protected_area.on_breach = "continue"`.',
        "",
        "Columns: **breached**, the mean number of attackers that entered the protected area",
        "per episode with its 95% interval (normal approximation); **captured**, the mean",
        "number captured; **median T**, the median interception time of the captured",
        "attackers, s; **predicted**, the attackers the assignment says are stopped (a",
        "defender that dominates its attacker is assigned to it, 11.2: with `matching` the",
        "matching's size) at the first detection / at its largest, averaged over the episodes",
        "(the roles of 10.1 make no prediction); **alone** / **paired**, the share of the",
        "steps with a tracked attacker in which no defender acts on it / two or more do (a",
        "hunter and a guard at least), over every step of every episode.",
        "",
    ]
    for name, (what, scenario) in layouts().items():
        lines += [f"## `{name}`", "", f"{what[0].upper()}{what[1:]}.", ""]
        for attacker in ATTACKERS:
            lines += [
                f"Against `{attacker}` ({scenario.defenders.count} defenders, "
                f"{scenario.attackers.count} attackers):",
                "",
                "| assignment | breached (95%) | captured | median T (s) | predicted | alone "
                "| paired |",
                "| --- | --- | --- | --- | --- | --- | --- |",
            ]
            for method in METHODS:
                c = facts[name][attacker][method]
                lo, hi = c["breached_ci95"]
                pred = (
                    f"{figure(c['predicted_at_detection'])} / {figure(c['predicted_max'])}"
                    if "predicted_at_detection" in c
                    else "—"
                )
                lines.append(
                    f"| `{method}` | {figure(c['breached_mean'])} [{figure(lo)}, {figure(hi)}] | "
                    f"{figure(c['captured_mean'])} | {figure(c['median_interception_s'], 1)} | "
                    f"{pred} | "
                    f"{c['alone']:.0%} | {c['paired']:.0%} |"
                )
            lines.append("")
    lines += ["## What wins where", "", *verdict(facts), "", "## Why", "", *why(facts), ""]
    return "\n".join(lines)


def write(out: Path, episodes: int = EPISODES) -> dict:
    """Compute, then write ``swarms.md`` and ``swarms.json`` into ``out``."""
    from uavintercept.files import write_atomically

    facts = compute(episodes)
    out.mkdir(parents=True, exist_ok=True)
    data = {"command": f"{COMMAND} --episodes {episodes}", "episodes": episodes, "cells": facts}
    write_atomically(out / "swarms.json", json.dumps(data, indent=1, sort_keys=True) + "\n")
    write_atomically(out / "swarms.md", render(facts, episodes))
    return data


def main(argv: list[str] | None = None) -> None:
    """``python3 -m uavintercept.experiments.swarm_report [--episodes N] [--out DIR]``."""
    parser = argparse.ArgumentParser(prog=COMMAND, description=__doc__.split("\n\n")[0])
    parser.add_argument("--episodes", type=int, default=EPISODES, help="episodes per cell")
    parser.add_argument("--out", type=Path, default=Path("docs"), help="where to write")
    args = parser.parse_args(argv)
    if not 2 <= args.episodes <= 100_000:
        parser.error(f"--episodes: between 2 and 100000 (got {args.episodes})")
    start = time.perf_counter()
    write(args.out, args.episodes)
    print(f"wrote {args.out / 'swarms.md'} in {time.perf_counter() - start:.0f} s")


if __name__ == "__main__":
    main()
