"""What each of ``uavintercept.jit``'s compile settings saves on a first run, measured side by side.

Usage:
    python benchmarks/compile_settings.py [--repeats 3] [--each]

Runs the README's first command (``uavintercept run``, the ``seed-fig8`` case) from an empty
compiled cache, in a new working directory, once per variant and repeat, the variants in
turn (A B C ... A B C ...), and prints for each the median wall time and the median CPU time
of the run's processes (user + system, the compile helper's included):

- as shipped (the compile helper on, ``game.compile_helper``);
- the same in one process (``UAVINTERCEPT_COMPILE_HELPER=0``): the compile work itself;
- in one process with the three settings of ``uavintercept.compile_settings`` undone:
  Numba's own flag comparison (``quick_flags``), LLVM's own token-factor limit (2048,
  ``TOKENFACTOR_LIMIT``) and Numba's two module rounds for kernels too
  (``one_pass_for_kernels``).

With ``--each``, also each of the three undone alone (in one process), and the shipped run
with the garbage collector's scan of every object at exit (``__main__.main`` freezes them,
``gc.freeze``, undone).

A variant is undone in the run's own process before it compiles anything (the helper is off
in those, so nothing else compiles). The figures move by a tenth or more between runs on a
shared machine: compare the rows of one call. Nothing here asserts: it reports.
"""

from __future__ import annotations

import argparse
import os
import statistics
import sys
import tempfile

from first_contact import timed

FLAGS = (
    "from numba.core import targetconfig as tc; c = tc.TargetConfig; "
    "c.__eq__, c.__hash__ = c.__eq__.numba, c.__hash__.numba"
)
TOKENS = (
    "import llvmlite.binding as ll; ll.set_option('', '-combiner-tokenfactor-inline-limit=2048')"
)
ROUNDS = (
    "from numba.core import codegen; c = codegen.CPUCodeLibrary; "
    "c._optimize_final_module = c._optimize_final_module.numba"
)
VARIANTS = {
    "as shipped (compile helper on)": ("1", ""),
    "one process (helper off)": ("0", ""),
    "one process, all three undone": ("0", f"{FLAGS}; {TOKENS}; {ROUNDS}"),
}
EACH = {
    "as shipped, collecting everything at exit": ("1", "import gc; gc.freeze = lambda: None"),
    "one process, Numba's flag comparison": ("0", FLAGS),
    "one process, LLVM's token-factor limit": ("0", TOKENS),
    "one process, two module rounds for kernels": ("0", ROUNDS),
}
CHILD = (
    "import sys, uavintercept.jit; {undo}\n"
    "from uavintercept.__main__ import main; sys.argv = ['uavintercept', 'run']; main()"
)


def first_run(helper: str, undo: str) -> tuple[float, float]:
    """(wall s, CPU s of the run's processes) of one first run from an empty cache."""
    with tempfile.TemporaryDirectory() as work, tempfile.TemporaryDirectory() as cache:
        env = {**os.environ, "UAVINTERCEPT_CACHE_DIR": cache, "NUMBA_CACHE_DIR": cache}
        env["UAVINTERCEPT_COMPILE_HELPER"] = helper
        argv = [sys.executable, "-c", CHILD.format(undo=undo)]
        return timed(argv, env, timeout=600, cwd=work)


def main(argv: list[str] | None = None) -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--repeats", type=int, default=3, help="runs of each variant")
    ap.add_argument("--each", action="store_true", help="also each setting undone alone")
    args = ap.parse_args(argv)
    variants = {**VARIANTS, **(EACH if args.each else {})}
    print(
        f"python {sys.version.split()[0]}, {os.cpu_count()} cores, load average "
        f"{os.getloadavg()[0]:.2f}; uavintercept run (seed-fig8) from an empty cache, "
        f"{args.repeats} run(s) of each, in turn\n"
    )
    runs: dict[str, list[tuple[float, float]]] = {name: [] for name in variants}
    for _ in range(args.repeats):
        for name, (helper, undo) in variants.items():
            runs[name].append(first_run(helper, undo))
    base = statistics.median(cpu for _, cpu in runs["one process (helper off)"])
    print(f"{'variant':44s} {'wall, s':>8s} {'CPU, s':>8s}  CPU / one process")
    for name, got in runs.items():
        wall = statistics.median(w for w, _ in got)
        cpu = statistics.median(c for _, c in got)
        print(f"{name:44s} {wall:8.2f} {cpu:8.2f}  {cpu / base:.2f}x")
    print(f"\nload average at the end {os.getloadavg()[0]:.2f}")


if __name__ == "__main__":
    main()
