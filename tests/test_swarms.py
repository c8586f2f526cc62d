"""Swarm against swarm (SPEC 11): launches, even spreads, the assignment methods in the
defences and the ``saturation`` attackers, played by the fused driver and the Python loop
alike, and the swarm's outputs."""

from __future__ import annotations

import json

import numpy as np
import pandas as pd
import pytest

from uavintercept import load_scenario
from uavintercept.game.simulate import simulate

WAVES = [0.0, 40.0, 80.0, 120.0]


@pytest.fixture(scope="module")
def swarm():
    """8 defenders against 4 saturation attackers launched 40 s apart (a small swarm-8v4)."""
    return load_scenario("swarm-8v4").replace(**{"attackers.launch_s": WAVES})


@pytest.fixture(scope="module")
def evading(swarm):
    """The same against vo-evasion attackers (a pairing the quick suite compiles anyway: the
    saturation pairings' drivers compile in the slow part)."""
    return swarm.replace(**{"attackers.strategy": "vo-evasion"})


def _same(fast, loop) -> None:
    for table in ("episodes", "attackers", "detections"):
        pd.testing.assert_frame_equal(getattr(fast, table), getattr(loop, table))
    assert fast.trajectories.data.keys() == loop.trajectories.data.keys()
    for key, value in loop.trajectories.data.items():
        np.testing.assert_array_equal(fast.trajectories.data[key], value, err_msg=key)


@pytest.mark.parametrize(
    "attacker", ["vo-evasion", pytest.param("saturation", marks=pytest.mark.slow)]
)
@pytest.mark.parametrize("method", ["nearest", "hungarian", "matching"])
def test_the_fused_driver_plays_the_swarm_as_the_loop(swarm, method, attacker):
    s = swarm.replace(
        **{"defense.assignment": method, "t_max_s": 700.0, "attackers.strategy": attacker}
    )
    args = dict(episodes=5, record=[0, 3], batch_size=2)
    _same(simulate(s, fuse=True, **args), simulate(s, fuse=False, **args))


@pytest.mark.parametrize("method", ["nearest", "hungarian", "matching"])
def test_with_one_attacker_every_method_is_the_roles(method):
    """SPEC 11.3: with M = 1 the methods reduce to the roles of 10.1, bit for bit (the
    method's own record, ``defenders.matched``, and its columns aside)."""
    s = load_scenario("seed-montecarlo")
    roles = simulate(s, episodes=6, record=[0, 5])
    other = simulate(s.replace(**{"defense.assignment": method}), episodes=6, record=[0, 5])
    extra = ["matched_at_detection", "matched_max"]
    assert set(other.episodes.columns) - set(roles.episodes.columns) == set(extra)
    pd.testing.assert_frame_equal(other.episodes.drop(columns=extra), roles.episodes)
    pd.testing.assert_frame_equal(other.attackers, roles.attackers)
    for key, value in roles.trajectories.data.items():
        if key != "defenders.matched":
            np.testing.assert_array_equal(other.trajectories.data[key], value, err_msg=key)
    assert other.trajectories["defenders.matched"].any()  # the prediction is recorded


def test_attackers_enter_play_at_their_launch(evading):
    res = simulate(evading.replace(**{"t_max_s": 400.0}), episodes=3, record=[0, 1, 2])
    tr = res.trajectories
    active, time_s = tr["att_active"], tr["time_s"][:, 0]
    pos = tr["att_pos"]
    for j, launch in enumerate(WAVES):
        before = time_s < launch - 1e-9
        assert not active[before, :, j].any()
        k = int(np.argmax(~before))  # the first step at or after the launch
        assert active[k, :, j].all()
        assert np.array_equal(pos[: k + 1, :, j], np.repeat(pos[:1, :, j], k + 1, axis=0))
        assert not tr["tracked"][before, :, j].any()  # nothing sees it before
    assert res.attackers["launch_s"].tolist() == WAVES * 3
    assert (res.episodes["attackers_launched"] == 4).all()


def test_an_episode_waits_for_its_launches():
    """One attacker launched at 300 s and one at once, the first captured quickly (a
    defender beside it): the episode goes on until the second has played."""
    s = load_scenario("seed-montecarlo").replace(
        **{
            "attackers.count": 2,
            "attackers.launch_s": [0.0, 2000.0],
            "t_max_s": 1000.0,
            "protected_area.on_breach": "continue",
        }
    )
    res = simulate(s, episodes=2, record=0)
    assert (res.episodes["attackers_launched"] == 1).all()  # the time limit came first
    assert (res.episodes["outcome"] != "captured").all()
    late = res.attackers[res.attackers["attacker"] == 1]
    assert late["first_detection_by_defenders_s"].isna().all()
    assert (late["outcome"] == "timeout").all()


def test_an_even_spread_spaces_the_bearings_evenly(evading):
    swarm = evading
    res = simulate(swarm, episodes=5, record=0)
    bearing = res.attackers.pivot(index="episode", columns="attacker", values="start_bearing_deg")
    lo, hi = swarm.attackers.approach_bearing_deg
    frac = np.sort((bearing.to_numpy() - lo) / (hi - lo), axis=1)
    gaps = np.diff(frac, axis=1)
    np.testing.assert_allclose(gaps, 0.25, atol=1e-9)  # wrapped: one gap may straddle the end
    assert ((frac >= 0) & (frac <= 1)).all()
    first = frac[:, 0] % 0.25
    assert len(set(np.round(first, 9))) == 5  # one jitter per episode


@pytest.mark.slow
def test_saturation_attackers_arrive_together(swarm):
    """Unopposed (one defender loitering far away, that never comes near), launched 40 s
    apart, they breach within a few steps of the planned T*, the early ones on doglegs
    within the cap."""
    s = swarm.replace(
        **{
            "defenders.count": 1,
            "defenders.strategy": "pure-pursuit",
            "defenders.start_km": [[190.0, 10.0]],
            "defenders.sensor.range_km": 1.0,
            "defense.loiter_offset_km": 150.0,
        }
    )
    res = simulate(s, episodes=3, record=[0])
    arrive = res.episodes["saturation_arrival_s"].to_numpy()
    breach = res.attackers.pivot(index="episode", columns="attacker", values="breach_time_s")
    assert np.abs(breach.to_numpy() - arrive[:, None]).max() < 15.0
    offset = res.trajectories["attackers.offset"][:, 0]
    assert np.abs(offset).max() <= np.radians(s.saturation.max_offset_deg) + 1e-12
    assert (np.abs(offset[:, 0]) > 0.1).any() and not offset[:, 3].any()  # the last is late


def test_the_summary_gives_the_mean_breached_with_its_interval(tmp_path):
    from typer.testing import CliRunner

    from uavintercept.cli import app

    res = CliRunner().invoke(
        app, ["run", "swarm-32v16-waves", "--episodes", "4", "--out", str(tmp_path / "r")]
    )
    assert res.exit_code == 0, res.output
    assert "attackers breached per episode" in res.output
    summary = json.loads((tmp_path / "r" / "summary.json").read_text())
    ep = pd.read_parquet(tmp_path / "r" / "episodes.parquet")
    st = summary["attackers_breached"]
    assert st["mean"] == pytest.approx(ep["attackers_breached"].mean())
    half = 1.959963984540054 * ep["attackers_breached"].std(ddof=1) / np.sqrt(len(ep))
    assert st["ci95"] == pytest.approx([st["mean"] - half, st["mean"] + half])
    assert {"first_breach_s", "attackers_launched", "matched_at_detection"} <= set(ep.columns)


def test_the_snapshot_draws_the_assignment_of_a_swarm(evading):
    from uavintercept.viz.overlays import assignment_step
    from uavintercept.viz.snapshot import snapshot_figure
    from uavintercept.viz.style import legend_items

    s = evading.replace(**{"defense.assignment": "hungarian", "t_max_s": 500.0})
    traj = simulate(s, episodes=1, record=1).trajectories
    k = assignment_step(traj, 0)
    target, active = traj["defenders.target"][k, 0], traj["att_active"][k, 0]
    tracked = traj["tracked"][k, 0] & active  # hungarian: every tracked attacker gets one
    assert k is not None and {int(j) for j in target if j >= 0} == set(np.flatnonzero(tracked))
    fig = snapshot_figure(traj, s, 0)
    labels = legend_items(fig.axes[0])[1]
    assert any(lab.startswith("defender to its assigned attacker, t = ") for lab in labels)
    fig.canvas.draw()  # the map's legend (wrapped labels) ends left of the close-up and its axis
    assert len(fig.axes) == 3, "an attacker evaded: the close-up is drawn"
    box = fig.axes[1].get_legend().get_window_extent()
    assert box.x1 < fig.axes[2].get_tightbbox().x0
    one = simulate(load_scenario("seed-fig8"), record=1).trajectories
    assert assignment_step(one, 0) is None  # one attacker: no lines


@pytest.mark.slow
@pytest.mark.parametrize("method", ["hungarian", "matching"])
def test_pure_pursuit_plays_its_assignment_in_the_fused_driver_as_in_the_loop(evading, method):
    s = evading.replace(
        **{"defenders.strategy": "pure-pursuit", "defense.assignment": method, "t_max_s": 600.0}
    )
    args = dict(episodes=4, record=[0, 3], batch_size=2)
    fast, loop = simulate(s, fuse=True, **args), simulate(s, fuse=False, **args)
    _same(fast, loop)
    target = fast.trajectories["defenders.target"]
    assert (target >= 0).any() and "matched_at_detection" in fast.episodes
