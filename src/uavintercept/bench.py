"""Throughput on this machine: the full game beside two baselines (``uavintercept bench``).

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

import math
import statistics
import time
import warnings
from dataclasses import dataclass

import numba
import numpy as np
from numba import njit, prange

from uavintercept.api import simulate
from uavintercept.initial import initial_state
from uavintercept.kernels.capture import first_contact
from uavintercept.kernels.motion import turn_toward
from uavintercept.kernels.polygon import project_into
from uavintercept.params import GameParams
from uavintercept.scenario import load_scenario

RATIO_TARGET = 0.2  # the full stack's agent-steps/s over the limit proxy's (the target)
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
        note: batch, repeats and anything else worth knowing.
    """

    name: str
    agent_steps_per_s: float
    episodes_per_s: float
    wall_s: float
    ratio: float
    note: str = ""


@njit(cache=True, parallel=True)
def pursuit_rollout(
    def_pos: np.ndarray,
    def_heading: np.ndarray,
    att_pos: np.ndarray,
    att_heading: np.ndarray,
    def_speed: np.ndarray,
    def_turn: np.ndarray,
    att_speed: np.ndarray,
    att_turn: np.ndarray,
    dt: float,
    steps: int,
    region: np.ndarray,
    center: np.ndarray,
    area_radius: float,
    capture_radius: float,
) -> np.ndarray:
    """The limit proxy: every episode played to its end in one fused loop.

    Defenders fly at the nearest active attacker, attackers at O, with the game's turn limit,
    region clamp and segment capture / breach tests; an episode ends when every attacker is
    captured, on a breach, or after ``steps``. Positions and headings are updated in place.

    Returns:
        (B,) steps played per episode.
    """
    B, N = def_heading.shape
    M = att_heading.shape[1]
    played = np.zeros(B, np.int64)
    for b in prange(B):
        active = np.ones(M, np.bool_)
        old_d = np.empty((N, 2))
        old_a = np.empty((M, 2))
        for step in range(steps):
            for i in range(N):  # pure pursuit of the nearest active attacker
                best, target = np.inf, -1
                for j in range(M):
                    if active[j]:
                        gx = att_pos[b, j, 0] - def_pos[b, i, 0]
                        gy = att_pos[b, j, 1] - def_pos[b, i, 1]
                        d = math.hypot(gx, gy)
                        if d < best:
                            best, target = d, j
                want = def_heading[b, i]
                if target >= 0:
                    want = math.atan2(
                        att_pos[b, target, 1] - def_pos[b, i, 1],
                        att_pos[b, target, 0] - def_pos[b, i, 0],
                    )
                th = turn_toward(def_heading[b, i], want, def_turn[i])
                old_d[i, 0], old_d[i, 1] = def_pos[b, i, 0], def_pos[b, i, 1]
                x = def_pos[b, i, 0] + def_speed[i] * dt * math.cos(th)
                y = def_pos[b, i, 1] + def_speed[i] * dt * math.sin(th)
                def_pos[b, i, 0], def_pos[b, i, 1] = project_into(x, y, region)
                def_heading[b, i] = th
            for j in range(M):  # straight at O
                old_a[j, 0], old_a[j, 1] = att_pos[b, j, 0], att_pos[b, j, 1]
                if not active[j]:
                    continue
                want = math.atan2(center[1] - att_pos[b, j, 1], center[0] - att_pos[b, j, 0])
                th = turn_toward(att_heading[b, j], want, att_turn[j])
                x = att_pos[b, j, 0] + att_speed[j] * dt * math.cos(th)
                y = att_pos[b, j, 1] + att_speed[j] * dt * math.sin(th)
                att_pos[b, j, 0], att_pos[b, j, 1] = project_into(x, y, region)
                att_heading[b, j] = th
            breached = False
            left = 0
            for j in range(M):  # events on the segment of the step
                if not active[j]:
                    continue
                dax = att_pos[b, j, 0] - old_a[j, 0]
                day = att_pos[b, j, 1] - old_a[j, 1]
                for i in range(N):
                    s = first_contact(
                        old_d[i, 0] - old_a[j, 0],
                        old_d[i, 1] - old_a[j, 1],
                        def_pos[b, i, 0] - old_d[i, 0] - dax,
                        def_pos[b, i, 1] - old_d[i, 1] - day,
                        capture_radius,
                    )
                    if s < math.inf:
                        active[j] = False
                if active[j]:
                    s = first_contact(
                        old_a[j, 0] - center[0], old_a[j, 1] - center[1], dax, day, area_radius
                    )
                    breached = breached or s < math.inf
                    left += 1
            played[b] = step + 1
            if breached or left == 0:
                break
    return played


def _proxy_args(scenario_name: str, episodes: int) -> tuple:
    params = GameParams.from_scenario(load_scenario(scenario_name))
    state, _ = initial_state(params, np.arange(episodes), episodes, params.scenario.seed)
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


def measure_vmas(episodes: int = 660, steps: int = 100, repeats: int = 3) -> dict | None:
    """VMAS ``simple_tag`` (4 pursuers, 1 evader) on the CPU, random actions; None if absent."""
    try:
        import torch
        import vmas
    except ImportError:
        return None
    env = vmas.make_env(
        scenario="simple_tag",
        num_envs=episodes,
        device="cpu",
        continuous_actions=True,
        seed=0,
        num_adversaries=4,
        num_good_agents=1,
    )
    env.reset()
    n_agents = len(env.agents)
    with torch.no_grad():
        env.step(env.get_random_actions())
        walls = []
        for _ in range(repeats):
            actions = [env.get_random_actions() for _ in range(steps)]
            t0 = time.perf_counter()
            for act in actions:
                env.step(act)
            walls.append(time.perf_counter() - t0)
    wall = statistics.median(walls)
    agent_steps = steps * episodes * n_agents
    return {"wall_s": wall, "agent_steps": agent_steps, "agent_steps_per_s": agent_steps / wall}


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
    n = repeats if repeats is not None else (1 if quick else 5)
    proxy = measure_proxy(scenario, episodes, n)
    full = measure_simulate(scenario, episodes, n)
    loop = measure_simulate(scenario, episodes, n, fuse=False)
    base = measure_simulate(scenario, episodes, n, attacker="direct", defenders="pure-pursuit")
    layer = f"{numba.threading_layer()} x {numba.get_num_threads()} threads"
    note = f"B = {episodes}, median of {n}, {layer}"

    def row(name: str, m: dict, extra: str = "") -> BenchRow:
        return BenchRow(
            name=name,
            agent_steps_per_s=m["agent_steps_per_s"],
            episodes_per_s=episodes / m["wall_s"],
            wall_s=m["wall_s"],
            ratio=m["agent_steps_per_s"] / proxy["agent_steps_per_s"],
            note=note + extra,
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
            rows.append(row("VMAS simple_tag 4 v 1, CPU (reference)", vm, ", random actions"))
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
        f"{_met(full.ratio >= RATIO_TARGET)}); full stack {full.agent_steps_per_s:.3e} "
        f"agent-steps/s (target >= {THROUGHPUT_TARGET:.0e}: "
        f"{_met(full.agent_steps_per_s >= THROUGHPUT_TARGET)})"
    )
    lines.append(f"({full.note})")
    return "\n".join(lines)


def _met(ok: bool) -> str:
    return "met" if ok else "NOT met"
