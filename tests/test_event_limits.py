"""Event resolution at its edges (issue 14): several attackers ending in one step, and steps
that overshoot ``t_max_s``."""

from __future__ import annotations

import math

import numpy as np
import pytest
from numba import njit

from uavintercept import Scenario, load_scenario, simulate
from uavintercept.config.options import OnBreach
from uavintercept.config.params import GameParams
from uavintercept.rules.capture.resolve import (
    BREACHED,
    CAPTURED,
    TIMEOUT,
    ResolveScratch,
    resolve_episode,
)
from uavintercept.state import EventLog, GameState, TeamState

IGNORE, END, CONTINUE = int(OnBreach.IGNORE), int(OnBreach.END), int(OnBreach.CONTINUE)

RUNNING = 0
CENTER, AREA_R, CAPTURE_R = np.array([0.0, 0.0]), 10.0, 1.0


def one_step(att0, att1, def0, def1, *, t=0.0, dt=1.0, t_max=100.0, on_breach=END, last=False):
    """Resolve one step of one episode: attackers (M, 2) and defenders (N, 2) before and
    after moving. Returns (the state at t + dt, the log)."""
    att0, att1 = np.asarray([att0], float), np.asarray([att1], float)
    def0, def1 = np.asarray([def0], float), np.asarray([def1], float)
    M, N = att0.shape[1], def0.shape[1]
    game = GameParams.from_scenario(load_scenario("seed-fig8"))._replace(
        center=CENTER, radius=AREA_R, capture_radius=CAPTURE_R, dt=dt, t_max=t_max,
        on_breach=on_breach,
    )  # fmt: skip
    d_active, a_active = np.ones((1, N), bool), np.ones((1, M), bool)
    before = GameState(
        TeamState(def0, np.zeros((1, N)), d_active),
        TeamState(att0, np.zeros((1, M)), a_active),
        np.array([t]),
        np.zeros(1, bool),
        np.zeros(1, np.int8),
    )
    log = EventLog.start(att0, CENTER, AREA_R)
    seen = np.zeros((1, N, M), bool)
    after = GameState(
        TeamState(np.empty_like(def0), np.empty((1, N)), d_active),
        TeamState(np.empty_like(att0), np.empty((1, M)), a_active.copy()),
        before.time_s.copy(),
        before.done.copy(),
        before.outcome.copy(),
    )
    _resolve(
        game, before, TeamState(def1, np.zeros((1, N)), d_active),
        TeamState(att1, np.zeros((1, M)), a_active), seen, log, after, last,
        ResolveScratch.empty(M),
    )  # fmt: skip
    return after, log


@njit(cache=True)
def _resolve(game, before, moved_d, moved_a, seen, log, after, last, scratch):
    for b in range(before.done.shape[0]):
        resolve_episode(b, game, before, moved_d, moved_a, seen, log, after, last, scratch)


# attacker 0 enters the protected area at s = 0.3; attacker 1 meets the defender at s ~ 1;
# attacker 2 is far from everything
ATT0 = [[13.0, 0.0], [100.0, 50.0], [200.0, 200.0]]
ATT1 = [[3.0, 0.0], [100.0, 40.0], [200.0, 201.0]]
DEF0, DEF1 = [[100.0, 60.0]], [[100.0, 41.0]]


def test_no_capture_after_the_breach_that_ends_the_episode():
    """The crash of issue 14: attacker 1's capture comes after attacker 0's breach in the same
    step; it was logged 'captured' at t = inf and the state became inf/NaN."""
    after, log = one_step(ATT0, ATT1, DEF0, DEF1)
    a_pos, active = after.attackers.pos, after.attackers.active
    time_s, done, outcome = after.time_s, after.done, after.outcome
    assert np.isfinite(a_pos).all() and np.isfinite(after.defenders.pos).all()
    assert time_s[0] == pytest.approx(0.3) and done[0] and outcome[0] == BREACHED
    assert log.outcome[0].tolist() == [BREACHED, RUNNING, RUNNING]
    assert log.end_s[0, 0] == pytest.approx(0.3) and np.isnan(log.end_s[0, 1:]).all()
    assert active[0].tolist() == [False, True, True]
    # everyone is interpolated to the breach: attacker 1 30% of its way
    np.testing.assert_allclose(a_pos[0, 1], [100.0, 47.0])


@pytest.mark.parametrize("on_breach", [IGNORE, CONTINUE])
def test_breach_that_does_not_end_play_lets_the_capture_happen(on_breach):
    after, log = one_step(ATT0, ATT1, DEF0, DEF1, on_breach=on_breach)
    a_pos, active, time_s, done = (
        after.attackers.pos,
        after.attackers.active,
        after.time_s,
        after.done,
    )
    assert np.isfinite(a_pos).all() and not done[0] and time_s[0] == 1.0
    assert log.outcome[0, 1] == CAPTURED and math.isfinite(log.end_s[0, 1])
    assert log.breach_s[0, 0] == pytest.approx(0.3)  # logged, not ending
    # IGNORE: the breached attacker plays on; CONTINUE: it leaves
    assert active[0].tolist() == [on_breach == IGNORE, False, True]


def test_nothing_happens_after_t_max():
    """A step from 99.5 s with t_max = 100 s: the breach at 99.8 s does not count; the
    episode times out at 100 s, everyone halfway along the step."""
    att0, att1 = [[13.0, 0.0]], [[3.0, 0.0]]  # breach at s = 0.3 of a step of 1 s
    after, log = one_step(att0, att1, [[50.0, 50.0]], [[50.0, 50.0]], t=99.75, t_max=100.0)
    a_pos, time_s, done, outcome = after.attackers.pos, after.time_s, after.done, after.outcome
    assert outcome[0] == TIMEOUT and done[0] and time_s[0] == 100.0
    assert log.outcome[0, 0] == TIMEOUT and np.isnan(log.breach_s[0, 0])
    np.testing.assert_allclose(a_pos[0, 0], [10.5, 0.0])  # 25% of the step played
    after, log = one_step(att0, att1, [[50.0, 50.0]], [[50.0, 50.0]], t=99.6, t_max=100.0)
    time_s, outcome = after.time_s, after.outcome
    assert outcome[0] == BREACHED and time_s[0] == pytest.approx(99.9)  # before t_max: counts


@pytest.mark.parametrize("fuse", [True, False])
def test_a_time_step_longer_than_t_max(fuse):
    """dt_s = 5000 with t_max_s = 3000 ended 'breached at 3289.65 s': now nothing after
    t_max counts."""
    sc = load_scenario("seed-montecarlo").replace(dt_s=5000.0, t_max_s=3000.0)
    ep = simulate(sc, episodes=3, record=0, fuse=fuse).episodes
    assert (ep.end_time_s <= 3000.0).all()
    assert set(ep.outcome) == {"timeout"} and (ep.end_time_s == 3000.0).all()


@pytest.mark.parametrize("fuse", [True, False])
def test_t_max_not_a_multiple_of_dt(fuse):
    sc = load_scenario("seed-montecarlo").replace(t_max_s=300.5)
    ep = simulate(sc, episodes=2, record=0, fuse=fuse).episodes
    assert (ep.end_time_s <= 300.5).all()
    assert ((ep.outcome != "timeout") | (ep.end_time_s == 300.5)).all()


THREE = {
    "attackers.count": 3,
    "attackers.start_radius_km": 60.0,
    "defenders.count": 3,
    "defenders.start_km": None,
    "t_max_s": 900.0,
}


@pytest.mark.parametrize(
    "defenders,attacker",
    [
        # slow: a driver of its own to compile; the quick case has the same three attackers
        pytest.param("area-reduction", "cell-centroid", marks=pytest.mark.slow),
        ("pierson", "direct"),
    ],
)
def test_three_attackers_end_to_end(defenders, attacker):
    """Several attackers ending in the same steps: finite tables on both paths, equal."""
    sc: Scenario = load_scenario("seed-montecarlo").replace(
        **THREE, **{"defenders.strategy": defenders, "attackers.strategy": attacker}
    )
    runs = [simulate(sc, episodes=24, seed=7, record=0, fuse=f) for f in (True, False)]
    for res in runs:
        att = res.attackers
        assert np.isfinite(res.episodes.end_time_s).all()
        assert not np.isinf(att.end_time_s).any()
        assert (att.end_time_s.dropna() <= 900.0).all()
    assert runs[0].attackers.equals(runs[1].attackers)


FOUND = {  # a random scenario on which 0.1.0 failed with OverflowError (episodes 2 and 8)
    "attackers.count": 3,
    "defenders.count": 4,
    "defenders.strategy": "pierson",
    "attackers.strategy": "direct",
    "defenders.start_km": None,
    "t_max_s": 1500.0,
    "dt_s": 5.0,
    "attackers.start_radius_km": 112.74364242708276,
    "protected_area.radius_km": 8.546330195085693,
    "capture_radius_km": 2.582768785532526,
}


@pytest.mark.parametrize("fuse", [True, False])
def test_the_scenario_that_crashed(fuse):
    """Issue 14's crash as found: with seed 819, in episodes 2 and 8 an attacker's capture
    came after another's breach in the same 5 s step; 0.1.0 logged it captured at t = inf and
    simulate failed with 'OverflowError: cannot convert float infinity to integer'."""
    sc = load_scenario("seed-montecarlo").replace(**FOUND)
    res = simulate(sc, episodes=24, seed=819, record=0, fuse=fuse)
    att = res.attackers
    assert not np.isinf(att.end_time_s).any() and np.isfinite(res.episodes.end_time_s).all()
    ep = res.episodes.set_index("episode")
    for k in (2, 8):
        assert ep.loc[k, "outcome"] == "breached"
        mine = att[att.episode == k]
        assert "running" in set(mine.outcome)  # the one whose capture came too late
        assert (mine.end_time_s.dropna() <= ep.loc[k, "end_time_s"]).all()
