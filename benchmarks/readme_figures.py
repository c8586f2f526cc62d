"""The README's table of current figures: measures them, writes docs/performance.json and
rewrites the table in README.md between its markers.

Usage:
    python benchmarks/readme_figures.py [--repeats 5] [--skip-suite] [--check]

Rows (each beside its target; ratios are taken within this one run):

1. Throughput of the full stack (``seed-montecarlo``, B = 660, the fused driver), and its
   ratio to the limit proxy (a fused Numba loop of bare pure-pursuit kinematics) measured in
   the same run (``throughput.run_bench``).
2. ``uavintercept run seed-montecarlo --episodes 660 --record 0`` with a warm cache, a fresh
   process (median of ``--repeats``).
3. The README's first command, ``uavintercept run``, from an empty cache: until its first
   output and until it ends, medians of ``FIRST_RUNS`` runs (``first_contact.first_runs``:
   the machine's speed moves by some 20% between runs).
4. Help latency: the slowest ``--help`` of every command and subcommand (medians).
5. ``InterceptVectorEnv`` at B = 1024 with random actions, when ``gymnasium`` is installed.
6. The README's test command, ``python3 -m pytest``, from an empty cache (``--skip-suite``
   leaves it out: "not measured").

``docs/performance.json`` records the figures, the machine's cores and load average, and
``sources``: a hash of the package's sources, ``pyproject.toml`` and ``constraints.txt``. A
slow test (``tests/test_readme_figures.py``) fails when that hash is not the current code's
(the figures are stale: rerun this script) or when the README's table is not the one this
script renders from the JSON. ``--check`` does the same without measuring.
"""

from __future__ import annotations

import argparse
import hashlib
import json
import os
import statistics
import subprocess
import sys
import tempfile
import time
from pathlib import Path

HERE = Path(__file__).resolve().parent
ROOT = HERE.parent
sys.path.insert(0, str(HERE))

JSON = ROOT / "docs" / "performance.json"
README = ROOT / "README.md"
BEGIN = "<!-- figures: written by benchmarks/readme_figures.py -->"
END = "<!-- figures: end -->"
FIRST_RUNS = 3  # first runs from an empty cache (median)


SOURCE_SUFFIXES = (".py", ".toml", ".js", ".html", ".css")  # the code, presets, the page


def sources_hash(root: Path = ROOT) -> str:
    """sha256 of every ``src/uavintercept`` file of ``SOURCE_SUFFIXES`` (by relative path:
    the code, the preset scenarios the figures play, the replay page), ``pyproject.toml`` and
    ``constraints.txt``: what the figures were measured on."""
    digest = hashlib.sha256()
    package = root / "src" / "uavintercept"
    files = sorted(p for p in package.rglob("*") if p.suffix in SOURCE_SUFFIXES and p.is_file())
    files += [root / "pyproject.toml", root / "constraints.txt"]
    for path in files:
        digest.update(str(path.relative_to(root)).encode())
        digest.update(path.read_bytes())
    return digest.hexdigest()


def cpu_model() -> str:
    """The CPU's model name (/proc/cpuinfo; the architecture where that has none): the
    figures differ several times over between machines of two cores."""
    try:
        for line in Path("/proc/cpuinfo").read_text().splitlines():
            if line.startswith("model name"):
                return line.partition(":")[2].strip()
    except OSError:
        pass
    return os.uname().machine


def _cli_s(args: list[str]) -> float:
    t0 = time.perf_counter()
    subprocess.run([sys.executable, "-m", "uavintercept", *args], capture_output=True, check=True)
    return time.perf_counter() - t0


def user_kernel_ratio(repeats: int) -> float:
    """A user's kernel strategy's agent-steps/s over the built-in pure pursuit's, both fused,
    in this run (``strategy_paths.rate``)."""
    from strategy_paths import ROWS_KERNEL, rate

    from uavintercept.config.loading import load_scenario

    scenario = load_scenario("seed-montecarlo")
    built_in, user = ROWS_KERNEL
    return rate(scenario, user, 660, repeats) / rate(scenario, built_in, 660, repeats)


def measure(repeats: int, suite: bool) -> dict:
    """Every row's figure; a dict of name -> value (seconds, agent-steps/s or a ratio)."""
    from first_contact import command_paths, environment, first_runs, median_s
    from throughput import run_bench

    figures: dict[str, float | None] = {}
    rows = run_bench(repeats=repeats, include_vmas=False)
    figures["throughput"] = rows[0].agent_steps_per_s
    figures["proxy_ratio"] = rows[0].ratio
    figures["user_kernel_ratio"] = user_kernel_ratio(repeats)
    from swarms import rate

    from uavintercept.config.loading import load_scenario

    figures["swarm_throughput"] = rate(load_scenario("swarm-32v16-waves"), 660, repeats)

    with tempfile.TemporaryDirectory() as tmp:
        _cli_s(["run", "seed-montecarlo", "--episodes", "2", "--out", f"{tmp}/warm"])
        args = ["run", "seed-montecarlo", "--episodes", "660", "--record", "0", "--out"]
        figures["warm_run_s"] = statistics.median(
            _cli_s(args + [f"{tmp}/{r}"]) for r in range(repeats)
        )

    env = environment()
    figures["first_output_s"], figures["first_run_s"] = first_runs(env, FIRST_RUNS)
    figures["help_s"] = max(
        median_s([sys.executable, "-m", "uavintercept", *path, "--help"], repeats, env)[0]
        for path in command_paths()
    )

    try:
        from envs import measure_vector

        figures["vector_env"] = measure_vector(1024, 300, 3)["agent_steps_per_s"]
    except ImportError:  # the rl extra is not installed
        figures["vector_env"] = None

    if suite:
        with tempfile.TemporaryDirectory() as cache:
            t0 = time.perf_counter()
            done = subprocess.run(
                [sys.executable, "-m", "pytest", "-q", "-p", "no:cacheprovider"],
                cwd=ROOT,
                env={**os.environ, "UAVINTERCEPT_CACHE_DIR": cache, "NUMBA_CACHE_DIR": cache},
                capture_output=True,
                text=True,
            )
            figures["suite_s"] = time.perf_counter() - t0
        if done.returncode != 0:
            raise SystemExit(f"the test suite failed:\n{done.stdout[-3000:]}")
    else:
        figures["suite_s"] = None
    return figures


ROWS = [  # key, what, target (comparison, threshold, unit), format, command
    (
        "throughput",
        "full stack, `seed-montecarlo`, B = 660 (agent-steps/s)",
        (">=", 1e7, ""),
        "{:.2e}",
        "`python3 benchmarks/run.py`",
    ),
    (
        "proxy_ratio",
        "the same ÷ bare fused pure-pursuit kinematics (same run)",
        (">=", 0.3, ""),
        "{:.2f}",
        "`python3 benchmarks/run.py`",
    ),
    (
        "user_kernel_ratio",
        "a user's kernel strategy ÷ a built-in's, fused (same run)",
        (">=", 0.8, ""),
        "{:.2f}",
        "`python3 benchmarks/strategy_paths.py`",
    ),
    (
        "swarm_throughput",
        "full stack, `swarm-32v16-waves` (32 v 16, SPEC 11), B = 660 (agent-steps/s)",
        (">=", 1e6, ""),
        "{:.2e}",
        "`python3 benchmarks/swarms.py`",
    ),
    (
        "warm_run_s",
        "`uavintercept run seed-montecarlo --episodes 660 --record 0`, warm cache",
        ("<", 2, " s"),
        "{:.2f} s",
        "`python3 benchmarks/run.py`",
    ),
    (
        "first_output_s",
        f"`uavintercept run` from an empty cache: first output (median of {FIRST_RUNS})",
        ("<", 1, " s"),
        "{:.2f} s",
        "`python3 benchmarks/first_contact.py`",
    ),
    (
        "first_run_s",
        f"`uavintercept run` from an empty cache: whole run, compiling included (median of "
        f"{FIRST_RUNS})",
        ("<", 25, " s"),
        "{:.1f} s",
        "`python3 benchmarks/first_contact.py`",
    ),
    (
        "help_s",
        "slowest `--help` of every command",
        ("<", 0.5, " s"),
        "{:.2f} s",
        "`python3 benchmarks/first_contact.py`",
    ),
    (
        "vector_env",
        "`InterceptVectorEnv`, B = 1024, random actions (agent-steps/s)",
        (">=", 1e6, ""),
        "{:.2e}",
        "`python3 benchmarks/envs.py`",
    ),
    (
        "suite_s",
        "`python3 -m pytest` (the quick suite) from an empty cache",
        ("<", 180, " s"),
        "{:.0f} s",
        "`python3 benchmarks/readme_figures.py`",
    ),
]


def render(data: dict) -> str:
    """The README's table (between the markers) from docs/performance.json's data."""
    f = data["figures"]
    lines = [
        BEGIN,
        f"Measured on {data['machine']} (load average {data['load_average']:.1f} at the start)"
        f" by `python3 benchmarks/readme_figures.py`, which writes `docs/performance.json`:",
        "",
        "| figure | target | now | met | measured in detail by |",
        "| --- | --- | --- | --- | --- |",
    ]
    for key, what, (op, threshold, unit), fmt, command in ROWS:
        value = f.get(key)
        target = f"{'≥' if op == '>=' else '<'} {f'{threshold:g}'.replace('e+0', 'e')}{unit}"
        if value is None:
            shown, met = "not measured", "-"
        else:
            ok = value >= threshold if op == ">=" else value < threshold
            shown, met = fmt.format(value), "yes" if ok else "**no**"
        lines.append(f"| {what} | {target} | {shown} | {met} | {command} |")
    lines.append(END)
    return "\n".join(lines)


def readme_with(table: str, text: str) -> str:
    """README text with the table between the markers replaced."""
    start, end = text.index(BEGIN), text.index(END) + len(END)
    return text[:start] + table + text[end:]


def problems() -> list[str]:
    """Why the committed figures are not current (empty when they are)."""
    if not JSON.exists():
        return [f"{JSON.relative_to(ROOT)} is missing"]
    data = json.loads(JSON.read_text())
    found = []
    if data["sources"] != sources_hash():
        found.append("docs/performance.json was measured on other sources: the figures are stale")
    text = README.read_text()
    if BEGIN not in text or END not in text:
        found.append("README.md has no figures table between its markers")
    elif readme_with(render(data), text) != text:
        found.append("README.md's figures table is not the one docs/performance.json renders")
    return found


def main(argv: list[str] | None = None) -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--repeats", type=int, default=5, help="timed runs per figure (median)")
    ap.add_argument("--skip-suite", action="store_true", help="do not time the test suite")
    ap.add_argument("--check", action="store_true", help="only say whether the figures are current")
    args = ap.parse_args(argv)
    if args.check:
        found = problems()
        print("\n".join(found) if found else "the README's figures are current")
        raise SystemExit(1 if found else 0)
    load = os.getloadavg()[0]
    figures = measure(args.repeats, not args.skip_suite)
    data = {
        "machine": f"{os.cpu_count()} cores ({os.uname().machine}, {cpu_model()})",
        "load_average": load,
        "measured": time.strftime("%Y-%m-%d"),
        "sources": sources_hash(),
        "figures": figures,
    }
    JSON.write_text(json.dumps(data, indent=1) + "\n")
    table = render(data)
    README.write_text(readme_with(table, README.read_text()))
    print(table)


if __name__ == "__main__":
    main()
