"""What a newcomer waits for (issue 13), each figure beside its target, measured in one run.

Usage:
    python benchmarks/first_contact.py [--repeats 5] [--first-runs 3] [--skip-first-run]
        [--baseline-src DIR]

Rows:

1. Baseline: a bare interpreter (``python -c pass``), the floor under every other row.
2. Import of the command line: ``import uavintercept.cli`` timed inside a fresh process.
3. Help latency: ``python -m uavintercept [COMMAND ...] --help`` for the top level and every
   command and subcommand, wall time of a fresh process (target < 0.5 s each), and the same
   through the ``uavintercept`` console script, and through pyenv's shell shim where there is
   one (a bash script that finds the interpreter: some 0.3 s of its own on this machine).
4. First run from an empty Numba cache: ``python -m uavintercept run`` (the README's first
   command) with ``NUMBA_CACHE_DIR`` pointing at a new empty directory, so every kernel it
   needs is compiled: the seconds until its first output and until it ends (targets: 1 s and
   25 s), medians of ``--first-runs``. ``first_run_from_empty_cache`` is the hook for this
   row. Before them, one such run with the compile helper off
   (``UAVINTERCEPT_COMPILE_HELPER=0``); with ``--baseline-src``, the baseline checkout's first
   runs taken in turn with this one's.

Timings are medians of fresh processes, wall time and (in brackets) the process's own CPU
time, user + system: on a busy shared machine the wall time grows with the load while the CPU
time stays near what an idle machine's wall time would be (a help is one thread). Compare
figures printed by the same run (the load average is printed first). ``--baseline-src DIR``
also times the help of another checkout's ``src`` (e.g. an earlier commit's, from
``git archive``) in the same run, and its first runs. Nothing here asserts: it reports.
"""

from __future__ import annotations

import argparse
import os
import resource
import selectors
import shutil
import statistics
import subprocess
import sys
import tempfile
import time
from pathlib import Path

HELP_TARGET_S = 0.5
FIRST_OUTPUT_TARGET_S = 1.0
FIRST_RUN_TARGET_S = 25.0
SRC = Path(__file__).resolve().parents[1] / "src"


def met(ok: bool) -> str:
    """How a target reads in the tables."""
    return "met" if ok else "NOT met"


def environment(src: Path = SRC) -> dict[str, str]:
    """The environment of the measured processes: ``src``'s package first, byte code written
    (as an installed package has it; the first process writes it)."""
    env = {k: v for k, v in os.environ.items() if k != "PYTHONDONTWRITEBYTECODE"}
    path = os.environ.get("PYTHONPATH", "")
    return {**env, "PYTHONPATH": os.pathsep.join(p for p in (str(src), path) if p)}


def timed(
    argv: list[str], env: dict | None = None, timeout: float = 120, cwd: str | None = None
) -> tuple[float, float]:
    """(wall, CPU) seconds of one fresh process running ``argv`` (it must exit with 0); the
    CPU time, user + system, includes its own children's (the compile helper's)."""
    before = resource.getrusage(resource.RUSAGE_CHILDREN)
    t0 = time.perf_counter()
    proc = subprocess.run(argv, capture_output=True, text=True, timeout=timeout, env=env, cwd=cwd)
    took = time.perf_counter() - t0
    after = resource.getrusage(resource.RUSAGE_CHILDREN)
    if proc.returncode != 0:
        raise RuntimeError(f"{' '.join(argv)} failed ({proc.returncode}):\n{proc.stderr[-2000:]}")
    cpu = (after.ru_utime - before.ru_utime) + (after.ru_stime - before.ru_stime)
    return took, cpu


def median_s(argv: list[str], repeats: int, env: dict | None = None) -> tuple[float, float]:
    """Median wall and median CPU time of ``repeats`` fresh processes, s."""
    runs = [timed(argv, env) for _ in range(repeats)]
    return statistics.median(r[0] for r in runs), statistics.median(r[1] for r in runs)


def row(label: str, wall: float, cpu: float, target: float | None = None, note: str = "") -> None:
    """One line: the label, wall [CPU] seconds, and the target's verdict on the wall time."""
    verdict = "" if target is None else f"  (target < {target} s: {met(wall < target)})"
    print(f"{label:58s} {wall:6.3f} s [{cpu:5.3f}]{verdict}{note}")


def command_paths() -> list[list[str]]:
    """Every command path of the CLI: [], ["run"], ..., ["scenario", "show"], ..."""
    import typer

    from uavintercept.cli import app

    paths: list[list[str]] = []

    def walk(command, prefix: list[str]) -> None:
        paths.append(prefix)
        for name, sub in getattr(command, "commands", {}).items():
            walk(sub, [*prefix, name])

    walk(typer.main.get_command(app), [])
    return paths


def baseline(repeats: int, env: dict) -> None:
    wall, cpu = median_s([sys.executable, "-c", "pass"], repeats, env)
    row("python -c pass (bare interpreter: the floor of every row)", wall, cpu)


IMPORT_CODE = (
    "import time; t = time.perf_counter(); import uavintercept.cli; print(time.perf_counter() - t)"
)


def cli_import(repeats: int, env: dict) -> None:
    times = []
    for _ in range(repeats):
        out = subprocess.run(
            [sys.executable, "-c", IMPORT_CODE], capture_output=True, text=True, env=env
        )
        times.append(float(out.stdout))
    t = statistics.median(times)
    print(f"{'import uavintercept.cli (inside the process, wall)':58s} {t:6.3f} s")


def help_latency(repeats: int, env: dict, title: str = "this checkout") -> None:
    print(
        f"\n== help latency, {title}: fresh process, median of {repeats}, wall [CPU] "
        f"(target < {HELP_TARGET_S} s) =="
    )
    worst = (0.0, 0.0)
    for path in command_paths():
        argv = [sys.executable, "-m", "uavintercept", *path, "--help"]
        wall, cpu = median_s(argv, repeats, env)
        worst = max(worst, (wall, cpu))
        row(" ".join(["uavintercept", *path, "--help"]), wall, cpu, HELP_TARGET_S)
    row("slowest", *worst, HELP_TARGET_S)
    if title != "this checkout":
        return
    shim = Path(os.environ.get("PYENV_ROOT", Path.home() / ".pyenv")) / "shims" / "uavintercept"
    scripts = [(shutil.which("uavintercept"), " (the console script)")]
    scripts.append((str(shim) if shim.is_file() else None, " (pyenv's shell shim)"))
    for script, note in scripts:
        if script:
            wall, cpu = median_s([script, "--help"], repeats, env)
            row(f"{script} --help", wall, cpu, HELP_TARGET_S, note)


def first_run_from_empty_cache(
    env: dict, timeout: float = 600, helper: bool = True
) -> tuple[float, float]:
    """The README's first command, ``uavintercept run``, with an empty Numba cache.

    Returns (seconds until its first byte of output, seconds until it ended). It runs in a new
    working directory (so it writes a new ``results/seed-fig8``) with ``NUMBA_CACHE_DIR`` and
    ``UAVINTERCEPT_CACHE_DIR`` set to a new empty directory: every kernel the run needs is
    compiled, as on a fresh install. ``helper=False`` turns off the compile helper
    (``UAVINTERCEPT_COMPILE_HELPER=0``, ``compile.helper``): the baseline it is
    compared with.
    """
    with tempfile.TemporaryDirectory() as work, tempfile.TemporaryDirectory() as cache:
        run_env = {**env, "NUMBA_CACHE_DIR": cache, "UAVINTERCEPT_CACHE_DIR": cache}
        run_env["UAVINTERCEPT_COMPILE_HELPER"] = "1" if helper else "0"
        t0 = time.perf_counter()
        proc = subprocess.Popen(
            [sys.executable, "-m", "uavintercept", "run"],
            stdout=subprocess.PIPE,
            stderr=subprocess.PIPE,
            cwd=work,
            env=run_env,
        )
        first = None
        sel = selectors.DefaultSelector()
        for stream in (proc.stdout, proc.stderr):
            sel.register(stream, selectors.EVENT_READ)
        open_streams = 2
        while open_streams:
            for key, _ in sel.select(timeout=timeout):
                chunk = os.read(key.fileobj.fileno(), 65536)
                if not chunk:
                    sel.unregister(key.fileobj)
                    open_streams -= 1
                elif first is None:
                    first = time.perf_counter() - t0
        proc.wait(timeout=timeout)
        total = time.perf_counter() - t0
        if proc.returncode != 0:
            raise RuntimeError(f"uavintercept run failed with status {proc.returncode}")
        return (total if first is None else first), total


def first_runs(env: dict, runs: int) -> tuple[float, float]:
    """Medians of ``runs`` first runs from an empty cache: (first output, whole run), s."""
    times = [first_run_from_empty_cache(env) for _ in range(runs)]
    return statistics.median(t[0] for t in times), statistics.median(t[1] for t in times)


def first_run(env: dict, runs: int, other: dict | None = None) -> None:
    print(
        f"\n== first run from an empty Numba cache: uavintercept run (seed-fig8), median of "
        f"{runs}{', in turn with the baseline checkout' if other else ''} =="
    )
    _, alone = first_run_from_empty_cache(env, helper=False)
    mine, theirs = [], []
    for _ in range(runs):  # in turn, so that both see the same changes of the machine's load
        mine.append(first_run_from_empty_cache(env))
        if other is not None:
            theirs.append(first_run_from_empty_cache(other)[1])
    first = statistics.median(t[0] for t in mine)
    total = statistics.median(t[1] for t in mine)
    print(
        f"{'whole run, compiling in this process only (one run)':58s} {alone:6.2f} s  "
        f"(with the compile helper: {total / alone:.2f}x)"
    )
    if theirs:
        base = statistics.median(theirs)
        print(
            f"{'whole run, the baseline checkout':58s} {base:6.2f} s  (this checkout: "
            f"{total / base:.2f}x; runs: {', '.join(f'{t:.1f}' for t in theirs)})"
        )
    print(
        f"{'first output':58s} {first:6.2f} s  (target < {FIRST_OUTPUT_TARGET_S:.0f} s: "
        f"{met(first < FIRST_OUTPUT_TARGET_S)})"
    )
    print(
        f"{'whole run':58s} {total:6.2f} s  (target < {FIRST_RUN_TARGET_S:.0f} s: "
        f"{met(total < FIRST_RUN_TARGET_S)}; runs: {', '.join(f'{t[1]:.1f}' for t in mine)})"
    )


def main(argv: list[str] | None = None) -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--repeats", type=int, default=5, help="fresh processes per figure")
    ap.add_argument(
        "--skip-first-run", action="store_true", help="skip the ~1 min compile of the first run"
    )
    ap.add_argument("--first-runs", type=int, default=3, help="first runs (median)")
    ap.add_argument("--baseline-src", type=Path, help="another checkout's src/ to time beside")
    args = ap.parse_args(argv)
    if args.first_runs < 1:
        ap.error(f"--first-runs must be at least 1, got {args.first_runs}")
    env = environment()
    print(
        f"python {sys.version.split()[0]} ({sys.executable}), {os.cpu_count()} cores, "
        f"load average {os.getloadavg()[0]:.2f}\n"
    )
    subprocess.run([sys.executable, "-m", "uavintercept", "--help"], env=env, capture_output=True)
    baseline(args.repeats, env)
    cli_import(args.repeats, env)
    help_latency(args.repeats, env)
    other = None
    if args.baseline_src:
        other = environment(args.baseline_src.resolve())
        subprocess.run([sys.executable, "-m", "uavintercept", "--help"], env=other,
                       capture_output=True)  # fmt: skip
        help_latency(args.repeats, other, f"baseline {args.baseline_src}")
    if not args.skip_first_run:
        first_run(env, args.first_runs, other)
    print(f"\nload average {os.getloadavg()[0]:.2f} at the end")


if __name__ == "__main__":
    main()
