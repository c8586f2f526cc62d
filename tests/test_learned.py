"""Learned policies as strategies (``learned:PATH``): the policy file, and the same headings
in ``simulate`` as in ``InterceptEnv``."""

from __future__ import annotations

import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

pytest.importorskip("gymnasium")

from uavintercept import load_scenario, simulate  # noqa: E402
from uavintercept.config.scenario import ScenarioError  # noqa: E402
from uavintercept.envs import InterceptEnv  # noqa: E402
from uavintercept.strategies import build_strategy  # noqa: E402
from uavintercept.strategies.learned import Policy, load_policy, save_policy  # noqa: E402
from uavintercept.strategies.learned.observation import feature_count  # noqa: E402

ROOT = Path(__file__).resolve().parents[1]
SETTING = {"attackers.speed_km_s": 0.36, "t_max_s": 400.0}


def random_policy(seed: int = 3, team: str = "defenders", own: int = 4, other: int = 1) -> Policy:
    dim = 2 * feature_count(own, other) + 1
    w = np.random.default_rng(seed).normal(0.0, 0.7, dim)
    start = "voronoi-defense" if team == "defenders" else None
    return Policy(team=team, weights=w, own_count=own, opponent_count=other,
                  start_strategy=start, trained_by="tests")  # fmt: skip


def test_policy_file_round_trip(tmp_path):
    p = random_policy()
    path = save_policy(p, tmp_path / "p.npz")
    back = load_policy(path)
    assert back.header() == p.header()
    assert np.array_equal(back.weights, p.weights)


def test_simulate_plays_the_headings_of_the_environment(tmp_path):
    """Stepping InterceptEnv with the policy's actions on the environment's observations
    gives, step by step, the defenders' headings that simulate records for learned:PATH."""
    policy = random_policy()
    path = save_policy(policy, tmp_path / "p.npz")
    s = load_scenario("seed-montecarlo").replace(**SETTING)
    T, seed = 2, 41
    sim = simulate(s, episodes=T, seed=seed, defenders=f"learned:{path}", record=T)
    traj = sim.trajectories
    env = InterceptEnv(s)
    for k in range(T):
        obs, info = env.reset(seed=seed, options={"episode": k, "total_episodes": T})
        col = traj.column(k)
        headings = [env.stepper.state.defenders.heading[0].copy()]
        while True:
            obs, _, term, trunc, info = env.step(policy.turns(obs[None])[0])
            headings.append(env.stepper.state.defenders.heading[0].copy())
            if term or trunc:
                break
        steps = traj.steps(k)
        want = traj["def_heading"][:steps, col]
        assert len(headings) == steps
        # (the recording keeps float32; the episode's results below are float64, exact)
        assert np.array_equal(np.array(headings, np.float32), want)
        row = {k: v.item() if hasattr(v, "item") else v for k, v in info["episodes_row"].items()}
        want_row = sim.episodes.iloc[k].to_dict()
        assert row.keys() == want_row.keys()
        for key, value in row.items():
            assert value == want_row[key] or (value != value and want_row[key] != want_row[key])
    assert set(sim.episodes.outcome) != {"timeout"}  # (the policy meets the attacker at all)


def test_learned_names_resolve_for_their_team_only(tmp_path):
    s = load_scenario("seed-montecarlo")
    path = save_policy(random_policy(), tmp_path / "d.npz")
    strat = build_strategy(f"learned:{path}", "defenders", s)
    assert strat.team == "defenders"
    with pytest.raises(ScenarioError, match="trained for the defenders, not the attackers"):
        build_strategy(f"learned:{path}", "attackers", s)
    with pytest.raises(ScenarioError, match="another observation layout"):
        build_strategy(f"learned:{path}", "defenders", load_scenario("swarm-8v4"))
    junk = tmp_path / "junk.npz"
    junk.write_text("not a policy")
    with pytest.raises(ScenarioError, match="not a uavintercept policy file"):
        build_strategy(f"learned:{junk}", "defenders", s)
    with pytest.raises(ScenarioError, match="no such file"):
        build_strategy(f"learned:{tmp_path / 'none.npz'}", "defenders", s)
    np.savez(tmp_path / "other.npz", weights=np.zeros(3))
    with pytest.raises(ScenarioError, match="no header"):
        build_strategy(f"learned:{tmp_path / 'other.npz'}", "defenders", s)


def run_cli(*args: str, cwd: Path) -> subprocess.CompletedProcess:
    env = {"PYTHONPATH": str(ROOT / "src"), "PATH": "/usr/bin:/bin"}
    import os

    env |= {k: v for k, v in os.environ.items() if k.startswith(("NUMBA", "HOME", "UAVINTER"))}
    return subprocess.run(
        [sys.executable, "-m", "uavintercept", *args],
        cwd=cwd,
        env=env,
        capture_output=True,
        text=True,
        timeout=600,
    )


def error_line(stderr: str) -> str:
    """The one error line of a refused command; before it, at most the notice of an
    installation's first run (printed at once, before the scenario is read)."""
    *before, last = stderr.strip().splitlines()
    assert all(line.startswith("first run of this installation: ") for line in before), stderr
    assert len(before) <= 1 and last.startswith("error: "), stderr
    return last


def test_run_refuses_a_bad_policy_in_one_line(tmp_path):
    path = save_policy(random_policy(), tmp_path / "d.npz")
    res = run_cli("run", "swarm-8v4", "--defenders", f"learned:{path}", cwd=tmp_path)
    assert res.returncode == 2, res.stderr
    assert "another observation layout" in error_line(res.stderr)
    res = run_cli("run", "--attacker", f"learned:{path}", cwd=tmp_path)
    assert res.returncode == 2, res.stderr
    assert "trained for the defenders" in error_line(res.stderr)


@pytest.mark.slow
def test_run_and_toml_play_a_learned_policy(tmp_path):
    save_policy(random_policy(), tmp_path / "d.npz")
    res = run_cli("run", "seed-montecarlo", "--defenders", "learned:d.npz", "--episodes", "2",
                  "--record", "0", "--out", "r1", cwd=tmp_path)  # fmt: skip
    assert res.returncode == 0, res.stderr
    text = load_scenario("seed-montecarlo").replace(**{"defenders.strategy": "learned:d.npz"})
    (tmp_path / "s.toml").write_text(text.to_toml())
    res = run_cli("run", "s.toml", "--episodes", "2", "--record", "0", "--out", "r2", cwd=tmp_path)
    assert res.returncode == 0, res.stderr
    a = (tmp_path / "r1" / "episodes.parquet").read_bytes()
    assert a and (tmp_path / "r2" / "episodes.parquet").exists()
