"""Speed of the learning environments, beside baselines measured in the same run.

Usage:
    python3 benchmarks/envs.py [--batch 1024] [--steps 300] [--repeats 3]
                               [--vmas-python PATH]

Rows (``docs/environments.md`` quotes a run):

- ``InterceptVectorEnv`` with B sub-environments and random actions (the learner plays the
  4 defenders of ``seed-montecarlo``, ``vo-evasion`` the attacker; autoreset on): agent-steps
  per second, an agent-step being one agent (learner's or scripted) of a running episode
  advanced by one time step, as ``benchmarks/throughput.py`` counts them;
- the limit proxy (``throughput.measure_proxy``: bare pure-pursuit kinematics fused in one
  kernel) at the same B, and the vector environment's ratio to it;
- ``simulate`` of the full stack (fused, both teams scripted) at the same B, for reference;
- VMAS ``simple_tag`` (4 pursuers, 1 evader, CPU, random actions) at the same B, run by
  another Python given with ``--vmas-python`` (a separate virtual environment with ``vmas``
  installed: VMAS is GPL-3.0 and never a dependency of this package); else not measured;
- ``InterceptEnv.step`` on one episode: the ``voronoi-defense`` headings played through the
  environment (``reference`` + ``action="heading"``: the same episode as ``simulate``'s,
  bit for bit), beside ``simulate`` of that episode (fused, and the Python step loop); the
  overhead per step is the environment's time per step less the fused ``simulate``'s. Also
  random actions, the environment's ordinary use.

Each figure is the median of ``--repeats`` timed runs, after a warm-up run.
"""

from __future__ import annotations

import argparse
import os
import statistics
import sys
import time
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parent))

from throughput import measure_proxy, measure_vmas  # noqa: E402

from uavintercept.config.loading import load_scenario  # noqa: E402
from uavintercept.game.simulate import simulate  # noqa: E402

TARGET = 1e6  # agent-steps/s of the vector environment at B = 1024 (issue 15)
SCENARIO = "seed-montecarlo"
WARMUP_STEPS = 600  # random defenders let the attacker breach after some 400 steps


def measure_vector(
    batch: int, steps: int, repeats: int, seed: int = 0, warmup: int = WARMUP_STEPS
) -> dict:
    """Agent-steps/s of ``InterceptVectorEnv`` with random actions (median of repeats),
    after ``warmup`` steps (past the first episodes' ends: a mix of episode ages, with
    endings and autoresets at most steps, as in training)."""
    from uavintercept.envs import InterceptVectorEnv

    env = InterceptVectorEnv(batch, SCENARIO)
    agents = env.setup.count("defenders") + env.setup.count("attackers")
    rng = np.random.default_rng(seed)
    env.reset(seed=seed)
    for _ in range(warmup):
        env.step(rng.uniform(-1, 1, (batch, env.setup.count("defenders"))).astype(np.float32))
    walls, counts = [], []
    for _ in range(repeats):
        acts = rng.uniform(-1, 1, (steps, batch, env.setup.count("defenders")))
        acts = acts.astype(np.float32)
        running = 0
        t0 = time.perf_counter()
        for a in acts:
            running += int((~env.stepper.state.done).sum())
            env.step(a)
        walls.append(time.perf_counter() - t0)
        counts.append(running * agents)
    k = int(np.argsort(walls)[len(walls) // 2])
    return {
        "wall_s": walls[k],
        "agent_steps": counts[k],
        "agent_steps_per_s": counts[k] / walls[k],
        "steps_per_s": steps / walls[k],
    }


def measure_simulate(batch: int, repeats: int) -> dict:
    """Agent-steps/s of ``simulate`` (fused, both teams scripted) at B episodes."""
    s = load_scenario(SCENARIO)
    simulate(s, episodes=2, record=0)
    walls, steps = [], 0
    for _ in range(repeats):
        r = simulate(s, episodes=batch, record=0, batch_size=batch)
        walls.append(r.wall_s)
        steps = r.agent_steps
    wall = statistics.median(walls)
    return {"wall_s": wall, "agent_steps": steps, "agent_steps_per_s": steps / wall}


def episode_steps(repeats: int, seed: int = 2023) -> dict:
    """``InterceptEnv.step`` on one episode beside ``simulate`` of the same episode.

    Returns:
        steps (the episode's), and seconds per step of: the environment playing the
        reference's headings, the environment with random actions, ``simulate`` fused and
        ``simulate`` through the Python step loop.
    """
    from uavintercept.envs import InterceptEnv

    s = load_scenario(SCENARIO)
    ref = InterceptEnv(s, reference="voronoi-defense", action="heading")
    rand = InterceptEnv(s)
    rand.action_space.seed(seed)

    def play(env, scripted: bool) -> tuple[float, int]:
        obs, info = env.reset(seed=seed)
        n, t0 = 0, time.perf_counter()
        while True:
            a = info["reference_heading"] if scripted else env.action_space.sample()
            obs, r, term, trunc, info = env.step(a)
            n += 1
            if term or trunc:
                return time.perf_counter() - t0, n

    def sim(fuse: bool) -> tuple[float, int]:
        t0 = time.perf_counter()
        r = simulate(s, episodes=1, seed=seed, record=0, fuse=fuse)
        wall = time.perf_counter() - t0
        return wall, int(round(r.episodes["end_time_s"].iloc[0] / s.dt_s))

    out = {}
    for name, fn in (
        ("env_reference", lambda: play(ref, True)),
        ("env_random", lambda: play(rand, False)),
        ("simulate_fused", lambda: sim(True)),
        ("simulate_loop", lambda: sim(False)),
    ):
        fn()  # warm-up (compiles or loads the cache)
        runs = [fn() for _ in range(repeats)]
        wall, n = sorted(runs)[len(runs) // 2]
        out[name] = {"steps": n, "s_per_step": wall / n}
    return out


def report(args) -> list[str]:
    """Measure and format every row."""
    B, lines = args.batch, []
    vec = measure_vector(B, args.steps, args.repeats)
    proxy = measure_proxy(SCENARIO, B, args.repeats)
    full = measure_simulate(B, args.repeats)
    lines.append(f"B = {B}, {args.steps} steps per run, median of {args.repeats} runs, "
                 f"{os.cpu_count()} cores, load average {os.getloadavg()[0]:.2f}")  # fmt: skip
    rows = [
        ("InterceptVectorEnv, random actions", vec),
        ("limit proxy: fused pure-pursuit kinematics", proxy),
        ("simulate, full stack fused (both scripted)", full),
    ]
    if args.vmas_python:
        try:
            rows.append(("VMAS simple_tag 4v1, CPU (separate env)", measure_vmas(
                B, args.steps, args.repeats, python=args.vmas_python)))  # fmt: skip
        except (RuntimeError, OSError, ValueError) as err:
            lines.append(f"VMAS simple_tag: not measured ({err})")
    else:
        lines.append("VMAS simple_tag: not measured (no --vmas-python: a Python with vmas "
                     "installed, in an environment of its own)")  # fmt: skip
    lines.append(f"{'':46s} {'agent-steps/s':>14s} {'ratio to proxy':>15s}")
    for name, m in rows:
        ratio = m["agent_steps_per_s"] / proxy["agent_steps_per_s"]
        lines.append(f"{name:46s} {m['agent_steps_per_s']:14.3e} {ratio:15.3f}")
    ok = "met" if vec["agent_steps_per_s"] >= TARGET else "NOT met"
    lines.append(f"target: InterceptVectorEnv >= {TARGET:.0e} agent-steps/s at B = 1024: {ok}"
                 f" ({vec['steps_per_s']:.0f} vector steps/s)")  # fmt: skip
    ep = episode_steps(args.repeats)
    fused = ep["simulate_fused"]["s_per_step"]
    lines.append(f"one episode ({SCENARIO}, seed 2023, {ep['env_reference']['steps']} steps):")
    for name, label in (
        ("env_reference", "InterceptEnv.step, voronoi-defense headings"),
        ("env_random", "InterceptEnv.step, random actions"),
        ("simulate_fused", "simulate, fused"),
        ("simulate_loop", "simulate, Python step loop"),
    ):
        m = ep[name]
        extra = ""
        if name.startswith("env"):
            extra = f"  overhead {(m['s_per_step'] - fused) * 1e6:7.1f} us/step over fused"
        rate, us = 1 / m["s_per_step"], m["s_per_step"] * 1e6
        lines.append(
            f"  {label:44s} {rate:9.0f} steps/s {us:8.1f} us/step ({m['steps']} steps){extra}"
        )
    return lines


def main(argv: list[str] | None = None) -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--batch", type=int, default=1024)
    ap.add_argument("--steps", type=int, default=300)
    ap.add_argument("--repeats", type=int, default=3)
    ap.add_argument("--vmas-python", default=None, help="a Python with vmas installed")
    args = ap.parse_args(argv)
    for line in report(args):
        print(line)


if __name__ == "__main__":
    main()
