"""Throughput on this machine: the full game beside two baselines (``python3 benchmarks/run.py``).

Rows, each the median of a few timed runs of the same batch:

- the full stack (``seed-montecarlo`` as configured: fan sensing both ways, search, Voronoi
  defence with roles, velocity-obstacle evasion, segment capture, the detection log),
  through ``simulate`` (the fused kernel, ``kernels.rollout``);
- the same full stack through the Python step loop (``simulate(..., fuse=False)``), the
  architecture's readable path, with the same numbers;
- the simple baseline through the same loop (``pure-pursuit`` defenders, ``direct``
  attacker);
- the *limit proxy*: bare kinematics with pure pursuit, the whole rollout fused in one
  Numba kernel (no sensing, no strategies, no Python per step): what this machine does
  when nothing but the kinematics is computed. Every row's ``ratio`` is its agent-steps/s
  over the proxy's, measured in the same call;
- VMAS ``simple_tag`` (4 pursuers, 1 evader) on the CPU at the same batch, when ``vmas`` is
  installed, for reference.

An agent-step is one agent advanced by one time step (finished episodes do not count).
"""

from __future__ import annotations

import importlib.util
import json
import os
import statistics
import subprocess
import sys
import time
import warnings
from dataclasses import dataclass

import numba
import numpy as np
from limit_proxy_kernel import pursuit_rollout

from uavintercept.config.loading import load_scenario
from uavintercept.config.params import GameParams
from uavintercept.game.initial import initial_state
from uavintercept.game.simulate import simulate

RATIO_TARGET = 0.3  # the full stack's agent-steps/s over the limit proxy's (issue 24's target)
THROUGHPUT_TARGET = 1e7  # agent-steps/s of the full stack at B = 660


@dataclass(frozen=True)
class BenchRow:
    """One measured configuration.

    Attributes:
        name: what ran.
        agent_steps_per_s: agent-steps per second (median run).
        episodes_per_s: episodes per second (median run).
        wall_s: median wall time of one run, s.
        ratio: agent-steps/s over the limit proxy's, measured in the same call.
        note: batch, repeats and threading layer (the same for every row of one call).
    """

    name: str
    agent_steps_per_s: float
    episodes_per_s: float
    wall_s: float
    ratio: float
    note: str = ""


def _proxy_args(scenario_name: str, episodes: int) -> tuple:
    scenario = load_scenario(scenario_name)
    params = GameParams.from_scenario(scenario)
    state, _ = initial_state(scenario, params, np.arange(episodes), episodes, scenario.seed)
    d, a = state.defenders, state.attackers
    return (
        np.array(d.pos), np.array(d.heading), np.array(a.pos), np.array(a.heading),
        params.defenders.speed, params.defenders.turn_step,
        params.attackers.speed, params.attackers.turn_step,
        params.dt, params.steps, params.region, params.center, params.radius,
        params.capture_radius,
    )  # fmt: skip


def measure_proxy(
    scenario_name: str = "seed-montecarlo", episodes: int = 660, repeats: int = 5
) -> dict:
    """Median wall time, agent-steps and agent-steps/s of the fused pure-pursuit rollout."""
    args = _proxy_args(scenario_name, episodes)
    n_agents = args[0].shape[1] + args[2].shape[1]
    pursuit_rollout(*[a[:1].copy() if k < 4 else a for k, a in enumerate(args)])  # compile
    walls, agent_steps = [], 0
    for _ in range(repeats):
        fresh = [a.copy() if k < 4 else a for k, a in enumerate(args)]
        t0 = time.perf_counter()
        played = pursuit_rollout(*fresh)
        walls.append(time.perf_counter() - t0)
        agent_steps = int(played.sum()) * n_agents
    wall = statistics.median(walls)
    return {"wall_s": wall, "agent_steps": agent_steps, "agent_steps_per_s": agent_steps / wall}


def measure_simulate(
    scenario_name: str = "seed-montecarlo",
    episodes: int = 660,
    repeats: int = 5,
    attacker: str | None = None,
    defenders: str | None = None,
    fuse: bool = True,
) -> dict:
    """Median wall time, agent-steps and agent-steps/s of ``simulate`` (one batch)."""
    scenario = load_scenario(scenario_name)
    kwargs = dict(attacker=attacker, defenders=defenders, record=0, batch_size=episodes, fuse=fuse)
    simulate(scenario, episodes=2, **kwargs)  # compile or load the cache
    walls, agent_steps = [], 0
    for _ in range(repeats):
        res = simulate(scenario, episodes=episodes, **kwargs)
        walls.append(res.wall_s)
        agent_steps = res.agent_steps
    wall = statistics.median(walls)
    return {"wall_s": wall, "agent_steps": agent_steps, "agent_steps_per_s": agent_steps / wall}


VMAS_SCRIPT = """
import json, sys, time, statistics
import torch, vmas
B, steps, repeats = (int(x) for x in sys.argv[1:4])
torch.set_num_threads(int(sys.argv[4]))
env = vmas.make_env(scenario="simple_tag", num_envs=B, device="cpu", continuous_actions=True,
                    seed=0, num_adversaries=4, num_good_agents=1)
env.reset()
n = len(env.agents)
walls = []
with torch.no_grad():
    env.step(env.get_random_actions())
    for _ in range(repeats):
        acts = [env.get_random_actions() for _ in range(steps)]
        t0 = time.perf_counter()
        for a in acts:
            env.step(a)
        walls.append(time.perf_counter() - t0)
wall = statistics.median(walls)
print(json.dumps({"wall_s": wall, "agent_steps": steps * B * n,
                  "agent_steps_per_s": steps * B * n / wall, "vmas": vmas.__version__}))
"""


def measure_vmas(
    episodes: int = 660, steps: int = 100, repeats: int = 3, python: str | None = None
) -> dict | None:
    """VMAS ``simple_tag`` (4 pursuers, 1 evader) on the CPU, random actions, in a process of
    ``python`` (a Python with ``vmas``: another environment's, or by default this one's when
    ``vmas`` is importable here; else None).

    Raises:
        RuntimeError: the measuring process failed (its last line of error).
    """
    if python is None:
        if importlib.util.find_spec("vmas") is None:
            return None
        python = sys.executable
    threads = str(os.cpu_count() or 1)
    out = subprocess.run(
        [python, "-c", VMAS_SCRIPT, str(episodes), str(steps), str(repeats), threads],
        capture_output=True,
        text=True,
        check=False,
    )
    if out.returncode != 0:
        raise RuntimeError(out.stderr.strip().splitlines()[-1] if out.stderr else "failed")
    return json.loads(out.stdout.strip().splitlines()[-1])


def run_bench(
    quick: bool = False,
    *,
    episodes: int = 660,
    repeats: int | None = None,
    scenario: str = "seed-montecarlo",
    include_vmas: bool = True,
) -> list[BenchRow]:
    """Measure the rows of the module docstring; ratios are to the proxy of the same call.

    Args:
        quick: one timed run per row instead of five (a rougher figure, a few seconds).
        episodes: the batch B (the study's 660 by default).
        repeats: timed runs per row (overrides ``quick``); the median is reported.
        scenario: preset name or TOML file of the full stack.
        include_vmas: add the VMAS row when ``vmas`` is importable.
    """
    n = repeats if repeats is not None else (1 if quick else 9)
    proxy = measure_proxy(scenario, episodes, n)
    full = measure_simulate(scenario, episodes, n)
    loop = measure_simulate(scenario, episodes, n, fuse=False)
    base = measure_simulate(scenario, episodes, n, attacker="direct", defenders="pure-pursuit")
    layer = (
        f"{numba.get_num_threads()} threads: Python threads for the fused driver, Numba's "
        f"{numba.threading_layer()} layer for the limit proxy's parallel loop"
    )
    note = f"B = {episodes}, median of {n}, {layer}"

    def row(name: str, m: dict) -> BenchRow:
        return BenchRow(
            name=name,
            agent_steps_per_s=m["agent_steps_per_s"],
            episodes_per_s=episodes / m["wall_s"],
            wall_s=m["wall_s"],
            ratio=m["agent_steps_per_s"] / proxy["agent_steps_per_s"],
            note=note,
        )

    rows = [
        row(f"full stack ({scenario})", full),
        row("full stack, Python step loop", loop),
        row("baseline: pure-pursuit + direct, Python loop", base),
        row("limit proxy: fused pure-pursuit kinematics", proxy),
    ]
    if include_vmas:
        try:
            vm = measure_vmas(episodes, steps=20 if quick else 100, repeats=n)
        except Exception as err:  # a reference only: an incompatible vmas must not stop us
            warnings.warn(f"VMAS simple_tag could not be measured: {err}", stacklevel=2)
            vm = None
        if vm is not None:
            rows.append(row("VMAS simple_tag 4v1, CPU, random actions (ref.)", vm))
    return rows


def format_table(rows: list[BenchRow]) -> str:
    """The rows as a plain-text table, with the targets of the full stack underneath."""
    head = f"{'configuration':46s} {'agent-steps/s':>14s} {'episodes/s':>11s} {'wall s':>8s}"
    head += f" {'x proxy':>8s}"
    lines = [head, "-" * len(head)]
    for r in rows:
        lines.append(
            f"{r.name:46s} {r.agent_steps_per_s:14.3e} {r.episodes_per_s:11.1f} "
            f"{r.wall_s:8.3f} {r.ratio:8.3f}"
        )
    full = rows[0]
    lines.append(
        f"full stack / limit proxy = {full.ratio:.3f} (target >= {RATIO_TARGET}: "
        f"{met(full.ratio >= RATIO_TARGET)}); full stack {full.agent_steps_per_s:.3e} "
        f"agent-steps/s (target >= {THROUGHPUT_TARGET:.0e}: "
        f"{met(full.agent_steps_per_s >= THROUGHPUT_TARGET)})"
    )
    lines.append(f"({full.note})")
    return "\n".join(lines)


def met(ok: bool) -> str:
    """How a target reads in the tables: "met" or "NOT met"."""
    return "met" if ok else "NOT met"
