"""Where the fused driver spends its time: CPU cycles per stage of the step.

Usage:
    python benchmarks/profile_fused.py [--scenario seed-montecarlo] [--episodes 660]

Python profilers see one call into the composed ``run_steps``; this script composes the
driver of the scenario's strategies from ``game/fused_template.py`` with a cycle counter
(LLVM ``readcyclecounter``) read after each stage of the step, plays the batch serially
(``NUMBA_NUM_THREADS=1`` is set here) and prints each stage's share and cycles per
episode-step. The stages are the step's (``game.step``): sensing, the defenders' kernel,
the attackers' kernel, and the moves with the events. The counters cost a little themselves;
compare shares, not absolute times, between runs.
"""

from __future__ import annotations

import argparse
import os
import sys
import tempfile
import time
from pathlib import Path

os.environ["NUMBA_NUM_THREADS"] = "1"

import numpy as np  # noqa: E402

from uavintercept.compile import compose  # noqa: E402
from uavintercept.config.loading import load_scenario  # noqa: E402
from uavintercept.config.params import GameParams  # noqa: E402
from uavintercept.game import fused  # noqa: E402
from uavintercept.game.simulate import simulate, with_strategies  # noqa: E402

STAGES = ("sense", "defenders' kernel", "attackers' kernel", "moves and events")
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


def instrumented_template(directory: Path) -> Path:
    """``game/fused_template.py`` with a counter after each stage, summed into ``cyc``
    (B, 4), written into ``directory``."""
    src = fused.TEMPLATE.read_text()
    src = src.replace("d_side, a_side):", "d_side, a_side, cyc):", 1)
    src = src.replace("from uavintercept.compile.jit import njit\n",
                      "from uavintercept.compile.jit import njit\n" + COUNTER, 1)  # fmt: skip
    after = {
        "before_decisions(b, world)": 0,
        "decide_defenders(b, game": 1,
        "decide_attackers(b, game": 2,
        "after_decisions(b, world": 3,
    }
    out = []
    for line in src.split("\n"):
        if line.strip().startswith("before_decisions(b, world)"):
            out.append("            _t0 = _cycles()")
        out.append(line)
        for start, slot in after.items():
            if line.strip().startswith(start):
                out += [
                    "            _t1 = _cycles()",
                    f"            cyc[b, {slot}] += _t1 - _t0",
                    "            _t0 = _t1",
                ]
    path = directory / "profiled_template.py"
    path.write_text("\n".join(out))
    return path


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--scenario", default="seed-montecarlo")
    ap.add_argument("--episodes", type=int, default=660)
    args = ap.parse_args()
    scenario = load_scenario(args.scenario)
    game = GameParams.from_scenario(scenario)
    _, d, a = with_strategies(scenario)
    pair = fused.kernels(d, a, game)
    with tempfile.TemporaryDirectory() as tmp:
        slots = {"decide_defenders": pair[0].decide, "decide_attackers": pair[1].decide}
        module = compose.compose(instrumented_template(Path(tmp)), slots)
    total = np.zeros(len(STAGES), np.int64)

    def counted(*groups):
        cyc = np.zeros((groups[4].shape[0], len(STAGES)), np.int64)  # (steps_played is (B,))
        module.run_steps(*groups, cyc)
        total[:] += cyc.sum(axis=0)

    counted.signatures = ["(compiled on its first call)"]  # (run_driver compiles no other)
    fused.fused_driver = lambda *kernels: counted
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
    sys.exit(main())
