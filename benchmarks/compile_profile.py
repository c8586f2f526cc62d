"""Where the first compilation's time goes: the tree of Numba compilations of one run.

Usage:
    python benchmarks/compile_profile.py [--scenario seed-fig8] [--helper] [--min-s 0.25]

Runs ``simulate`` of one episode in a fresh process with an empty compiled cache and prints
every Numba compilation it made, nested as Numba made them (a function's callees are
compiled while it is typed): the seconds each took including its callees, and its own
seconds (``self``: its typing, lowering and LLVM work, machine code included, less its
callees'). Compilations under ``--min-s`` are left out of the listing, not of the sums.

By default the compile helper is off (``UAVINTERCEPT_COMPILE_HELPER=0``), so the whole tree
is this one process's; with ``--helper``, what the helper compiled is missing from the tree
and its wait shows in the driver's own seconds. Nothing here asserts: it reports.
"""

from __future__ import annotations

import argparse
import json
import os
import subprocess
import sys
import tempfile

CHILD = """
import json, sys, time
from numba.core import event
from uavintercept.config.loading import load_scenario
from uavintercept.game.simulate import simulate

roots, stack = [], []

class Tree(event.Listener):
    def on_start(self, ev):
        f = ev.data["dispatcher"].py_func
        node = {"name": f.__module__.rsplit(".", 1)[-1] + "." + f.__qualname__,
                "t0": time.perf_counter(), "kids": []}
        (stack[-1]["kids"] if stack else roots).append(node)
        stack.append(node)

    def on_end(self, ev):
        node = stack.pop()
        node["s"] = time.perf_counter() - node.pop("t0")

event.register("numba:compile", Tree())
t0 = time.perf_counter()
simulate(load_scenario(sys.argv[1]), episodes=1)
print(json.dumps({"wall_s": time.perf_counter() - t0, "roots": roots}))
"""


def show(node: dict, min_s: float, depth: int = 0) -> None:
    """Print ``node`` and its callees above ``min_s``, indented by depth."""
    own = node["s"] - sum(k["s"] for k in node["kids"])
    if node["s"] >= min_s:
        print(f"{'  ' * depth}{node['s']:7.2f} s  (self {own:5.2f} s)  {node['name']}")
    for kid in node["kids"]:
        show(kid, min_s, depth + 1)


def count(nodes: list[dict]) -> int:
    return sum(1 + count(n["kids"]) for n in nodes)


def main(argv: list[str] | None = None) -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--scenario", default="seed-fig8", help="preset or scenario file")
    ap.add_argument("--helper", action="store_true", help="leave the compile helper on")
    ap.add_argument("--min-s", type=float, default=0.25, help="shortest compilation listed")
    args = ap.parse_args(argv)
    with tempfile.TemporaryDirectory() as cache:
        env = {**os.environ, "UAVINTERCEPT_CACHE_DIR": cache, "NUMBA_CACHE_DIR": cache}
        env["UAVINTERCEPT_COMPILE_HELPER"] = "1" if args.helper else "0"
        done = subprocess.run(
            [sys.executable, "-c", CHILD, args.scenario],
            env=env,
            capture_output=True,
            text=True,
            check=False,
        )
    if done.returncode != 0:
        raise SystemExit(done.stderr[-3000:])
    data = json.loads(done.stdout.splitlines()[-1])
    print(
        f"{args.scenario}, one episode from an empty cache, compile helper "
        f"{'on' if args.helper else 'off'}; {os.cpu_count()} cores, load average "
        f"{os.getloadavg()[0]:.2f}"
    )
    total = sum(n["s"] for n in data["roots"])
    print(
        f"{count(data['roots'])} compilations, {total:.2f} s of {data['wall_s']:.2f} s "
        "(simulate, compiling included)\n"
    )
    for node in data["roots"]:
        show(node, args.min_s)


if __name__ == "__main__":
    main()
