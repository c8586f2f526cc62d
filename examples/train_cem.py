"""Train the defenders with the cross-entropy method, then compare them with pure pursuit.

A small NumPy policy (one linear layer shared by the four defenders, on each defender's
egocentric observation and the same features gated by "the team holds the attacker") picks
each defender's turn in [-1, 1]. The cross-entropy method (CEM) samples candidate weight
vectors from a Gaussian, plays each on episodes of ``InterceptVectorEnv`` (all candidates
at once: one row per candidate and episode), and refits the Gaussian to the best ones.

The setting is ``seed-montecarlo`` with one change (``--setting``, default ``fast-attacker``):

- ``fast-attacker``: the attacker flies at 0.36 km/s, 18% faster than the defenders. On the
  literal preset pure pursuit captures nearly every attacker (330 of 330 episodes of seed
  2023, 329 of 330 of seed 777): beating it there would be no test. Here it catches few and
  the rest breach the protected area.
- ``short-time``: the time limit is 700 s instead of 3000 s: capture in time, not at last.

Usage (it needs the rl extra, ``pip install ".[rl]"`` from the checkout):
    python3 examples/train_cem.py [--setting fast-attacker] [--generations 40]
        [--population 48] [--episodes 20] [--eval-episodes 330] [--seed 0] [--save FILE]

``--save FILE`` writes the trained policy as a policy file (``strategies.learned.policy``),
which plays as a strategy anywhere a strategy name goes: ``--defenders learned:FILE``.

It prints the learning curve (per generation: the mean and best fitness, the elite's
capture rate, the wall time) and the final comparison on fresh episodes (the learned
policy, ``pure-pursuit`` and ``voronoi-defense`` on the same 330 episodes of a seed not
used in training), with 95% Wilson intervals.
"""

from __future__ import annotations

import argparse
import math
import time
import warnings

import numpy as np

from uavintercept import load_scenario, simulate
from uavintercept.envs import InterceptVectorEnv
from uavintercept.strategies.learned import Policy, save_policy
from uavintercept.strategies.learned.policy import gated_features, linear_tanh
from uavintercept.version import __version__

SETTINGS = {
    "fast-attacker": {"attackers.speed_km_s": 0.36},
    "short-time": {"t_max_s": 700.0},
}
EVAL_SEED = 777  # fresh episodes: training draws its runs from --seed's generator


def features(obs: np.ndarray, held_col: int) -> np.ndarray:
    """(B, N, 2F + 1) policy inputs: the observation, the observation gated by the
    "attacker held" flag (so that searching and pursuing get their own weights), a bias
    (``gated_features``: the inputs a saved policy computes when it plays)."""
    return gated_features(obs, held_col)


def act(weights: np.ndarray, x: np.ndarray) -> np.ndarray:
    """Turns (B, N) in [-1, 1]: tanh of the linear layer; ``weights`` (B, D) per row."""
    return linear_tanh(x, weights)


def play(
    env: InterceptVectorEnv,
    weights: np.ndarray,
    seed: int,
    held_col: int,
    max_steps: int | None = None,
) -> dict:
    """Each row's first episode under its own weights (rows B, weights (B, D)), for at
    most ``max_steps`` steps (None: to the end; a row still running then counts as
    neither captured nor breached).

    Returns:
        ``captured`` and ``breached`` (B,) bool, ``end_s`` (B,) and ``closest_km`` (B,):
        the closest any defender came to the attacker (true positions: a training signal).
    """
    B = env.num_envs
    obs, _ = env.reset(seed=seed)
    first = np.zeros(B, bool)
    captured, breached = np.zeros(B, bool), np.zeros(B, bool)
    end = np.zeros(B)
    closest = np.full(B, np.inf)
    steps = 0
    while not first.all() and (max_steps is None or steps < max_steps):
        steps += 1
        state = env.stepper.state
        gap = np.linalg.norm(state.defenders.pos - state.attackers.pos[:, :1], axis=-1)
        closest = np.where(first, closest, np.minimum(closest, gap.min(axis=1)))
        obs, _, term, trunc, info = env.step(act(weights, features(obs, held_col)))
        done = (term | trunc) & ~first
        if done.any():
            rows = info["episodes_row"]
            captured[done] = rows["outcome"][done] == "captured"
            breached[done] = rows["outcome"][done] == "breached"
            end[done] = rows["end_time_s"][done]
            first |= done
    return {"captured": captured, "breached": breached, "end_s": end, "closest_km": closest}


def fitness(result: dict, t_max: float) -> np.ndarray:
    """Per row: 1 + an early-capture bonus for a capture, else a closeness term in
    [0, 0.5) (the closer a defender came, the more), minus 0.5 for a breach."""
    early = 0.5 * (1.0 - result["end_s"] / t_max)
    near = 0.5 * np.exp(-result["closest_km"] / 10.0)
    score = np.where(result["captured"], 1.0 + early, near)
    return score - 0.5 * result["breached"]


def wilson(k: int, n: int) -> tuple[float, float]:
    """95% Wilson interval of a rate k / n."""
    z, p = 1.96, k / n
    half = z * math.sqrt(p * (1 - p) / n + z * z / (4 * n * n))
    mid = p + z * z / (2 * n)
    return (mid - half) / (1 + z * z / n), (mid + half) / (1 + z * z / n)


def train(args) -> np.ndarray:
    """CEM over the shared linear policy; returns the final mean weights."""
    overrides = SETTINGS[args.setting]
    pop, eps = args.population, args.episodes
    env = InterceptVectorEnv(pop * eps, "seed-montecarlo", overrides=overrides)
    t_max = env.scenario.t_max_s
    held_col = env.single_observation_space.shape[1] - 8  # opponent 0's "held" flag
    dim = 2 * env.single_observation_space.shape[1] + 1
    rng = np.random.default_rng(args.seed)
    mean, std = np.zeros(dim), np.full(dim, args.init_std)
    n_elite = max(2, int(round(args.elite * pop)))
    print(f"CEM: {dim} weights, population {pop}, {eps} episodes each, elite {n_elite}")
    print(f"{'gen':>3} {'mean fit':>8} {'best fit':>8} {'elite capture':>13} {'wall s':>7}")
    started = time.perf_counter()
    for gen in range(args.generations):
        cand = mean + std * rng.standard_normal((pop, dim))
        cand[0] = mean  # keep the current mean in the race
        rows = np.tile(np.arange(pop), eps)  # row r -> candidate r % pop: every candidate's
        # episodes spread over the approach bearings (the run is stratified by row)
        result = play(env, cand[rows], int(rng.integers(2**31)), held_col, args.max_steps)
        score = np.bincount(rows, fitness(result, t_max), pop) / eps
        caught = np.bincount(rows, result["captured"], pop) / eps
        elite = np.argsort(score)[-n_elite:]
        mean = cand[elite].mean(axis=0)
        std = cand[elite].std(axis=0) + args.noise
        print(
            f"{gen:3d} {score.mean():8.3f} {score.max():8.3f} {caught[elite].mean():13.2f} "
            f"{time.perf_counter() - started:7.1f}"
        )
    return mean


def evaluate(args, weights: np.ndarray) -> None:
    """The learned policy, pure pursuit and the Voronoi defence on the same fresh episodes."""
    overrides = SETTINGS[args.setting]
    n = args.eval_episodes
    env = InterceptVectorEnv(n, "seed-montecarlo", overrides=overrides)
    held_col = env.single_observation_space.shape[1] - 8
    result = play(env, np.tile(weights, (n, 1)), EVAL_SEED, held_col)
    literal = load_scenario("seed-montecarlo")
    scenario = literal.replace(**overrides)
    ep = simulate(literal, episodes=n, seed=EVAL_SEED, defenders="pure-pursuit", record=0).episodes
    print(
        f"\npure pursuit on the literal seed-montecarlo (seed {EVAL_SEED}, {n} episodes): "
        f"{int((ep.outcome == 'captured').sum())} captured, so the comparison uses the setting"
    )
    rows = [("learned (CEM)", int(result["captured"].sum()), int(result["breached"].sum()))]
    for name in ("pure-pursuit", "voronoi-defense"):
        ep = simulate(scenario, episodes=n, seed=EVAL_SEED, defenders=name, record=0).episodes
        rows.append(
            (name, int((ep.outcome == "captured").sum()), int((ep.outcome == "breached").sum()))
        )
    print(f"fresh episodes: seed {EVAL_SEED}, {n} episodes, setting {args.setting} {overrides}")
    print(f"{'defenders':18s} {'captured':>9s} {'capture rate (95% CI)':>24s} {'breached':>9s}")
    for name, k, b in rows:
        lo, hi = wilson(k, n)
        print(f"{name:18s} {k:9d} {k / n:10.3f} ({lo:.3f}-{hi:.3f}) {b:9d}")
    learned, pursuit = rows[0][1], rows[1][1]
    verdict = "beats" if wilson(learned, n)[0] > wilson(pursuit, n)[1] else "does not clearly beat"
    print(f"the learned policy {verdict} pure pursuit ({learned} vs {pursuit} captures of {n})")


def draw_episode(args, weights: np.ndarray, path: str) -> None:
    """One fresh episode of the learned policy, drawn by ``render_mode="rgb_array"``."""
    import matplotlib.pyplot as plt

    from uavintercept.envs import InterceptEnv

    env = InterceptEnv(overrides=SETTINGS[args.setting], render_mode="rgb_array")
    held_col = env.observation_space.shape[1] - 8
    obs, _ = env.reset(seed=EVAL_SEED, options={"episode": 0, "total_episodes": 1})
    while True:
        turn = act(weights[None], features(obs[None], held_col))[0]
        obs, _, term, trunc, info = env.step(turn)
        if term or trunc:
            break
    plt.imsave(path, env.render())
    print(f"wrote {path}: episode 0 of seed {EVAL_SEED}, {info['outcome']} at "
          f"{info['episodes_row']['end_time_s']:.0f} s")  # fmt: skip


def save(args, weights: np.ndarray, argv: list[str] | None) -> None:
    """Write the policy file: the weights, the layout, the training scenario."""
    import sys

    overrides = SETTINGS[args.setting]
    scenario = load_scenario("seed-montecarlo").replace(**overrides)
    words = sys.argv[1:] if argv is None else argv
    policy = Policy(
        team="defenders",
        weights=weights,
        own_count=scenario.defenders.count,
        opponent_count=scenario.attackers.count,
        start_strategy=scenario.defenders.strategy,  # (it chose the start headings)
        scenario={
            "name": "seed-montecarlo",
            "overrides": overrides,
            "keys": scenario.model_dump(mode="json"),
        },
        package_version=__version__,
        trained_by="examples/train_cem.py " + " ".join(words),
    )
    path = save_policy(policy, args.save)
    print(f"wrote {path}: play it with --defenders learned:{path}")


def main(argv: list[str] | None = None) -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--setting", choices=sorted(SETTINGS), default="fast-attacker")
    ap.add_argument("--generations", type=int, default=25)
    ap.add_argument("--max-steps", type=int, default=800, help="steps per training episode")
    ap.add_argument("--population", type=int, default=48)
    ap.add_argument("--episodes", type=int, default=20)
    ap.add_argument("--elite", type=float, default=0.2, help="fraction kept each generation")
    ap.add_argument("--init-std", type=float, default=0.5)
    ap.add_argument("--noise", type=float, default=0.02, help="added to the refitted std")
    ap.add_argument("--eval-episodes", type=int, default=330)
    ap.add_argument("--seed", type=int, default=0)
    ap.add_argument("--figure", default=None, help="PNG of one fresh episode, learned policy")
    ap.add_argument("--save", default=None, help="write the trained policy to this .npz file")
    args = ap.parse_args(argv)
    # (the faster attacker makes the scenario warn that the Voronoi laws lose their
    # guarantee, SPEC 10.2: said once here instead of at every environment)
    warnings.filterwarnings("ignore", message="defenders.speed_km_s: a defender")
    if args.setting == "fast-attacker":
        print("note: the attacker is faster than the defenders (SPEC 10.2: no capture guarantee)")
    started = time.perf_counter()
    weights = train(args)
    if args.save:
        save(args, weights, argv)
    evaluate(args, weights)
    if args.figure:
        draw_episode(args, weights, args.figure)
    print(f"total wall time {time.perf_counter() - started:.0f} s")


if __name__ == "__main__":
    main()
