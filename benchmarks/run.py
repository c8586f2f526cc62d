"""Every performance target of the project, measured in one run, beside its baseline.

Usage:
    python benchmarks/run.py [--quick] [--skip-compile]

Sections (each prints its figures, the target and whether it is met):

1. Throughput: the full stack at B = 660 beside the simple baseline through the same loop,
   the fused limit proxy and, if installed, VMAS (``uavintercept.bench``).
2. End to end: the study's 660 episodes through the CLI (``run`` and the paired
   ``experiment``), each a fresh process with a warm cache.
3. Compilation: the first run in a fresh Numba cache directory, then a second process that
   loads that cache.
4. Scaling: per-step cost against N defenders and M attackers, with the fitted exponent.
5. Memory: peak RSS of B = 4,096 episodes without trajectories; the size of recorded
   trajectories per episode.

Timings are medians; the machine is shared, so ratios measured in the same run are the
figures to compare. Nothing here asserts: it reports.
"""

from __future__ import annotations

import argparse
import json
import os
import statistics
import subprocess
import sys
import tempfile
import time
from pathlib import Path

import numpy as np
from throughput import met

HERE = Path(__file__).resolve().parent
E2E_TARGET_S = 2.0
COMPILE_TARGET_S = 30.0
RSS_TARGET_MB = 500.0


def _python(code: str, env: dict | None = None, timeout: float = 300) -> tuple[float, str]:
    """Run ``code`` in a fresh interpreter; (wall s, stdout)."""
    t0 = time.perf_counter()
    out = subprocess.run(
        [sys.executable, "-c", code],
        capture_output=True,
        text=True,
        timeout=timeout,
        env={**os.environ, **(env or {})},
    )
    if out.returncode != 0:
        raise RuntimeError(f"benchmark subprocess failed:\n{out.stderr[-3000:]}")
    return time.perf_counter() - t0, out.stdout


def _cli(args: list[str], timeout: float = 300) -> float:
    """Wall time of ``python -m uavintercept ARGS`` in a fresh process, s."""
    t0 = time.perf_counter()
    subprocess.run(
        [sys.executable, "-m", "uavintercept", *args],
        capture_output=True,
        text=True,
        timeout=timeout,
        check=True,
    )
    return time.perf_counter() - t0


def throughput(quick: bool) -> None:
    from throughput import format_table, run_bench

    print("== 1. Throughput (seed-montecarlo, B = 660) ==")
    print(format_table(run_bench(quick=quick)))


def end_to_end(quick: bool) -> None:
    print("\n== 2. End to end: 660 episodes through the CLI, warm cache ==")
    repeats = 1 if quick else 3
    with tempfile.TemporaryDirectory() as tmp:
        runs = {
            "uavintercept run seed-montecarlo --episodes 660 --record 0": [
                "run",
                "seed-montecarlo",
                "--episodes",
                "660",
                "--record",
                "0",
                "--out",
            ],  # fmt: skip
            "uavintercept experiment seed-montecarlo (330 pairs, chunks of 330)": [
                "experiment",
                "seed-montecarlo",
                "--out",
            ],  # fmt: skip
            "uavintercept experiment seed-montecarlo --chunk-size 66": [
                "experiment",
                "seed-montecarlo",
                "--chunk-size",
                "66",
                "--out",
            ],  # fmt: skip
        }
        _cli(["run", "seed-montecarlo", "--episodes", "2", "--out", f"{tmp}/warm"])
        for k, (label, args) in enumerate(runs.items()):
            # a fresh directory each time: an experiment would resume (skip) finished chunks
            wall = statistics.median(_cli(args + [f"{tmp}/{k}-{r}"]) for r in range(repeats))
            ok = wall < E2E_TARGET_S
            print(f"{label:66s} {wall:6.2f} s  (target < {E2E_TARGET_S} s: {met(ok)})")
    t, _ = _python("import uavintercept.cli")
    print(f"{'(of which: python start + import uavintercept.cli)':66s} {t:6.2f} s")


COMPILE_CODE = """
import time
t0 = time.perf_counter()
from uavintercept import load_scenario, simulate
t1 = time.perf_counter()
simulate(load_scenario("seed-montecarlo"), episodes=2, record=0)
t2 = time.perf_counter()
simulate(load_scenario("seed-fig8"), episodes=1)
t3 = time.perf_counter()
print(t1 - t0, t2 - t1, t3 - t2)
"""


def compilation() -> None:
    print("\n== 3. Compilation: fresh Numba cache, then a second process ==")
    with tempfile.TemporaryDirectory() as cache:
        env = {"NUMBA_CACHE_DIR": cache}
        for label in ("first process (compiles)", "second process (cache)"):
            wall, out = _python(COMPILE_CODE, env=env, timeout=600)
            imp, mc, fig8 = (float(x) for x in out.split())
            line = (
                f"{label:26s} process {wall:6.2f} s: import {imp:5.2f} s, first simulate "
                f"{mc:6.2f} s, then seed-fig8 {fig8:5.2f} s"
            )
            if label.startswith("first"):
                ok = mc + fig8 < COMPILE_TARGET_S
                line += f"; both {mc + fig8:5.2f} s  (target < {COMPILE_TARGET_S:.0f} s: {met(ok)})"
            print(line)


SCALING_CODE = """
import sys, json
sys.setrecursionlimit(20000)
sys.path.insert(0, {here!r})
from scaling import per_step_cost
print(json.dumps(per_step_cost({n}, {m}, episodes={b})))
"""


def scaling(quick: bool) -> None:
    b = 16 if quick else 64
    print(f"\n== 4. Scaling: per-step cost of the full stack (B = {b} episodes per batch) ==")
    sweeps = {"N defenders (M = 1)": [(n, 1) for n in (4, 16, 64, 256, 1000)]}
    sweeps["M attackers (N = 4)"] = [(4, m) for m in (1, 5, 20, 50)]
    for title, points in sweeps.items():
        xs, ys = [], []
        print(f"{title}:")
        print(f"  {'N':>5s} {'M':>3s} {'ms/step':>9s} {'us/episode-step':>16s} {'steps':>6s}")
        for n, m in points:
            _, out = _python(SCALING_CODE.format(here=str(HERE), n=n, m=m, b=b), timeout=600)
            r = json.loads(out.strip().splitlines()[-1])
            print(
                f"  {n:5d} {m:3d} {r['ms_per_step']:9.3f} {r['us_per_episode_step']:16.2f} "
                f"{r['steps']:6d}"
            )
            xs.append(n if "N defenders" in title else m)
            ys.append(r["ms_per_step"])
        slope = np.polyfit(np.log(xs), np.log(ys), 1)[0]
        tail = np.polyfit(np.log(xs[-3:]), np.log(ys[-3:]), 1)[0]
        ok = tail <= 1.2  # N log N over this range has a local exponent of about 1.1-1.2
        print(
            f"  fitted exponent: {slope:.2f} over all points, {tail:.2f} over the last three "
            f"(target: no worse than N log N, exponent <= ~1.2: {met(ok)})"
        )


MEMORY_CODE = """
from uavintercept import load_scenario, simulate

def peak_mb():  # VmHWM: this process's own high-water mark (ru_maxrss would also count the
    for line in open("/proc/self/status"):  # parent's pages at fork)
        if line.startswith("VmHWM:"):
            return int(line.split()[1]) / 1024

sc = load_scenario("seed-montecarlo")
simulate(sc, episodes=2, record=0)
base = peak_mb()
r = simulate(sc, episodes={episodes}, batch_size={batch}, record={record})
peak = peak_mb()
traj = 0 if r.trajectories is None else sum(v.nbytes for v in r.trajectories.data.values())
print(base, peak, traj / 2**20, r.wall_s)
"""


def memory(quick: bool) -> None:
    print("\n== 5. Memory ==")
    b = 1024 if quick else 4096
    _python(MEMORY_CODE.format(episodes=2, batch=2, record=0))  # (re)compile, if needed, here
    _, out = _python(MEMORY_CODE.format(episodes=b, batch=b, record=0))
    base, peak, _, wall = (float(x) for x in out.split())
    print(
        f"B = {b} episodes in one batch, no trajectories: peak RSS {peak:.0f} MB "
        f"(after warm-up {base:.0f} MB; {wall:.1f} s)  (target < {RSS_TARGET_MB:.0f} MB: "
        f"{met(peak < RSS_TARGET_MB)})"
    )
    _, out = _python(MEMORY_CODE.format(episodes=660, batch=660, record=660))
    base, peak, traj_mb, _ = (float(x) for x in out.split())
    per_episode = traj_mb / 660
    print(
        f"660 episodes, every trajectory recorded: peak RSS {peak:.0f} MB, trajectories "
        f"{traj_mb:.0f} MB ({per_episode:.2f} MB per episode; held whole, 1e5 episodes "
        f"would need {per_episode * 1e5 / 1024:.0f} GB; streamed by chunk with "
        "simulate(trajectories_to=DIR), one chunk: benchmarks/trajectory_memory.py)"
    )


def main(argv: list[str] | None = None) -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--quick", action="store_true", help="fewer repeats, smaller batches")
    ap.add_argument("--skip-compile", action="store_true", help="skip the ~30 s compile test")
    args = ap.parse_args(argv)
    import numba

    from uavintercept.version import __version__

    print(
        f"uavintercept {__version__}, numba {numba.__version__}, {os.cpu_count()} cores, "
        f"load average {os.getloadavg()[0]:.2f}"
    )
    throughput(args.quick)
    end_to_end(args.quick)
    if not args.skip_compile:
        compilation()
    scaling(args.quick)
    memory(args.quick)


if __name__ == "__main__":
    main()
