"""Where the fused kernel spends its time: CPU cycles per stage of the step.

Usage:
    python benchmarks/profile_fused.py [--scenario seed-montecarlo] [--episodes 660]

Python profilers see one call into ``kernels.rollout.play_batch``; this script copies that
kernel's source into a temporary module with a cycle counter (LLVM ``readcyclecounter``)
read at each numbered stage comment of the step, plays the batch serially
(``NUMBA_NUM_THREADS=1`` is set here) and prints each stage's share and cycles per
episode-step. The stages are the loop's: sensing, the defenders' search or cells, their
roles, the merge of headings, the attacker's decision, the moves and the events. The
counters cost a little themselves; compare shares, not absolute times, between runs.
"""

from __future__ import annotations

import argparse
import importlib.util
import os
import re
import sys
import tempfile
import time
from pathlib import Path

os.environ["NUMBA_NUM_THREADS"] = "1"

import numpy as np  # noqa: E402

import uavintercept.game.fused as fused  # noqa: E402
from uavintercept.config.scenario import load_scenario  # noqa: E402
from uavintercept.game.simulate import simulate  # noqa: E402
from uavintercept.kernels import rollout  # noqa: E402

STAGES = ("sense", "defenders: search or cells", "defenders: roles", "defenders: merge")
STAGES += ("attacker: VO decision", "move", "events")
COUNTER = """
from llvmlite import ir as _ir
from numba.core import cgutils as _cg
from numba.core import types as _types
from numba.extending import intrinsic as _intrinsic


@_intrinsic
def _cycles(typingctx):
    def codegen(context, builder, signature, args):
        fnty = _ir.FunctionType(_ir.IntType(64), [])
        fn = _cg.get_or_insert_function(builder.module, fnty, "llvm.readcyclecounter")
        return builder.call(fn, [])

    return _types.int64(), codegen
"""


def instrumented_source() -> str:
    """``kernels/rollout.py`` with a counter after each stage, summed into ``cyc`` (B, 7)."""
    src = Path(rollout.__file__).read_text().replace("cache=True, ", "")
    head = r"def play_batch\(\n(.*?)scratch,\n\):"
    src, n = re.subn(head, lambda m: m.group(0)[:-3] + " cyc,\n):", src, count=1, flags=re.S)
    assert n == 1
    marks = {"defense_episode(": 1, "combine_episode(": 2}  # within stage 2
    out = []
    for line in src.split("\n"):
        stage = re.match(r"^            # (\d)\. ", line)
        slot = None
        if stage:
            slot = {1: -1, 2: 0, 3: 3, 4: 4, 5: 5}[int(stage.group(1))]
        elif line.strip() in marks:
            slot = marks[line.strip()]
        elif line.strip() == "played[b] += 1":
            slot = 6
        if slot is not None:
            out.append("            _t1 = _cycles()")
            if slot >= 0:
                out.append(f"            cyc[b, {slot}] += _t1 - _t0")
            out.append("            _t0 = _t1")
        out.append(line)
    return "\n".join(out).replace(
        "from numba import njit\n", "from numba import njit\n" + COUNTER, 1
    )


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--scenario", default="seed-montecarlo")
    ap.add_argument("--episodes", type=int, default=660)
    args = ap.parse_args()
    with tempfile.TemporaryDirectory() as tmp:
        path = Path(tmp) / "rollout_profiled.py"
        path.write_text(instrumented_source())
        spec = importlib.util.spec_from_file_location("rollout_profiled", path)
        module = importlib.util.module_from_spec(spec)
        sys.modules["rollout_profiled"] = module
        spec.loader.exec_module(module)
        total = np.zeros(len(STAGES), np.int64)

        def counted(*groups):
            cyc = np.zeros((groups[4].shape[0], len(STAGES)), np.int64)  # (played is (B,))
            module.play_batch(*groups, cyc)
            total[:] += cyc.sum(axis=0)

        fused.play_batch = counted
        scenario = load_scenario(args.scenario)
        simulate(scenario, episodes=2, record=0)  # compile
        total[:] = 0
        t0 = time.process_time()
        res = simulate(scenario, episodes=args.episodes, record=0, batch_size=args.episodes)
        cpu = time.process_time() - t0
    episode_steps = res.agent_steps // (scenario.defenders.count + scenario.attackers.count)
    print(f"{args.scenario}, {args.episodes} episodes, serial: {cpu:.3f} s CPU, "
          f"{episode_steps} episode-steps, {cpu / episode_steps * 1e9:.0f} ns each")  # fmt: skip
    for name, cycles in zip(STAGES, total, strict=True):
        print(f"  {name:28s} {cycles / total.sum():6.1%}  {cycles / episode_steps:7.0f} cycles")


if __name__ == "__main__":
    main()
