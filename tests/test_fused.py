"""The fused driver (``game.fused``, composed per pairing) against the Python loop, bit for bit.

For each configuration the same episodes are simulated with ``fuse=True`` and ``fuse=False``:
every table must be identical, and so must every recorded array over each episode's own
steps (the loop goes on computing an ended episode's strategy records one more step; those
rows are not part of any result). Run with progress windows and with recording, since each
changes how the kernel is called.
"""

from __future__ import annotations

import numpy as np
import pandas as pd
import pytest

from uavintercept.config.loading import load_scenario
from uavintercept.config.params import GameParams
from uavintercept.experiments.leaderboard import load_suite
from uavintercept.game import fused
from uavintercept.game.simulate import simulate
from uavintercept.records.trajectory import STATE_KEYS
from uavintercept.strategies import build_strategy

(_TASK,) = load_suite("standard-v2").select(["sensing-links"])
SENSING_LINKS = dict(_TASK.spec.set)  # issue 26's settings, as the standard suite plays them

CONFIGS = {
    "study": ("seed-montecarlo", {}),
    "evasion off": ("seed-montecarlo", {"evasion.enabled": False}),
    "pierson": ("seed-montecarlo", {"defenders.strategy": "pierson"}),
    "area reduction, union rule": (
        "seed-montecarlo",
        {"defenders.strategy": "area-reduction", "evasion.multi_threat": "union"},
    ),
    "line test, H1-H3, horizon, avoid all": (
        "seed-montecarlo",
        {
            "evasion.threat_test": "line",
            "evasion.clear_margin_deg": 3.0,
            "evasion.side_switch_deg": 10.0,
            "evasion.lookahead": True,
            "evasion.horizon_s": 300.0,
            "evasion.avoid_all_known": True,
        },
    ),
    "track loss, last seen, finite differences, forbid, random phase": (
        "seed-montecarlo",
        {
            "tracking.defenders": "track_loss",
            "tracking.attacker_memory": "last_seen",
            "tracking.velocity": "finite_difference",
            "motion.boundary": "forbid",
            "search.randomize_phase": True,
        },
    ),
    "three attackers, breaches do not end play, face owner, switching": (
        "seed-montecarlo",
        {
            "attackers.count": 3,
            "protected_area.on_breach": "ignore",
            "defense.guard_rule": "critical_face_owner",
            "defense.guard_mode": "switching",
        },
    ),
    "imperfect sensing, Kalman tracks, noisy last-seen attackers": (
        "seed-montecarlo",
        {
            "defenders.sensor.p_detect": 0.8,
            "defenders.sensor.p_detect_far": 0.4,
            "defenders.sensor.noise_km": [0.5, 1.0, 0.0, 2.0],
            "tracking.filter": "kalman",
            "attackers.sensor.p_detect": 0.7,
            "attackers.sensor.noise_km": 0.3,
            "tracking.attacker_memory": "last_seen",
            "tracking.velocity": "finite_difference",
        },
    ),
    "Kalman tracks with track loss, two attackers": (
        "seed-montecarlo",
        {
            "attackers.count": 2,
            "defenders.sensor.p_detect": 0.5,
            "defenders.sensor.noise_km": 1.0,
            "tracking.filter": "kalman",
            "tracking.defenders": "track_loss",
            "tracking.coast_s": 10.0,
        },
    ),
    "limited links, noise, Kalman, loss, delay (SPEC 12.3)": ("seed-montecarlo", SENSING_LINKS),
    "short links, exact tracks with track loss, two attackers sharing in range": (
        "seed-montecarlo",
        {
            "attackers.count": 2,
            "tracking.defenders": "track_loss",
            "tracking.coast_s": 10.0,
            "comms.range_km": 25.0,
            "comms.attackers_range_km": 10.0,
        },
    ),
    "a swarm on short links, matching on each picture": (
        "swarm-8v4",
        {"comms.range_km": 40.0, "comms.delay_s": 1.0, "t_max_s": 900.0},
    ),
    "pure pursuit on short links": (
        "seed-montecarlo",
        {"defenders.strategy": "pure-pursuit", "comms.range_km": 30.0, "comms.loss": 0.3},
    ),
    "fig8, short time limit": ("seed-fig8", {"t_max_s": 400.0}),
    "pure pursuit against direct": (
        "seed-montecarlo",
        {"defenders.strategy": "pure-pursuit", "attackers.strategy": "direct"},
    ),
    "pure pursuit against evasion": ("seed-montecarlo", {"defenders.strategy": "pure-pursuit"}),
    "Voronoi defence against direct": ("seed-montecarlo", {"attackers.strategy": "direct"}),
    "pierson against the centroid evader, two attackers, not shared": (
        "seed-montecarlo",
        {
            "defenders.strategy": "pierson",
            "attackers.strategy": "cell-centroid",
            "attackers.count": 2,
            "attackers.share_knowledge": False,
        },
    ),
}


def _run(scenario, fuse: bool, progress: bool):
    calls = []
    return simulate(
        scenario,
        episodes=14,
        record=[0, 6, 13],
        batch_size=5,
        fuse=fuse,
        on_step=(lambda done, total: calls.append(done)) if progress else None,
    )


# slow: pairings whose drivers only these cases compile (each ~10 s on a cold cache); the
# quick cases cover every rule option and several attackers
SLOW = {
    "pure pursuit against evasion",
    "pierson against the centroid evader, two attackers, not shared",
}


@pytest.mark.parametrize(
    "name", [pytest.param(n, marks=pytest.mark.slow) if n in SLOW else n for n in CONFIGS]
)
def test_fused_kernel_equals_the_loop(name):
    preset, changes = CONFIGS[name]
    scenario = load_scenario(preset).replace(**changes) if changes else load_scenario(preset)
    d = build_strategy(scenario.defenders.strategy, "defenders", scenario)
    a = build_strategy(scenario.attackers.strategy, "attackers", scenario)
    assert fused.kernels(d, a, GameParams.from_scenario(scenario)) is not None
    loop = _run(scenario, fuse=False, progress=False)
    for progress in (False, True):
        fast = _run(scenario, fuse=True, progress=progress)
        for table in ("episodes", "attackers", "detections"):
            pd.testing.assert_frame_equal(getattr(fast, table), getattr(loop, table))
        _assert_same_recordings(fast.trajectories, loop.trajectories)


def _assert_same_recordings(fast, loop) -> None:
    assert fast.episodes.tolist() == loop.episodes.tolist()
    assert fast.data.keys() == loop.data.keys()
    for e, episode in enumerate(loop.episodes):
        steps = loop.steps(episode)  # rows up to the first ended state
        assert fast.steps(episode) == steps
        for key, values in loop.data.items():
            rows = steps if key in STATE_KEYS else steps - 1
            np.testing.assert_array_equal(fast[key][:rows, e], values[:rows, e], err_msg=key)


def test_a_strategy_without_a_kernel_plays_the_loop(montecarlo):
    """Only pairings where both strategies provide a kernel are fused; the rest play the loop
    (the NumPy strategy here is pure pursuit written with NumPy, tests/reference)."""
    from reference.numpy_strategies import NumpyPurePursuit

    d = NumpyPurePursuit.from_scenario(montecarlo)
    a = build_strategy("vo-evasion", "attackers", montecarlo)
    game = GameParams.from_scenario(montecarlo)
    assert fused.kernels(d, a, game) is None
    res = simulate(montecarlo, episodes=3, record=0, defenders=d)
    assert res.scenario.defenders.strategy.endswith(":NumpyPurePursuit")
    kernel = simulate(montecarlo.replace(**{"defenders.strategy": "pure-pursuit"}), episodes=3)
    pd.testing.assert_frame_equal(res.episodes, kernel.episodes, check_exact=False, atol=1e-9)


def test_the_fused_path_leaves_the_start_state_alone(montecarlo):
    """The kernel updates its state in place: on a copy, never on the caller's arrays."""
    from uavintercept.game import loop as sim
    from uavintercept.game.initial import initial_state

    params = GameParams.from_scenario(montecarlo)
    d = build_strategy("voronoi-defense", "defenders", montecarlo)
    a = build_strategy("vo-evasion", "attackers", montecarlo)
    state, rngs = initial_state(montecarlo, params, np.arange(4), 4, montecarlo.seed)
    before = [x.copy() for x in (state.defenders.pos, state.attackers.pos, state.time_s)]
    out = sim.rollout(params, d, a, state, rngs)
    assert out.final.done.all()
    for x, y in zip(before, (state.defenders.pos, state.attackers.pos, state.time_s), strict=True):
        np.testing.assert_array_equal(x, y)


def test_steps_played_is_the_longest_episode_whatever_the_window(montecarlo):
    from uavintercept.game import loop as sim
    from uavintercept.game.initial import initial_state

    params = GameParams.from_scenario(montecarlo)
    steps = []
    for fuse, on_step in ((False, None), (True, None), (True, lambda step, state: None)):
        d = build_strategy("voronoi-defense", "defenders", montecarlo)
        a = build_strategy("vo-evasion", "attackers", montecarlo)
        state, rngs = initial_state(montecarlo, params, np.arange(5), 5, montecarlo.seed)
        out = sim.rollout(params, d, a, state, rngs, None, on_step, fuse)
        steps.append(out.steps)
        assert out.steps == int(np.max(np.ceil(out.final.time_s / params.dt - 1e-6)))
    assert len(set(steps)) == 1


@pytest.mark.parametrize("threads", [1, 3, 8])
def test_any_number_of_threads_plays_the_same_episodes(montecarlo, monkeypatch, threads):
    """Threads share the batch out in segments and help each other: the tables never change.

    More threads than the machine's cores are asked for here: 3 threads split 7 episodes
    into uneven segments, 8 are cut to one thread per episode.
    """
    reference = simulate(montecarlo, episodes=7, record=0)
    monkeypatch.setattr(fused.numba, "get_num_threads", lambda: threads)
    again = simulate(montecarlo, episodes=7, record=0)
    for table in ("episodes", "attackers", "detections"):
        pd.testing.assert_frame_equal(getattr(again, table), getattr(reference, table))


def test_each_scratch_array_has_cache_lines_of_its_own(montecarlo):
    """A thread's scratch (here the Voronoi defence's, nested tuples of arrays) is copied onto
    cache lines of its own, with a free line on either side, values kept."""
    from uavintercept.game.fused import CACHE_LINE, on_own_lines
    from uavintercept.strategies.voronoi_defense import voronoi_scratch

    scratch = voronoi_scratch(GameParams.from_scenario(montecarlo), 5)
    moved = on_own_lines(scratch)
    assert type(moved) is type(scratch) and type(moved.cells) is type(scratch.cells)

    def leaves(x):
        return [y for v in x for y in leaves(v)] if isinstance(x, tuple) else [x]

    for a, b in zip(leaves(scratch), leaves(moved), strict=True):
        assert b.dtype == a.dtype and b.shape == a.shape and b.flags.c_contiguous
        np.testing.assert_array_equal(np.nan_to_num(b), np.nan_to_num(a))
        assert b.ctypes.data % CACHE_LINE == 0
        block = b.base
        assert b.ctypes.data - block.ctypes.data >= CACHE_LINE
        assert block.ctypes.data + block.nbytes - (b.ctypes.data + b.nbytes) >= CACHE_LINE


@pytest.mark.skipif(not hasattr(__import__("os"), "fork"), reason="needs fork")
def test_a_forked_child_plays_on_threads_of_its_own(montecarlo):
    """The worker threads are kept per process: a child forked after a run starts its own."""
    import multiprocessing

    before = simulate(montecarlo, episodes=4, record=0)  # the parent's pool exists now
    ctx = multiprocessing.get_context("fork")
    with ctx.Pool(1) as pool:
        child = pool.apply_async(_four_episodes, (montecarlo,)).get(timeout=60)
    pd.testing.assert_frame_equal(child, before.episodes)


def _four_episodes(scenario):
    return simulate(scenario, episodes=4, record=0).episodes


def test_simulations_from_several_threads_at_once_share_the_workers(montecarlo):
    """Two callers' tasks queue on the same worker threads and neither changes the other."""
    import threading

    reference = simulate(montecarlo, episodes=6, record=0).episodes
    results = [None, None]

    def run(k: int) -> None:
        results[k] = simulate(montecarlo, episodes=6, record=0).episodes

    callers = [threading.Thread(target=run, args=(k,)) for k in range(2)]
    for t in callers:
        t.start()
    for t in callers:
        t.join(timeout=120)
    for got in results:
        pd.testing.assert_frame_equal(got, reference)
