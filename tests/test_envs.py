"""The learning environments (``uavintercept.envs``): API conformance (Gymnasium's
``check_env``, PettingZoo's ``parallel_api_test`` and ``parallel_seed_test``, the vector
environment against single environments), the same episodes as ``simulate``, the
information limits of the observations, actions, rewards and rendering.

Short time limits keep every test to seconds; the strategies are the ones the rest of the
suite compiles (``voronoi-defense`` / ``vo-evasion`` on ``seed-montecarlo``).
"""

from __future__ import annotations

import math
import os
import warnings

import numpy as np
import pytest

gym = pytest.importorskip("gymnasium")
pytest.importorskip("pettingzoo")

from gymnasium.utils.env_checker import check_env  # noqa: E402
from gymnasium.vector.utils import batch_space  # noqa: E402
from pettingzoo.test import parallel_api_test, parallel_seed_test  # noqa: E402

from uavintercept import load_scenario, simulate  # noqa: E402
from uavintercept.envs import (  # noqa: E402
    DefaultReward,
    InterceptEnv,
    InterceptParallelEnv,
    InterceptVectorEnv,
)
from uavintercept.envs.engine import Engine  # noqa: E402
from uavintercept.envs.observe import OPPONENT, OWN, feature_names  # noqa: E402
from uavintercept.envs.setup import make_setup  # noqa: E402
from uavintercept.state import Outcome  # noqa: E402

SHORT = {"t_max_s": 60.0}


def same(a, b) -> bool:
    """Equal values, NaN equal to NaN, arrays and nested dicts included."""
    if isinstance(a, dict):
        return isinstance(b, dict) and a.keys() == b.keys() and all(same(a[k], b[k]) for k in a)
    if isinstance(a, np.ndarray) or isinstance(b, np.ndarray):
        a, b = np.asarray(a), np.asarray(b)
        if a.dtype == object or b.dtype == object:
            return a.shape == b.shape and all(same(x, y) for x, y in zip(a, b, strict=True))
        return a.shape == b.shape and bool(np.array_equal(a, b, equal_nan=True))
    if isinstance(a, float) and isinstance(b, float):
        return a == b or (math.isnan(a) and math.isnan(b))
    return a == b


def plain(row: dict) -> dict:
    """A row's values as Python scalars."""
    return {k: v.item() if hasattr(v, "item") else v for k, v in row.items()}


def row_at(info: dict, b: int) -> dict:
    """Row b of a vector info's ``episodes_row``, as Python scalars."""
    return plain({k: v[b] for k, v in info["episodes_row"].items() if not k.startswith("_")})


def test_check_env_passes_through_gymnasium_make():
    env = gym.make("uavintercept/Intercept-v0", overrides=SHORT)
    with warnings.catch_warnings():
        warnings.simplefilter("error")  # no warning from the checker, ours or Gymnasium's
        check_env(env.unwrapped)
    attack = gym.make("uavintercept/Evade-v0", overrides=SHORT, action="discrete", levels=3)
    check_env(attack.unwrapped, skip_render_check=True)
    assert attack.unwrapped.team == "attackers"
    assert attack.action_space == gym.spaces.MultiDiscrete([3])


def test_parallel_api_and_seed_tests_pass():
    parallel_api_test(InterceptParallelEnv(overrides=SHORT), num_cycles=80)
    parallel_seed_test(lambda: InterceptParallelEnv(overrides=SHORT), num_cycles=80)
    one_team = InterceptParallelEnv(learners="attackers", overrides=SHORT, action="discrete")
    parallel_api_test(one_team, num_cycles=80)
    assert one_team.possible_agents == ["attacker_0"]


def test_vector_spaces_and_make_vec():
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        env = gym.make_vec(
            "uavintercept/Intercept-v0",
            num_envs=3,
            vectorization_mode="vector_entry_point",
            overrides=SHORT,
        )
    assert isinstance(env, InterceptVectorEnv)
    assert env.metadata["autoreset_mode"] == gym.vector.AutoresetMode.NEXT_STEP
    assert env.observation_space == batch_space(env.single_observation_space, 3)
    assert env.action_space == batch_space(env.single_action_space, 3)
    obs, info = env.reset(seed=5)
    assert obs.shape == (3, 4, len(feature_names(4, 1))) and obs.dtype == np.float32
    assert env.observation_space.contains(obs)
    assert info["seed"].tolist() == [5, 5, 5] and info["episode"].tolist() == [0, 1, 2]
    assert info["total_episodes"].tolist() == [3, 3, 3] and info["_seed"].all()


def replay_row(kw: dict, seed: int, episode: int, total: int, actions: list) -> list:
    """What one InterceptEnv does for the given episode and actions."""
    env = InterceptEnv(**kw)
    obs, info = env.reset(seed=seed, options={"episode": episode, "total_episodes": total})
    out = [(obs, info)]
    for a in actions:
        out.append(env.step(a))
        if out[-1][2] or out[-1][3]:
            break
    return out


def test_vector_rows_are_single_envs_with_next_step_autoreset():
    kw = {"overrides": {"t_max_s": 25.0}}
    B, T = 3, 60
    env = InterceptVectorEnv(B, **kw)
    env.action_space.seed(1)
    obs, info = env.reset(seed=9)
    rows = [[{"start": (int(info["seed"][b]), int(info["episode"][b]), 3), "obs": [obs[b]]}]
            for b in range(B)]  # fmt: skip
    for b in range(B):
        rows[b][0]["actions"], rows[b][0]["steps"] = [], []
    restarted_after_end = 0
    for _ in range(T):
        a = env.action_space.sample()
        obs, r, term, trunc, info = env.step(a)
        for b in range(B):
            cur = rows[b][-1]
            if cur.get("ended"):  # NEXT_STEP: this step restarted the row
                assert r[b] == 0.0 and not term[b] and not trunc[b] and info["_seed"][b]
                start = (int(info["seed"][b]), int(info["episode"][b]))
                rows[b].append({"start": (*start, int(info["total_episodes"][b])),
                                "obs": [obs[b]], "actions": [], "steps": []})  # fmt: skip
                restarted_after_end += 1
                continue
            cur["actions"].append(a[b])
            end = {}
            if term[b] or trunc[b]:
                cur["ended"] = True
                end = {"outcome": info["outcome"][b], "row": row_at(info, b)}
            cur["steps"].append((obs[b], r[b], term[b], trunc[b], end))
    assert restarted_after_end >= B  # every row ended (25 s) and restarted at least once
    kw_single = dict(kw)
    for b in range(B):
        for ep in rows[b]:
            single = replay_row(kw_single, *ep["start"], ep["actions"])
            assert np.array_equal(single[0][0], ep["obs"][0])
            for (o, rew, te, tr, end), (so, srew, ste, str_, sinfo) in zip(
                ep["steps"], single[1:], strict=True
            ):
                assert np.array_equal(o, so) and rew == srew and te == ste and tr == str_
                if end:
                    assert end["outcome"] == sinfo["outcome"]
                    assert same(end["row"], sinfo["episodes_row"])


def test_vector_env_with_gymnasium_wrappers():
    env = gym.wrappers.vector.RecordEpisodeStatistics(InterceptVectorEnv(2, overrides=SHORT))
    env.reset(seed=0)
    seen = False
    for _ in range(61):
        *_, info = env.step(env.action_space.sample())
        seen = seen or "episode" in info
    assert seen  # RecordEpisodeStatistics found the ends (its "episode" key is free)


@pytest.mark.parametrize("kind", ["heading", "turn"])
def test_reset_seed_gives_simulates_episode(kind):
    """The learner playing the scripted strategy's headings plays simulate's episodes."""
    s = load_scenario("seed-montecarlo").replace(t_max_s=450.0)
    T, seed = 3, 2023
    sim = simulate(s, episodes=T, seed=seed, record=0).episodes
    env = InterceptEnv(s, reference="voronoi-defense", action=kind)
    for k in range(T):
        obs, info = env.reset(seed=seed, options={"episode": k, "total_episodes": T})
        assert info == {**info, "seed": seed, "episode": k, "total_episodes": T}
        while True:
            a = info["reference_heading"] if kind == "heading" else info["reference_action"]
            obs, r, term, trunc, info = env.step(a)
            if term or trunc:
                break
        row, want = info["episodes_row"], sim.iloc[k].to_dict()
        assert row.keys() == want.keys()
        assert row["outcome"] == want["outcome"] and (term, trunc) == (
            want["outcome"] != "timeout",
            want["outcome"] == "timeout",
        )
        if kind == "heading":  # bit for bit
            assert same(row, plain(want))
        else:  # float32 actions: the same episode up to the rounding of the action
            assert abs(row["end_time_s"] - want["end_time_s"]) < 1.0


IMPERFECT = {  # SPEC 12.1-12.2: the sensing draws are each episode's own in the env too
    "defenders.sensor.p_detect": 0.7,
    "defenders.sensor.noise_km": 1.0,
    "tracking.filter": "kalman",
    "attackers.sensor.p_detect": 0.6,
}


@pytest.mark.parametrize("changes", [{}, IMPERFECT], ids=["perfect", "imperfect sensing"])
def test_vector_reset_seed_is_simulates_run(changes):
    s = load_scenario("seed-montecarlo").replace(t_max_s=450.0, **changes)
    B, seed = 3, 11
    sim = simulate(s, episodes=B, seed=seed, record=0).episodes
    env = InterceptVectorEnv(B, s, reference="voronoi-defense", action="heading")
    obs, info = env.reset(seed=seed)
    done = np.zeros(B, bool)
    got = {}
    while not done.all():
        obs, r, term, trunc, info = env.step(info["reference_heading"])
        for b in np.flatnonzero((term | trunc) & ~done):
            got[b] = row_at(info, b)
        done |= term | trunc
    for b in range(B):
        assert same(got[b], plain(sim.iloc[b].to_dict()))


def test_several_attackers_leave_the_parallel_env_as_in_simulate():
    s = load_scenario("seed-montecarlo").replace(
        t_max_s=700.0, **{"attackers.count": 2, "attackers.approach_bearing_deg": [40.0, 50.0]}
    )
    res = simulate(s, episodes=1, seed=1, record=0)
    env = InterceptParallelEnv(
        s, reference={"defenders": "voronoi-defense", "attackers": "vo-evasion"}, action="heading"
    )
    obs, infos = env.reset(seed=1)
    left_at = {}
    while env.agents:
        acts = {a: np.array([infos[a]["reference_heading"]]) for a in env.agents}
        obs, rew, term, trunc, infos = env.step(acts)
        t = float(env.stepper.state.time_s[0])
        for a in term:
            if (term[a] or trunc[a]) and a.startswith("attacker"):
                left_at[a] = (infos[a]["outcome"], t)
                assert a not in env.agents
    att = res.attackers
    end = res.episodes.end_time_s.iloc[0]
    assert (att.end_time_s < end).any()  # one is captured, and leaves, before the end
    for j in range(2):
        outcome, t = left_at[f"attacker_{j}"]
        assert outcome == att.outcome.iloc[j]
        if outcome == "captured":  # removed at the step of its capture
            assert 0 <= t - att.end_time_s.iloc[j] < s.dt_s
    ep = next(iter(infos.values()))["episodes_row"]
    want = res.episodes.iloc[0].to_dict()
    assert ep["outcome"] == want["outcome"] and ep["end_time_s"] == want["end_time_s"]


def test_partial_observation_holds_only_what_the_team_knows():
    env = InterceptEnv(overrides={"t_max_s": 400.0}, reference="voronoi-defense", action="heading")
    debug = InterceptEnv(
        overrides={"t_max_s": 400.0},
        reference="voronoi-defense",
        action="heading",
        observation="full-debug",
    )
    obs, info = env.reset(seed=2)
    full, _ = debug.reset(seed=2)
    held = len(OWN) + 3 * 6  # opponent 0's block (after own and three mates)
    block = slice(held, held + len(OPPONENT))
    tracked_steps = 0
    while True:
        tracked = bool(env.stepper.world.tracks.tracked[0, 0])
        if not tracked:  # never detected (or dropped): nothing of the attacker at all
            assert (obs[:, block] == 0).all()
        else:
            tracked_steps += 1
            assert (obs[:, held] == 1).all()
        assert (full[:, held] == 1).all()  # the debug mode always holds the true attacker
        a = info["reference_heading"]
        obs, _, term, trunc, info = env.step(a)
        full, *_ = debug.step(a)
        if term or trunc:
            break
    assert tracked_steps > 0  # (the episode does reach a detection)


def test_observations_read_the_view_not_the_truth():
    """An untracked attacker is invisible wherever it is; a track is seen where the track
    says, whatever the truth."""
    setup = make_setup("seed-montecarlo", overrides=SHORT)
    eng = Engine(setup, 1)
    eng.start(np.zeros(1, np.int64), 0, 0, 1)
    from uavintercept.envs.observe import team_observation

    p = eng.stepper
    before = team_observation(setup.game, "defenders", p.views(), p.state, "partial", 283.0)
    p.state.attackers.pos[0, 0] = p.state.defenders.pos[0, 0] + [1.0, 0.0]  # truth moves
    after = team_observation(setup.game, "defenders", p.views(), p.state, "partial", 283.0)
    assert np.array_equal(before, after)  # not tracked: the truth does not show
    p.world.tracks.tracked[0, 0] = True
    p.world.tracks.pos[0, 0] = p.state.defenders.pos[0, 0] + [0.0, 10.0]  # the track: 10 km off
    seen = team_observation(setup.game, "defenders", p.views(), p.state, "partial", 1.0)
    dist = seen[0, 0, len(OWN) + 18 + OPPONENT.index("distance")]
    assert dist == pytest.approx(4.0)  # 10 km / L = 1 km, clipped at 4: the track, not 1 km


def test_turn_action_scales_to_the_turn_limit():
    env = InterceptEnv(overrides=SHORT)
    env.reset(seed=0)
    h0 = env.stepper.state.defenders.heading[0].copy()
    step = env.game.defenders.turn_step
    env.step(np.array([1.0, -1.0, 0.5, 7.0], np.float32))  # 7: as 1 (the turn limit)
    turned = np.angle(np.exp(1j * (env.stepper.state.defenders.heading[0] - h0)))
    np.testing.assert_allclose(turned, [1.0, -1.0, 0.5, 1.0] * step, atol=1e-6)
    disc = InterceptEnv(overrides=SHORT, action="discrete", levels=5)
    disc.reset(seed=0)
    disc.step(np.array([0, 1, 2, 4]))
    turned = np.angle(np.exp(1j * (disc.stepper.state.defenders.heading[0] - h0)))
    np.testing.assert_allclose(turned, [-1.0, -0.5, 0.0, 1.0] * step, atol=1e-9)
    with pytest.raises(ValueError, match=r"action: expected actions of shape \(1, 4\)"):
        env.step(np.zeros(3))
    with pytest.raises(ValueError, match="discrete actions are integers 0..4"):
        disc.step(np.array([0, 1, 2, 5]))
    with pytest.raises(ValueError, match="actions must be finite"):
        env.step(np.array([0, np.nan, 0, 0]))


def test_rewards_default_and_replaced():
    env = InterceptEnv(overrides={"t_max_s": 3.0})
    env.reset(seed=0)
    _, r, *_ = env.step(np.zeros(4, np.float32))
    assert r == pytest.approx(-0.1 * 1.0 / 3.0)  # the time cost, no event
    calls = []

    def mine(events, team):
        calls.append((team, events.running.shape, events.captured.shape))
        return np.full((events.running.shape[0], 4), 0.25)  # per agent: summed for the team

    env = InterceptEnv(overrides={"t_max_s": 3.0}, reward=mine)
    env.reset(seed=0)
    assert env.step(np.zeros(4, np.float32))[1] == 1.0
    assert calls == [("defenders", (1,), (1, 1))]
    bad = InterceptEnv(overrides=SHORT, reward=lambda e, t: np.zeros(3))
    bad.reset(seed=0)
    with pytest.raises(ValueError, match=r"reward: expected \(1,\) or \(1, 4\) rewards"):
        bad.step(np.zeros(4, np.float32))


def test_default_reward_counts_captures_and_breaches():
    from uavintercept.envs.rewards import StepEvents

    game = make_setup("seed-montecarlo", overrides=SHORT).game
    ev = StepEvents(
        game, None, None, np.array([True, True, False]),
        np.array([[True], [False], [False]]), None, np.array([[False], [True], [False]]),
        None, None,
    )  # fmt: skip
    cost = 0.1 * game.dt / game.t_max
    np.testing.assert_allclose(DefaultReward()(ev, "defenders"), [1 - cost, -1 - cost, 0.0])
    np.testing.assert_allclose(DefaultReward()(ev, "attackers"), [-1 - cost, 1 - cost, 0.0])


def test_bad_arguments_get_one_clear_line():
    cases = [
        (dict(team="pilots"), "team: expected 'defenders' or 'attackers' (got 'pilots')"),
        (dict(action="yaw"), "action: expected one of turn, discrete, heading (got 'yaw')"),
        (dict(levels=1), "levels: expected an integer >= 2 (got 1)"),
        (dict(observation="all"), "observation: expected one of partial, full-debug"),
        (dict(scenario="nowhere"), "unknown scenario 'nowhere'"),
        (dict(overrides={"t_max": 1.0}), "unknown key 't_max'"),
        (dict(opponent="pure-pursuit"), "pure-pursuit"),
        (dict(render_mode="human"), "render_mode: 'human' needs a display"),
    ]

    display = os.environ.pop("DISPLAY", None), os.environ.pop("WAYLAND_DISPLAY", None)
    try:
        for kwargs, message in cases:
            with pytest.raises(ValueError, match=None) as err:
                InterceptEnv(**kwargs)
            assert message in str(err.value), (kwargs, str(err.value))
            assert "\n" not in str(err.value)
    finally:
        for key, value in zip(("DISPLAY", "WAYLAND_DISPLAY"), display, strict=True):
            if value is not None:
                os.environ[key] = value
    env = InterceptEnv(overrides=SHORT)
    with pytest.raises(RuntimeError, match="call reset"):
        env.step(np.zeros(4, np.float32))
    with pytest.raises(ValueError, match="episode 3 is not in a run of total_episodes = 2"):
        env.reset(seed=0, options={"episode": 3, "total_episodes": 2})
    with pytest.raises(ValueError, match=r"reset options: unknown \['episodes'\]"):
        env.reset(seed=0, options={"episodes": 3})
    vec = InterceptVectorEnv(2, overrides=SHORT)
    with pytest.raises(ValueError, match="total_episodes: expected an integer >= first_episode"):
        vec.reset(seed=0, options={"first_episode": 1, "total_episodes": 2})


def test_scenario_as_name_path_or_object(tmp_path):
    s = load_scenario("seed-montecarlo").replace(t_max_s=30.0)
    path = tmp_path / "mine.toml"
    path.write_text(s.to_toml(), encoding="utf-8")
    firsts = [gym.make("uavintercept/Intercept-v0", scenario=x).reset(seed=4)[0] for x in (s, path)]
    assert np.array_equal(*firsts)
    env = InterceptEnv("seed-fig8", overrides=SHORT)
    assert env.scenario.name == "seed-fig8" and env.scenario.t_max_s == 60.0


def test_rgb_array_renders_the_episode():
    env = InterceptEnv(overrides=SHORT, render_mode="rgb_array")
    env.reset(seed=0)
    for _ in range(10):
        env.step(env.action_space.sample())
    frame = env.render()
    assert frame.shape == (600, 600, 3) and frame.dtype == np.uint8
    assert len(np.unique(frame.reshape(-1, 3), axis=0)) > 20  # a picture, not a blank


@pytest.mark.skipif(
    not (os.environ.get("DISPLAY") or os.environ.get("WAYLAND_DISPLAY")), reason="no display"
)
def test_human_mode_draws_in_a_window():
    pytest.importorskip("tkinter")
    import matplotlib.pyplot as plt

    env = InterceptEnv(overrides=SHORT, render_mode="human")
    assert env.metadata["render_modes"] == ["rgb_array", "human"]
    env.reset(seed=0)
    env.step(env.action_space.sample())
    assert env.render() is None
    fig = env._frames.window[0]
    assert plt.fignum_exists(fig.number) and plt.get_backend().lower() == "tkagg"
    env.close()
    assert not plt.fignum_exists(fig.number)


def test_engine_results_are_the_episode_table():
    """``envs.outcomes`` gives ``tables_from_rollout``'s episode table (no DataFrame)."""
    for overrides in (SHORT, {"t_max_s": 300.0, "attackers.count": 3}):
        setup = make_setup("seed-montecarlo", overrides=overrides, reference="voronoi-defense")
        eng = Engine(setup, 6)
        eng.start(np.arange(6), 2, np.arange(6), 6)
        rng = np.random.default_rng(0)
        while not eng.stepper.state.done.all():
            h = eng.stepper.state.defenders.heading
            eng.step({"defenders": h + rng.uniform(-0.1, 0.1, h.shape)})
        cols = eng.results(np.arange(6))
        table = eng.tables(np.arange(6))["episodes"]
        assert list(cols) == list(table.columns)
        for c in cols:
            assert same(np.asarray(cols[c]), table[c].to_numpy()), c
    assert set(table.outcome) <= {o.label for o in Outcome}


def test_docs_python_blocks_run(monkeypatch, tmp_path):
    import re
    from pathlib import Path

    monkeypatch.chdir(tmp_path)
    docs = Path(__file__).resolve().parents[1] / "docs" / "environments.md"
    blocks = re.findall(r"```python\n(.*?)```", docs.read_text(encoding="utf-8"), flags=re.S)
    assert len(blocks) >= 2
    for code in blocks:
        exec(compile(code, str(docs), "exec"), {})


def test_benchmark_counts_agent_steps():
    import sys
    from pathlib import Path

    sys.path.insert(0, str(Path(__file__).resolve().parents[1] / "benchmarks"))
    from envs import measure_vector

    m = measure_vector(4, steps=3, repeats=1, warmup=2)
    assert m["agent_steps"] == 4 * 3 * 5  # every row running, 5 agents each
    assert m["agent_steps_per_s"] > 0


@pytest.mark.slow
def test_train_cem_example_runs(capsys):
    import sys
    from pathlib import Path

    sys.path.insert(0, str(Path(__file__).resolve().parents[1] / "examples"))
    import train_cem

    train_cem.main(
        ["--generations", "2", "--population", "6", "--episodes", "2", "--eval-episodes", "4",
         "--max-steps", "60"]
    )  # fmt: skip
    out = capsys.readouterr().out
    assert "gen mean fit" in out and "pure-pursuit" in out and "learned (CEM)" in out


@pytest.mark.slow
def test_benchmark_report_prints_every_row():
    import argparse
    import sys
    from pathlib import Path

    sys.path.insert(0, str(Path(__file__).resolve().parents[1] / "benchmarks"))
    from envs import report

    lines = report(argparse.Namespace(batch=8, steps=5, repeats=1, vmas_python=None))
    text = "\n".join(lines)
    for name in ("InterceptVectorEnv", "limit proxy", "VMAS simple_tag: not measured",
                 "InterceptEnv.step", "simulate, fused"):  # fmt: skip
        assert name in text


def test_attackers_appear_in_the_parallel_env_at_their_launch():
    """SPEC 11.1: an attacker launched at 30 s is not an agent before; it enters ``agents``
    at the step it enters play, with its first observation; PettingZoo's own test passes."""
    s = load_scenario("seed-montecarlo").replace(
        t_max_s=80.0,
        **{
            "attackers.count": 2,
            "attackers.launch_s": [0.0, 30.0],
            "protected_area.on_breach": "continue",
        },
    )
    env = InterceptParallelEnv(s)
    obs, _ = env.reset(seed=3)
    assert "attacker_1" not in env.agents and "attacker_1" not in obs
    assert "attacker_0" in env.agents
    seen_at = None
    while env.agents:
        acts = {a: env.action_space(a).sample() for a in env.agents}
        obs, rew, term, trunc, infos = env.step(acts)
        if seen_at is None and "attacker_1" in env.agents:
            seen_at = float(env.stepper.state.time_s[0])
            assert "attacker_1" in obs and rew["attacker_1"] == 0.0
            assert not term["attacker_1"] and not trunc["attacker_1"]
            assert env.observation_space("attacker_1").contains(obs["attacker_1"])
    assert seen_at == 30.0
    parallel_api_test(InterceptParallelEnv(s), num_cycles=100)


@pytest.mark.parametrize(
    "preset", [pytest.param("swarm-8v4", marks=pytest.mark.slow), "swarm-32v16-waves"]
)
def test_the_vector_env_runs_the_swarm_presets(preset):
    env = InterceptVectorEnv(num_envs=2, scenario=preset, overrides={"t_max_s": 50.0})
    s = load_scenario(preset)
    obs, _ = env.reset(seed=0)
    assert obs.shape[:2] == (2, s.defenders.count)
    ended = 0
    for _ in range(60):
        obs, rew, term, trunc, info = env.step(env.action_space.sample())
        assert env.observation_space.contains(obs) and np.isfinite(rew).all()
        ended += int((term | trunc).sum())
    assert ended == 2  # each row's episode ran to its time limit, then the next began
