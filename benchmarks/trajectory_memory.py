"""Peak memory of a run that records every episode, streamed to disk by chunk.

Each measurement is a fresh interpreter that compiles (or loads from the cache) with a
2-episode run, then runs the measured one and reads its own high-water mark, VmHWM in
/proc/self/status. Printed, for the same episodes, seed and batch size:

1. no trajectories recorded (the simulation's own memory);
2. every episode recorded, streamed with ``simulate(..., trajectories_to=DIR)`` into a
   temporary directory: memory holds one chunk's recording at most;
3. what keeping them all in memory would hold: bytes per recorded episode (from the chunk
   files' arrays, at each chunk's own number of rows) x episodes, and what joining them into
   one ``Trajectories`` holds (every chunk padded to the longest). With ``--in-memory`` that
   run is also measured (it needs that much memory).

Usage:
    python benchmarks/trajectory_memory.py [--episodes 20000] [--batch-size 1024]
        [--full-stack] [--in-memory]

The default (seed-montecarlo with pure-pursuit defenders against a direct attacker) runs in
well under two minutes on two cores; ``--full-stack`` keeps the preset's strategies
(voronoi-defense against vo-evasion), whose recording is several times larger and slower.
Nothing here asserts: it reports.
"""

from __future__ import annotations

import argparse
import json
import os
import subprocess
import sys
import tempfile

CODE = """
import json, sys, time
from uavintercept import load_scenario, simulate

def peak_mb():  # VmHWM: this process's own high-water mark
    for line in open("/proc/self/status"):
        if line.startswith("VmHWM:"):
            return int(line.split()[1]) / 1024  # kB -> MB

args = json.loads(sys.argv[1])
sc = load_scenario("seed-montecarlo")
simulate(sc, episodes=2, record=0, **args["strategies"])  # compile or load the cache
base = peak_mb()
t0 = time.perf_counter()
r = simulate(sc, episodes=args["episodes"], batch_size=args["batch"], record=args["record"],
             seed=1, trajectories_to=args["to"], **args["strategies"])
wall = time.perf_counter() - t0
peak = peak_mb()
held = 0
if args["to"] is None and r.trajectories is not None:
    held = sum(v.nbytes for v in r.trajectories.data.values())
print(json.dumps({"base_mb": base, "peak_mb": peak, "wall_s": wall, "held_bytes": held}))
"""


def measure(episodes: int, batch: int, record: int, to: str | None, strategies: dict) -> dict:
    """One run in a fresh interpreter: its peak RSS and wall time (see ``CODE``)."""
    args = json.dumps(
        {"episodes": episodes, "batch": batch, "record": record, "to": to, "strategies": strategies}
    )
    out = subprocess.run(
        [sys.executable, "-c", CODE, args], capture_output=True, text=True, env=os.environ.copy()
    )
    if out.returncode != 0:
        raise RuntimeError(f"benchmark subprocess failed:\n{out.stderr[-3000:]}")
    return json.loads(out.stdout.strip().splitlines()[-1])


def recorded_sizes(directory: str) -> tuple[int, int, int]:
    """(bytes of the chunks' arrays, their bytes joined and padded, bytes on disk) of a
    trajectory directory, reading one chunk file at a time."""
    from pathlib import Path

    import numpy as np

    from uavintercept.records.store import INDEX

    directory = Path(directory)
    chunks = json.loads((directory / INDEX).read_text())["chunks"]
    longest = max(c["rows"] for c in chunks)
    arrays = padded = 0
    for c in chunks:
        with np.load(directory / c["file"]) as f:
            size = sum(f[k].nbytes for k in f.files if k != "episodes")
        arrays += size
        padded += size * longest // c["rows"]
    disk = sum(p.stat().st_size for p in directory.iterdir())
    return arrays, padded, disk


def main(argv: list[str] | None = None) -> None:
    """Measure and print (see the module docstring)."""
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--episodes", type=int, default=20_000)
    ap.add_argument("--batch-size", type=int, default=1024)
    ap.add_argument("--full-stack", action="store_true", help="the preset's own strategies")
    ap.add_argument("--in-memory", action="store_true", help="also measure the in-memory run")
    a = ap.parse_args(argv)
    strategies = {} if a.full_stack else {"defenders": "pure-pursuit", "attacker": "direct"}
    n, b = a.episodes, a.batch_size
    label = "preset strategies" if a.full_stack else "pure-pursuit vs direct"
    print(f"seed-montecarlo ({label}), {n} episodes, batch size {b}, seed 1")
    measure(2, 2, 0, None, strategies)  # compile once into the cache, outside the figures
    plain = measure(n, b, 0, None, strategies)
    print(
        f"no trajectories:             peak RSS {plain['peak_mb']:7.0f} MB "
        f"({plain['wall_s']:.1f} s; {plain['base_mb']:.0f} MB after the warm-up run)"
    )
    with tempfile.TemporaryDirectory(prefix="traj-memory-") as tmp:
        to = os.path.join(tmp, "trajectories")
        streamed = measure(n, b, n, to, strategies)
        arrays, padded, disk = recorded_sizes(to)
        files = len(os.listdir(to)) - 1
    print(
        f"all recorded, streamed:      peak RSS {streamed['peak_mb']:7.0f} MB "
        f"({streamed['wall_s']:.1f} s; {files} chunk files, {disk / 2**20:.0f} MB on disk)"
    )
    print(
        f"all recorded, in memory:     {arrays / 2**20:7.0f} MB of arrays = "
        f"{arrays / n / 1024:.1f} KB per recorded episode x {n} episodes "
        f"(joined into one Trajectories, padded to the longest chunk: {padded / 2**20:.0f} MB)"
    )
    if a.in_memory:
        held = measure(n, b, n, None, strategies)
        print(
            f"all recorded, in memory run: peak RSS {held['peak_mb']:7.0f} MB "
            f"({held['wall_s']:.1f} s; Results.trajectories {held['held_bytes'] / 2**20:.0f} MB)"
        )


if __name__ == "__main__":
    main()
