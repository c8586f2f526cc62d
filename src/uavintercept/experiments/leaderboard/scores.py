"""Scores and ranks of a played leaderboard, and ``leaderboard.json`` / ``leaderboard.md``.

The score of an entry on a task is the fraction of attackers stopped (captured) over all the
task's episodes and attackers, for a defender entry; for an attacker entry, the fraction not
stopped. Its 95% Wilson interval counts attackers as the trials (within a swarm episode they
are not independent, so the interval is narrower than it should be there). Per task and
entry the results also hold the attackers stopped per episode (mean and counts), the share
of episodes ending in a capture with its Wilson interval, and the median interception time
of the captured episodes with its 95% percentile-bootstrap interval (the sweep's
``arm_statistics``). Entries are ranked by their mean score over the tasks (those that
played every task first); the mean's interval is the mean of the tasks' interval ends, and
two neighbours whose intervals overlap are marked. ``leaderboard.json`` also says what each
entry was (the strategy it played under, where that comes from, its factory, a policy file's
SHA-256) and the versions it was played with.
"""

from __future__ import annotations

import json
import math
import platform
import subprocess
from pathlib import Path

import numpy as np

from uavintercept.experiments.leaderboard.play import Plan, entry_record
from uavintercept.experiments.leaderboard.suite import OTHER
from uavintercept.experiments.stats import wilson_interval
from uavintercept.experiments.sweep.outputs import arm_statistics
from uavintercept.experiments.sweep.tasks import read_cell
from uavintercept.files import write_atomically
from uavintercept.records.json_safe import finite
from uavintercept.version import __version__

FORMAT = "uavintercept-leaderboard"
MARKER = "<!-- written by `uavintercept leaderboard`; do not edit by hand -->"


def _num(x) -> float | None:
    x = float(x)
    return None if math.isnan(x) else x


def cell_result(out: Path, cell, side: str) -> dict:
    """One (task, entry): its score with interval and the per-episode statistics."""
    table = read_cell(out, cell.index)
    m = int(cell.scenario.attackers.count)
    stopped = table["attackers_captured"].to_numpy(np.int64)
    k, n = int(stopped.sum()), len(table) * m
    lo, hi = wilson_interval(k, n)
    stats = arm_statistics(table, cell.seed)
    counts = np.bincount(stopped, minlength=m + 1)
    score, s_lo, s_hi = (k / n, lo, hi) if side == "defenders" else (1 - k / n, 1 - hi, 1 - lo)
    return {
        "task": cell.task.name,
        "entry": cell.entry,
        "episodes": len(table),
        "seed": cell.seed,
        "episode_range": [int(table["episode"].min()), int(table["episode"].max())],
        "attackers_per_episode": m,
        "score": score,
        "score_lo": s_lo,
        "score_hi": s_hi,
        "stopped_share": k / n,
        "stopped_per_episode_mean": float(stopped.mean()),
        "stopped_per_episode_counts": [int(c) for c in counts],
        "capture_share": stats["capture_share"],
        "capture_share_lo": stats["capture_share_lo"],
        "capture_share_hi": stats["capture_share_hi"],
        "interception_time_median_s": _num(stats["interception_time_median_s"]),
        "interception_time_lo_s": _num(stats["interception_time_lo_s"]),
        "interception_time_hi_s": _num(stats["interception_time_hi_s"]),
    }


def ranking(plan: Plan, results: list[dict]) -> list[dict]:
    """The entries, best first: mean score over tasks, with the interval and overlap marks."""
    rows = []
    for entry in plan.entries:
        mine = [r for r in results if r["entry"] == entry]
        rows.append(
            {
                "entry": entry,
                "tasks_played": len(mine),
                "mean_score": float(np.mean([r["score"] for r in mine])),
                "mean_score_lo": float(np.mean([r["score_lo"] for r in mine])),
                "mean_score_hi": float(np.mean([r["score_hi"] for r in mine])),
            }
        )
    rows.sort(key=lambda r: (-r["tasks_played"], -r["mean_score"], r["entry"]))
    for i, row in enumerate(rows):
        row["rank"] = i + 1
        below = rows[i + 1] if i + 1 < len(rows) else None
        row["overlaps_next"] = bool(
            below is not None and row["mean_score_lo"] <= below["mean_score_hi"]
        )
    return rows


def commit(source: Path | None = None) -> str | None:
    """The git commit of the package's source checkout, where it runs from one; else None,
    also where it is installed in a virtual environment inside another repository (whose
    commit is not the package's): ``source`` (default this module) must be tracked there."""
    source = Path(__file__).resolve() if source is None else source
    try:
        for words in (["ls-files", "--error-unmatch", source.name], ["rev-parse", "HEAD"]):
            res = subprocess.run(["git", *words], cwd=source.parent, capture_output=True,
                                 text=True, timeout=10)  # fmt: skip
            if res.returncode != 0:
                return None
    except (OSError, subprocess.SubprocessError):
        return None
    return res.stdout.strip()


def environment() -> dict:
    """The versions a leaderboard was played with."""
    import numba

    return {
        "package_version": __version__,
        "commit": commit(),
        "python": platform.python_version(),
        "numba": numba.__version__,
        "numpy": np.__version__,
    }


def summarize(plan: Plan, out: Path) -> dict:
    """The content of ``leaderboard.json``."""
    results = [cell_result(out, c, plan.side) for c in plan.cells]
    return {
        "format": FORMAT,
        "format_version": 1,
        "suite": plan.suite.name,
        "suite_version": plan.suite.head.version,
        "side": plan.side,
        "scoring": "fraction of attackers stopped"
        if plan.side == "defenders"
        else "fraction of attackers not stopped",
        "episodes_override": plan.episodes,
        "environment": environment(),
        "entries": [entry_record(e, plan.side) for e in plan.entries],
        "tasks": [
            {
                "name": t.name,
                "summary": t.spec.summary,
                "scenario": t.spec.scenario,
                "set": t.spec.set,
                "opponent": getattr(t.spec, OTHER[plan.side]),
                "episodes": plan.episodes or t.spec.episodes,
                "seed": t.spec.seed,
            }
            for t in plan.tasks
        ],
        "left_out": list(plan.suite.head.left_out),
        "skipped": [{"task": t, "entry": e, "why": w} for t, e, w in plan.skipped],
        "results": results,
        "ranking": ranking(plan, results),
    }


def _pct(x: float | None) -> str:
    return "–" if x is None else f"{100 * x:.1f}"


def _t(x: float | None) -> str:
    return "–" if x is None else f"{x:.0f}"


def markdown(board: dict) -> str:
    """``leaderboard.md``: the ranking, then each task's table."""
    side = board["side"]
    lines = [
        MARKER,
        "",
        f"# {board['suite']} ({side})",
        "",
        f"Score: {board['scoring']} (%), 95% intervals in brackets. Package "
        f"{board['environment']['package_version']}.",
        "",
        "| rank | entry | tasks | mean score [95%] | overlaps next |",
        "| --- | --- | --- | --- | --- |",
    ]
    for r in board["ranking"]:
        lines.append(
            f"| {r['rank']} | `{r['entry']}` | {r['tasks_played']} | {_pct(r['mean_score'])} "
            f"[{_pct(r['mean_score_lo'])}, {_pct(r['mean_score_hi'])}] | "
            f"{'yes' if r['overlaps_next'] else 'no'} |"
        )
    for task in board["tasks"]:
        lines += [
            "",
            f"## {task['name']}",
            "",
            f"{task['summary']}; against `{task['opponent']}`, {task['episodes']} episodes, "
            f"seed {task['seed']}.",
            "",
            "| entry | score [95%] | stopped per episode | captured episodes [95%] | "
            "median interception time, s [95%] |",
            "| --- | --- | --- | --- | --- |",
        ]
        rows = [r for r in board["results"] if r["task"] == task["name"]]
        for r in sorted(rows, key=lambda r: -r["score"]):
            lines.append(
                f"| `{r['entry']}` | {_pct(r['score'])} [{_pct(r['score_lo'])}, "
                f"{_pct(r['score_hi'])}] | {r['stopped_per_episode_mean']:.2f} of "
                f"{r['attackers_per_episode']} | {_pct(r['capture_share'])} "
                f"[{_pct(r['capture_share_lo'])}, {_pct(r['capture_share_hi'])}] | "
                f"{_t(r['interception_time_median_s'])} [{_t(r['interception_time_lo_s'])}, "
                f"{_t(r['interception_time_hi_s'])}] |"
            )
        for s in board["skipped"]:
            if s["task"] == task["name"]:
                lines.append(f"| `{s['entry']}` | not played: {s['why']} | | | |")
    if board["left_out"]:
        lines += ["", "Left out of this suite: " + "; ".join(board["left_out"]) + "."]
    return "\n".join(lines) + "\n"


def write_board(plan: Plan, out: Path) -> dict:
    """Write ``leaderboard.json``, ``leaderboard.md`` and ``leaderboard.html``."""
    from uavintercept.experiments.leaderboard.page import page

    board = summarize(plan, out)
    text = json.dumps(finite(board), indent=2, allow_nan=False) + "\n"
    write_atomically(out / "leaderboard.json", text)
    write_atomically(out / "leaderboard.md", markdown(board))
    write_atomically(out / "leaderboard.html", page(board))
    return board
