"""The hj strategies' kernels against their NumPy reference (``tests/reference/hj_decide.py``),
on a random table and random views: each kernel through ``StrategyBase.act`` (its batch
runner), no JAX needed. The finisher's test is slow (its batch runner compiles apart)."""

from __future__ import annotations

import numpy as np
import pytest

from uavintercept.config.loading import load_scenario
from uavintercept.config.params import GameParams
from uavintercept.hj import kernels as hk
from uavintercept.hj.evasion import HJEvasion
from uavintercept.hj.finisher import HJVoronoiDefense
from uavintercept.hj.spec import GridSpec, Kinematics, SolveSpec
from uavintercept.hj.strategies import HJPursuit
from uavintercept.hj.table import ValueTable
from uavintercept.state import AttackerView, DefenderView, GameState, TeamState
from uavintercept.strategies.voronoi_defense import VoronoiDefense

from reference.hj_decide import evasion_numpy, pursuit_numpy

STUDY = Kinematics(0.3063, 0.3063, 5.0, 5.0, 1.0)


def random_table(rng, shape=(13, 13, 12), box=8.0) -> ValueTable:
    """A table of random fields (values of a few km, so that some are held, V < -res)."""
    s = SolveSpec(STUDY, horizon_s=5.0, grid=GridSpec(shape, box))
    data = (3.0 * rng.normal(size=(*shape, 8))).astype(np.float32)
    return ValueTable(s, {"hj-reachability": "x"}, 0.0, data, np.zeros(2), np.zeros(2))


@pytest.fixture(scope="module")
def play_scenario():
    """seed-montecarlo with three attackers and one agile defender (per-agent turn steps)."""
    return load_scenario("seed-montecarlo").replace(
        **{"attackers.count": 3, "defenders.max_turn_rate_deg_s": [5.0, 5.0, 25.0, 5.0]}
    )


def random_defender_view(rng, B, N, M) -> DefenderView:
    """Defenders and tracks near (100, 100) km (in the region, within a few table boxes)."""
    own = TeamState(rng.uniform(92, 108, (B, N, 2)), rng.uniform(-4, 4, (B, N)),
                    rng.random((B, N)) < 0.85)  # fmt: skip
    tracked = rng.random((B, M)) < 0.7
    tracked[: B // 2, 0] = True
    tracked[-3:] = False  # (three episodes searching)
    first = np.where(tracked, rng.integers(0, N, (B, M)), -1)
    return DefenderView(
        own, np.full((B, N, 3), np.nan), rng.uniform(0, 500, B), np.zeros(B, np.bool_),
        tracked, rng.uniform(92, 108, (B, M, 2)), rng.uniform(-4, 4, (B, M)), first,
        np.zeros((B, N, M), np.bool_), *network_pictures(tracked, N),
    )  # fmt: skip


def network_pictures(tracked: np.ndarray, N: int) -> tuple:
    """The own-picture fields of a view with perfect links (each picture the network's)."""
    B, M = tracked.shape
    return (np.repeat(tracked[:, None], N, 1), np.zeros((B, N, M, 2)), np.zeros((B, N, M, 2)),
            np.zeros((B, N, M, 2, 2)), np.ones(B, np.bool_))  # fmt: skip


def with_own_pictures(rng, view: DefenderView) -> DefenderView:
    """``view`` under limited links (SPEC 12.3): each defender its own picture, defenders 2
    and 3 sharing one; in four episodes no picture holds an attacker, in four more defender 0
    has heard of none."""
    B, N, M = view.own_tracked.shape
    tracked = rng.random((B, N, M)) < 0.6
    pos, vel = rng.uniform(92, 108, (B, N, M, 2)), rng.normal(0.0, 0.3, (B, N, M, 2))
    for a in (tracked, pos, vel):
        a[:, 3] = a[:, 2]
    tracked[:4], tracked[4:8, 0] = False, False
    return view._replace(own_tracked=tracked, own_target_pos=pos, own_target_vel=vel,
                         pictures_shared=np.zeros(B, np.bool_))  # fmt: skip


def picture_reference(table, game, view, i):
    """``pursuit_numpy`` for defender ``i`` on its own picture: (heading, mode, target, value)
    (B,) each, and whether its picture holds an attacker (B,)."""
    tr, tp, vel = view.own_tracked[:, i], view.own_target_pos[:, i], view.own_target_vel[:, i]
    engaged = tr.any(axis=1)
    play = np.zeros(view.own.active.shape, np.bool_)
    play[:, i] = engaged & view.own.active[:, i]
    th = np.arctan2(vel[..., 1], vel[..., 0])
    ref = pursuit_numpy(table, view.own.pos, view.own.heading, play, tp, th, tr,
                        game.defenders.turn_step)  # fmt: skip
    return tuple(r[:, i] for r in ref), engaged


def start_of(view_d: DefenderView, M: int) -> GameState:
    B = view_d.time_s.shape[0]
    attackers = TeamState(np.zeros((B, M, 2)), np.zeros((B, M)), np.ones((B, M), np.bool_))
    return GameState(view_d.own, attackers, view_d.time_s, view_d.done, np.zeros(B, np.int8))


def rngs_for(B: int):
    return [np.random.default_rng(b) for b in range(B)]


def test_pursuit_kernel_matches_the_numpy_reference(play_scenario):
    rng = np.random.default_rng(7)
    table = random_table(rng)
    game = GameParams.from_scenario(play_scenario)
    B, N, M = 40, 4, 3
    view = random_defender_view(rng, B, N, M)
    strategy = HJPursuit.for_table(play_scenario, table)
    memory = strategy.init_memory(game, start_of(view, M), rngs_for(B))
    heading, memory = strategy.act(game, view, memory)
    engaged = view.tracked.any(axis=1)
    play = engaged[:, None] & view.own.active
    ref = pursuit_numpy(table, view.own.pos, view.own.heading, play, view.target_pos,
                        view.target_heading, view.tracked, game.defenders.turn_step)  # fmt: skip
    e = engaged
    np.testing.assert_allclose(heading[e], ref[0][e], atol=1e-9)
    for got, want in zip((memory.hj_mode, memory.target, memory.value), ref[1:], strict=True):
        np.testing.assert_allclose(got[e], want[e], atol=1e-9)
    assert set(np.unique(memory.hj_mode[e])) == {0, 1, 2, 3}  # idle (inactive), chase, both
    held = np.nanmin(np.where(play, ref[3], np.inf), axis=1) < -table.spec.grid.resolution_km
    np.testing.assert_array_equal(memory.first_inside_s, np.where(held, view.time_s, np.nan))
    assert held.any() and not held.all()
    np.testing.assert_array_equal(memory.engaged, engaged)
    # the searching episodes fly voronoi-defense's search, exactly
    search = VoronoiDefense.from_scenario(play_scenario)
    want, _ = search.act(game, view, search.init_memory(game, start_of(view, M), rngs_for(B)))
    np.testing.assert_array_equal(heading[~e], want[~e])
    assert (memory.hj_mode[~e] == 0).all() and (memory.target[~e] == -1).all()


def test_pursuit_on_own_pictures_is_each_defender_on_its_own(play_scenario):
    """Limited links (SPEC 12.3): each defender plays the optimal pursuit on the attackers its
    own picture tracks, and one whose picture holds none flies the search."""
    rng = np.random.default_rng(11)
    table = random_table(rng)
    game = GameParams.from_scenario(play_scenario)
    B, N, M = 40, 4, 3
    view = with_own_pictures(rng, random_defender_view(rng, B, N, M))
    strategy = HJPursuit.for_table(play_scenario, table)
    heading, memory = strategy.act(game, view, strategy.init_memory(game, start_of(view, M),
                                                                     rngs_for(B)))  # fmt: skip
    search = VoronoiDefense.from_scenario(play_scenario)
    nothing = view._replace(tracked=np.zeros((B, M), np.bool_), pictures_shared=np.ones(B, bool))
    wander, _ = search.act(game, nothing, search.init_memory(game, start_of(view, M), rngs_for(B)))
    lowest = np.full(B, np.inf)
    for i in range(N):
        ref, e = picture_reference(table, game, view, i)
        assert e.any() and not e.all()
        np.testing.assert_allclose(heading[e, i], ref[0][e], atol=1e-9)
        got = (memory.hj_mode[:, i], memory.target[:, i], memory.value[:, i])
        for g, w in zip(got, ref[1:], strict=True):
            np.testing.assert_allclose(g[e], w[e], atol=1e-9)
        np.testing.assert_array_equal(heading[~e, i], wander[~e, i])
        assert (memory.hj_mode[~e, i] == 0).all() and (memory.target[~e, i] == -1).all()
        lowest = np.fmin(lowest, np.where(e, ref[3], np.inf))
    held = lowest < -table.spec.grid.resolution_km
    assert held.any() and not held.all()
    np.testing.assert_array_equal(memory.first_inside_s, np.where(held, view.time_s, np.nan))
    np.testing.assert_array_equal(memory.engaged, view.own_tracked.any(axis=(1, 2)))


def test_evasion_kernel_matches_the_numpy_reference(play_scenario):
    rng = np.random.default_rng(11)
    table = random_table(rng)
    game = GameParams.from_scenario(play_scenario)
    B, M, N = 40, 3, 4
    own = TeamState(rng.uniform(-9, 9, (B, M, 2)), rng.uniform(-4, 4, (B, M)),
                    rng.random((B, M)) < 0.9)  # fmt: skip
    done = np.zeros(B, np.bool_)
    done[-2:] = True
    known = rng.random((B, M, N)) < 0.6
    view = AttackerView(
        own, np.full((B, M, 3), np.nan), np.zeros(B), done, known,
        rng.uniform(-9, 9, (B, M, N, 2)), rng.uniform(-4, 4, (B, M, N)),
        np.full((B, M, N, 3), np.nan), np.zeros((B, M, N), np.bool_),
    )  # fmt: skip
    strategy = HJEvasion(table=table, margin_km=0.5)
    start = GameState(TeamState(np.zeros((B, N, 2)), np.zeros((B, N)), np.ones((B, N), bool)),
                      own, view.time_s, done, np.zeros(B, np.int8))  # fmt: skip
    memory = strategy.init_memory(game, start, rngs_for(B))
    heading, memory = strategy.act(game, view, memory)
    ref = evasion_numpy(table, own.pos, own.heading, own.active, view.threat_pos,
                        view.threat_heading, known, game.center, 0.5,
                        game.attackers.turn_step)  # fmt: skip
    run = ~done
    np.testing.assert_allclose(heading[run], ref[0][run], atol=1e-9)
    for got, want in zip((memory.hj_mode, memory.threat, memory.value), ref[1:], strict=True):
        np.testing.assert_allclose(got[run], want[run], atol=1e-9)
    assert (memory.threat[run] >= 0).any() and (memory.threat[run] < 0).any()
    np.testing.assert_array_equal(memory.evasion_steps, (ref[2] >= 0).any(axis=1) & run)
    np.testing.assert_array_equal(heading[done], own.heading[done])  # (ended: not decided)
    assert HJEvasion(table=table).margin(game) == pytest.approx(4 * 0.3063 * game.dt)
    with pytest.raises(ValueError, match=r"margin_km: a distance >= 0 in km"):
        HJEvasion(table=table, margin_km=-1.0)


@pytest.mark.slow  # (compiles hj-voronoi's batch runner: about 7 s, cold)
def test_finisher_is_voronoi_defense_but_inside_the_capture_set(play_scenario):
    rng = np.random.default_rng(5)
    table = random_table(rng)
    game = GameParams.from_scenario(play_scenario)
    B, N, M = 40, 4, 3
    view = random_defender_view(rng, B, N, M)
    strategy = HJVoronoiDefense.for_table(play_scenario, table)
    memory = strategy.init_memory(game, start_of(view, M), rngs_for(B))
    heading, memory = strategy.act(game, view, memory)
    defence = strategy.voronoi
    want, vmem = defence.act(game, view, defence.init_memory(game, start_of(view, M), rngs_for(B)))
    engaged = view.tracked.any(axis=1)
    play = engaged[:, None] & view.own.active
    ref = pursuit_numpy(table, view.own.pos, view.own.heading, play, view.target_pos,
                        view.target_heading, view.tracked, game.defenders.turn_step)  # fmt: skip
    finish = ref[1] == hk.MODE_INSIDE
    assert finish.any() and (~finish & play).any()
    np.testing.assert_allclose(heading, np.where(finish, ref[0], want), atol=1e-9)
    np.testing.assert_array_equal(memory.hj_mode, np.where(finish, 3, 0))
    for key in ("role", "target", "cell_area"):
        np.testing.assert_array_equal(getattr(memory, key), getattr(vmem, key))
    held = np.nanmin(np.where(play, ref[3], np.inf), axis=1) < -table.spec.grid.resolution_km
    np.testing.assert_array_equal(memory.first_inside_s, np.where(held, view.time_s, np.nan))


@pytest.mark.slow  # (compiles hj-voronoi's batch runner)
def test_finisher_on_own_pictures_judges_each_capture_set_on_its_own(play_scenario):
    """Limited links (SPEC 12.3): the defence planned on each picture, and a defender finishes
    where its own picture puts its target in its capture set."""
    rng = np.random.default_rng(13)
    table = random_table(rng)
    game = GameParams.from_scenario(play_scenario)
    B, N, M = 40, 4, 3
    view = with_own_pictures(rng, random_defender_view(rng, B, N, M))
    strategy = HJVoronoiDefense.for_table(play_scenario, table)
    memory = strategy.init_memory(game, start_of(view, M), rngs_for(B))
    heading, memory = strategy.act(game, view, memory)
    defence = strategy.voronoi
    want, vmem = defence.act(game, view, defence.init_memory(game, start_of(view, M), rngs_for(B)))
    finished = np.zeros((B, N), np.bool_)
    for i in range(N):
        ref, _ = picture_reference(table, game, view, i)
        finish = (ref[1] == hk.MODE_INSIDE) & vmem.engaged
        finished[:, i] = finish
        np.testing.assert_allclose(heading[:, i], np.where(finish, ref[0], want[:, i]), atol=1e-9)
    assert finished.any() and (~finished & view.own.active).any()
    np.testing.assert_array_equal(memory.hj_mode, np.where(finished, 3, 0))
    for key in ("role", "target", "cell_area"):
        np.testing.assert_array_equal(getattr(memory, key), getattr(vmem, key))
