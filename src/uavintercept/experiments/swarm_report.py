"""``docs/swarms.md``: the assignment methods of SPEC 11.3 on four swarm layouts (SPEC 11).

For each layout, each attacker strategy (``saturation``, ``vo-evasion``) and each method of
``defense.assignment`` (the ``voronoi-defense`` family's roles and the three of 11.3), one
run of ``episodes`` episodes from the layout's seed: the mean number of attackers breached
per episode with its 95% interval, the median interception time of the captured attackers,
and the attackers the assignment predicts stopped (11.2-11.3: at the first detection and
the largest over the episode) against those actually captured.

Run ``python3 -m uavintercept.experiments.swarm_report`` (``--episodes``, ``--out``) to
write ``swarms.md`` and ``swarms.json`` (the figures and the settings) into ``docs/``; the
slow test ``tests/test_swarm_report.py`` reruns it with the recorded settings and fails when
a figure differs.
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

COMMAND = "python3 -m uavintercept.experiments.swarm_report"
METHODS = ("roles", "nearest", "hungarian", "matching")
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


def _f(x, digits: int = 2) -> str:
    return "—" if x is None else f"{x:.{digits}f}"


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
                    f"{_f(c['predicted_at_detection'])} / {_f(c['predicted_max'])}"
                    if "predicted_at_detection" in c
                    else "—"
                )
                lines.append(
                    f"| `{method}` | {_f(c['breached_mean'])} [{_f(lo)}, {_f(hi)}] | "
                    f"{_f(c['captured_mean'])} | {_f(c['median_interception_s'], 1)} | {pred} | "
                    f"{c['alone']:.0%} | {c['paired']:.0%} |"
                )
            lines.append("")
    lines += ["## What wins where", "", *verdict(facts), "", "## Why", "", *why(facts), ""]
    return "\n".join(lines)


def verdict(facts: dict) -> list[str]:
    """Which method breaches least in each layout and against each attacker, said from the
    figures (a difference inside both intervals is called a tie)."""
    out = []
    for name in facts:
        for attacker, cells in facts[name].items():
            best = min(METHODS, key=lambda m: (cells[m]["breached_mean"], METHODS.index(m)))
            b = cells[best]
            tied = [
                m
                for m in METHODS
                if m != best and cells[m]["breached_ci95"][0] <= b["breached_ci95"][1]
            ]
            worst = max(METHODS, key=lambda m: cells[m]["breached_mean"])
            text = (
                f"- `{name}` against `{attacker}`: `{best}` breaches least "
                f"({_f(b['breached_mean'])} of {b['attackers']})"
            )
            if tied:
                text += ", within the intervals of " + ", ".join(f"`{m}`" for m in tied)
            else:
                text += ", clearly ahead of every other method"
            text += f"; `{worst}` most ({_f(cells[worst]['breached_mean'])})."
            out.append(text)
    return out


def _span(values) -> str:
    lo, hi = min(values), max(values)
    return f"{lo:.0%}" if f"{lo:.0%}" == f"{hi:.0%}" else f"{lo:.0%}–{hi:.0%}"


def why(facts: dict) -> list[str]:
    """What the figures say of the reasons, each statement made only where the figures
    bear it out (the page is regenerated, so a sentence that stops being true goes)."""
    cells = [c for name in facts for c in facts[name].values()]
    alone = {m: [c[m]["alone"] for c in cells] for m in METHODS}
    out = []
    if min(alone["matching"]) > max(alone["hungarian"]):
        out.append(
            "- **`matching` gives attackers up.** It assigns a defender only where the "
            "prediction of 11.2 says it arrives first, and sends the others to the attackers "
            "they dominate: an attacker no one is predicted to stop gets no defender. A "
            f"tracked attacker is alone in {_span(alone['matching'])} of its steps under "
            f"`matching`, against {_span(alone['hungarian'])} under `hungarian`, whose rounds "
            "give every attacker a defender before any gets a second."
        )
    over = [
        (name, a)
        for name in facts
        for a, c in facts[name].items()
        if c["matching"]["predicted_max"] > c["matching"]["captured_mean"] + 0.5
    ]
    under = [
        (name, a)
        for name in facts
        for a, c in facts[name].items()
        if c["matching"]["predicted_max"] < c["matching"]["captured_mean"] - 0.5
    ]
    if over or under:
        text = "- **The prediction is a prediction.** Straight flight, one turn and no evasion"
        text += " (11.2) misjudge who stops whom under turn limits:"
        if over:
            text += " the matching's largest predicted number stopped is above the number "
            text += "captured in " + ", ".join(f"`{n}` against `{a}`" for n, a in over)
        if over and under:
            text += ";"
        if under:
            text += " it is below it in " + ", ".join(f"`{n}` against `{a}`" for n, a in under)
            text += " (the Voronoi roles capture attackers the prediction gives up)"
        out.append(text + ".")
    far = [
        name
        for name in facts
        for a, c in facts[name].items()
        if a == "vo-evasion"
        and c["hungarian"]["median_interception_s"] is not None
        and c["nearest"]["median_interception_s"] is not None
        and c["hungarian"]["median_interception_s"] > c["nearest"]["median_interception_s"]
        and c["nearest"]["breached_ci95"][1] < c["hungarian"]["breached_ci95"][0]
    ]
    if far:
        out.append(
            "- **Few defenders: travel decides.** In "
            + ", ".join(f"`{n}`" for n in far)
            + " `nearest` breaches fewer than `hungarian` and captures sooner (median T). "
            "The figures show the effect, not its cause; the likely one is that each round "
            "of least total time gives every attacker a defender, so some cross the field to "
            "reach theirs, and with one or two defenders per attacker the time lost crossing "
            "is the margin the attackers need, where `nearest` keeps every defender on the "
            "attacker closest to it."
        )
    roles_first = [
        name
        for name in facts
        if all(
            c["roles"]["breached_ci95"][0] <= min(c[m]["breached_mean"] for m in METHODS)
            for c in facts[name].values()
        )
    ]
    if roles_first:
        paired = [c["roles"]["paired"] for n in roles_first for c in facts[n].values()]
        out.append(
            "- **Twice as many defenders: the roles hold.** In "
            + ", ".join(f"`{n}`" for n in roles_first)
            + " the roles of 10.1 breach least, or within the interval of the least: they "
            "give each attacker a hunter at its first detection and a guard (2.4, 2.6) "
            f"(two or more defenders on a tracked attacker in {_span(paired)} of its steps), "
            "without a prediction that could give one up."
        )
    return out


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
