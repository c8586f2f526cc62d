"""``docs/leaderboard.md`` and ``docs/leaderboard.json``: the standard suite (standard-v2)
for every built-in defence and attacker strategy and the example's trained policy, written
by the leaderboard.

Usage: ``python3 -m uavintercept.experiments.leaderboard_report --out docs [--workers N]``.
The slow test ``tests/test_leaderboard_report.py`` fails when the committed page is stale: it
plays again a sample of the cells (:func:`sample`: one task per entry, every entry of both
sides, seven of the eight tasks) and compares each to its committed row exactly, and renders
the page again from the committed figures. Regenerating and ``git diff docs/leaderboard.*``
checks every cell.
"""

from __future__ import annotations

import argparse
import json
import tempfile
from pathlib import Path

from uavintercept.experiments.leaderboard import STANDARD, load_suite, make_plan, play, write_board
from uavintercept.experiments.leaderboard.scores import markdown
from uavintercept.files import write_atomically
from uavintercept.records.json_safe import finite

POLICY = "examples/policies/cem-defenders.npz"  # from examples/train_cem.py --save (defaults)
COMMAND = "python3 -m uavintercept.experiments.leaderboard_report --out docs"
MARKER = "<!-- written by `python3 -m uavintercept.experiments.leaderboard_report`; do not edit -->"
ROOT = Path(__file__).resolve().parents[3]


def boards(work: Path, workers: int | None) -> dict[str, dict]:
    """Both sides' boards of the standard suite (defenders: the built-ins and the policy)."""
    suite = load_suite(STANDARD)
    policy = f"learned:{ROOT / POLICY}"
    out = {}
    for side, entries in (
        ("defenders", [*suite.head.defenders, policy]),
        ("attackers", list(suite.head.attackers)),
    ):
        plan = make_plan(suite, side, entries)
        play(plan, out=work / side, workers=workers)
        board = write_board(plan, work / side)
        out[side] = relabel(board, policy, f"learned:{POLICY}")
    return out


def sample(recorded: dict[str, dict]) -> list[tuple[str, str, str]]:
    """(side, entry, task) cells to play again: entry k of a side on the task (3k + o) mod n
    of the n tasks it played (o: 0 for the defenders, 1 for the attackers)."""
    cells = []
    for offset, side in enumerate(("defenders", "attackers")):
        rows = recorded[side]["results"]
        entries = list(dict.fromkeys(r["entry"] for r in rows))
        for k, entry in enumerate(entries):
            tasks = [r["task"] for r in rows if r["entry"] == entry]
            cells.append((side, entry, tasks[(3 * k + offset) % len(tasks)]))
    return cells


def check_sample(recorded: dict[str, dict], work: Path, workers: int | None = None) -> list[str]:
    """Play the :func:`sample` cells again; what differs from the recorded rows (none: the
    sample is current)."""
    suite = load_suite(STANDARD)
    policy = f"learned:{ROOT / POLICY}"
    differ = []
    for n, (side, entry, task) in enumerate(sample(recorded)):
        name = policy if entry == f"learned:{POLICY}" else entry
        plan = make_plan(suite, side, [name], [task])
        play(plan, out=work / f"{n}", workers=workers)
        (row,) = relabel(write_board(plan, work / f"{n}"), policy, f"learned:{POLICY}")["results"]
        want = next(
            r for r in recorded[side]["results"] if (r["entry"], r["task"]) == (entry, task)
        )
        if row != want:
            keys = sorted(k for k in {*row, *want} if row.get(k) != want.get(k))
            differ.append(f"{side} {entry} on {task}: {', '.join(keys)}")
    return differ


def relabel(board: dict, old: str, new: str) -> dict:
    """The board with the policy's absolute path written as the repository's relative one
    (and without the environment and the entries' origins: the page's numbers do not
    depend on them)."""
    text = json.dumps(finite(board)).replace(json.dumps(old)[1:-1], json.dumps(new)[1:-1])
    data = json.loads(text)
    data.pop("environment")
    data.pop("entries")
    return data


def page(found: dict[str, dict]) -> str:
    """The whole docs page."""
    suite = load_suite(STANDARD)
    lines = [
        MARKER,
        "",
        f"# The standard benchmark: {STANDARD}",
        "",
        "A fixed, versioned suite of interception tasks on which any strategy is scored, and the "
        "command that scores it:",
        "",
        "```bash",
        "uavintercept leaderboard --out results/board                  # the built-in defences",
        "uavintercept leaderboard --defenders voronoi-defense,learned:my.npz --out results/mine",
        "uavintercept leaderboard --attackers vo-evasion,saturation --out results/attackers",
        "```",
        "",
        "It plays every entry on every task on the sweep's Dask engines (`--workers N`, "
        "`--scheduler ADDRESS`; rerunning resumes, as a sweep does) and writes "
        "`leaderboard.json`, `leaderboard.md` and `leaderboard.html` (one page, offline, a "
        "sortable table and a bar chart per task).",
        "",
        "## The tasks",
        "",
        "Defender entries face each task's `attackers`; attacker entries face its fixed "
        "`defenders` (the attackers' suite mirrors the defenders'). Every entry on a task plays "
        "the same episodes (the task's seed).",
        "",
        "| task | what | defender entries face | attacker entries face | episodes | seed |",
        "| --- | --- | --- | --- | --- | --- |",
    ]
    for t in suite.tasks:
        s = t.spec
        lines.append(f"| `{s.name}` | {s.summary} | `{s.attackers}` | `{s.defenders}` | "
                     f"{s.episodes} | {s.seed} |")  # fmt: skip
    left = suite.head.left_out
    lines += [
        "",
        ("Left out: " + "; ".join(left) + ".")
        if left
        else (
            "`standard-v1` is this suite less the task `sensing-links` (left out until SPEC 12 "
            "was in the simulator): `--suite standard-v1` still plays it."
        ),
        "",
        "## Scoring",
        "",
        "The score of an entry on a task is the fraction of attackers stopped (captured), over "
        "every episode and attacker of the task; for an attacker entry, the fraction not "
        "stopped. Its 95% Wilson interval counts attackers as trials (in swarm tasks they are "
        "not independent, so the interval there is too narrow). Entries are ranked by the mean "
        "score over the tasks they play, those that play every task first; the mean's interval "
        "is the mean of the tasks' interval ends, and the ranking marks where it overlaps the "
        "next entry's. A learned policy plays only the tasks of its observation layout (the "
        "example's, 4 defenders against 1 attacker, skips the others: said in its rows).",
        "",
        "## Submitting an entry",
        "",
        "Package the strategy as a plug-in (an entry point in the group "
        "`uavintercept.strategies`, docs/writing-a-strategy.md; `examples/plugin/` is one, "
        "with a strategy for each side), or a trained policy as a policy file "
        "(`examples/train_cem.py --save FILE`, with the `rl` extra; then `learned:FILE`). "
        "Install the plug-in beside uavintercept with the `sweep` extra (from the checkout, "
        '`pip install ".[sweep]" PLUGIN`: uavintercept is not on PyPI); run `uavintercept '
        "leaderboard --defenders NAME --out DIR` (or `--attackers`: each side is its own "
        "board) at the suite's own episode counts, and send the package with the "
        "`leaderboard.json` it produced: it names the suite's version, the package's version "
        "(and commit, where it runs from a checkout), the Python, Numba and NumPy versions, "
        "and each entry's origin (a plug-in's distribution and version, a policy file's "
        "SHA-256), so anyone can rerun it. `tests/test_leaderboard_fresh_venv.py` (slow) "
        "does this in a fresh virtual environment: a plug-in and a policy trained there, "
        "ranked beside a built-in by one command.",
        "",
        "## Results",
        "",
        f"Written by `{COMMAND}` (`tests/test_leaderboard_report.py` fails when they are stale). "
        f"The trained policy is `{POLICY}`, from `python3 examples/train_cem.py --save {POLICY}`.",
        "",
    ]
    for side in ("defenders", "attackers"):
        body = markdown({**found[side], "environment": {"package_version": found[side]["version"]}})
        lines += [line.replace(f"# {STANDARD}", f"### {STANDARD}", 1) if line.startswith("# ")
                  else line.replace("## ", "#### ", 1) if line.startswith("## ") else line
                  for line in body.splitlines()[2:]]  # fmt: skip
        lines.append("")
    return "\n".join(lines).rstrip() + "\n"


def write(out: Path, workers: int | None = None) -> None:
    """Play both boards and write ``leaderboard.md`` and ``leaderboard.json`` into ``out``."""
    from uavintercept.version import __version__

    with tempfile.TemporaryDirectory() as tmp:
        found = boards(Path(tmp), workers)
    for board in found.values():
        board["version"] = __version__
    out = Path(out)
    write_atomically(out / "leaderboard.json", json.dumps(found, indent=2) + "\n")
    write_atomically(out / "leaderboard.md", page(found))


def main(argv: list[str] | None = None) -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--out", type=Path, required=True)
    ap.add_argument("--workers", type=int, default=None)
    args = ap.parse_args(argv)
    write(args.out, args.workers)
    print(f"wrote {args.out / 'leaderboard.md'} and {args.out / 'leaderboard.json'}")


if __name__ == "__main__":
    main()
