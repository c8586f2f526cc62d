"""Whole engagements: determinism, batch-size independence, events and the detection log."""

from __future__ import annotations

import numpy as np
import pandas as pd
import pytest

from uavintercept import Outcome, simulate
from uavintercept.config.scenario import Scenario


def test_fig8_baseline_runs_to_an_end(fig8):
    r = simulate(fig8)
    row = r.episodes.iloc[0]
    assert row["outcome"] == "captured"  # (deterministic: the study's Fig. 8 case)
    assert row["first_detection_by_defenders_s"] > 0
    assert row["engagement_time_s"] == pytest.approx(
        row["end_time_s"] - row["first_detection_by_defenders_s"]
    )
    assert 0 < row["in_fan_time_s"] <= row["engagement_time_s"] + 1e-9
    assert r.trajectories is not None and r.trajectories.episodes.tolist() == [0]
    traj = r.trajectories
    k = traj.steps(0) - 1
    gap = np.linalg.norm(traj["def_pos"][k, 0] - traj["att_pos"][k, 0, 0], axis=1)
    assert gap.min() == pytest.approx(fig8.capture_radius_km, abs=1e-3)
    assert int(gap.argmin()) == row["capturing_defender"]


def test_same_seed_same_table(montecarlo):
    a = simulate(montecarlo, episodes=24, seed=5).episodes
    b = simulate(montecarlo, episodes=24, seed=5).episodes
    pd.testing.assert_frame_equal(a, b)
    c = simulate(montecarlo, episodes=24, seed=6).episodes
    assert not np.allclose(a["attacker_start_bearing_deg"], c["attacker_start_bearing_deg"])


@pytest.mark.parametrize("batch", [1, 7, 50])
def test_results_independent_of_batch_size(montecarlo, batch):
    ref = simulate(montecarlo, episodes=50, seed=3, batch_size=50, record=0).episodes
    got = simulate(montecarlo, episodes=50, seed=3, batch_size=batch, record=0).episodes
    pd.testing.assert_frame_equal(ref, got)


def test_chunked_episodes_equal_whole_run(montecarlo):
    whole = simulate(montecarlo, episodes=20, seed=9, record=0).episodes
    parts = [
        simulate(
            montecarlo, episodes=10, seed=9, first_episode=k, total_episodes=20, record=0
        ).episodes
        for k in (0, 10)
    ]
    pd.testing.assert_frame_equal(whole, pd.concat(parts, ignore_index=True))


def test_progress_and_recording_change_no_number(montecarlo):
    calls = []
    plain = simulate(montecarlo, episodes=12, seed=1, record=0).episodes
    noisy = simulate(
        montecarlo, episodes=12, seed=1, record=12, on_step=lambda d, t: calls.append(d)
    ).episodes
    pd.testing.assert_frame_equal(plain, noisy)
    assert calls


def test_stratified_bearings(montecarlo):
    ep = simulate(montecarlo, episodes=30, seed=2023, record=0).episodes
    beta = ep["attacker_start_bearing_deg"].to_numpy()
    k = np.arange(30)
    assert ((beta >= 15 + 60 * k / 30) & (beta < 15 + 60 * (k + 1) / 30)).all()


def test_timeout_and_breach(fig8):
    never = fig8.replace(t_max_s=50.0)
    row = simulate(never).episodes.iloc[0]
    assert row["outcome"] == "timeout" and row["end_time_s"] == pytest.approx(50.0)
    # defenders that cannot see: the attacker flies straight in and breaches
    blind = fig8.replace(**{"defenders.sensor": {"range_km": 0.01, "half_angle_deg": 1.0}})
    row = simulate(blind, defenders="pure-pursuit", attacker="direct").episodes.iloc[0]
    dist = np.hypot(180 - 40, 80 - 40) - 25
    assert row["outcome"] == "breached"
    assert row["end_time_s"] == pytest.approx(dist / 0.3063, abs=1e-6)


def test_breach_not_ending_play(fig8):
    blind = fig8.replace(
        **{
            "defenders.sensor": {"range_km": 0.01, "half_angle_deg": 1.0},
            "protected_area.on_breach": "ignore",
            "t_max_s": 600.0,
        }
    )
    r = simulate(blind, defenders="pure-pursuit", attacker="direct")
    assert r.episodes.iloc[0]["outcome"] == "timeout"
    assert r.attackers.iloc[0]["breach_time_s"] == pytest.approx(
        (np.hypot(140, 40) - 25) / 0.3063, abs=1e-6
    )


@pytest.mark.parametrize(
    ("starts", "outcome"),
    [
        ([[180, 80], [182, 82], [184, 84]], "captured"),  # a tight group: all three caught
        ([[180, 80], [150, 150], [60, 180]], "breached"),  # spread: one gets through
    ],
)
def test_several_attackers(fig8, starts, outcome):
    s = fig8.replace(**{"attackers.count": 3, "attackers.start_km": starts})
    r = simulate(s)
    assert len(r.attackers) == 3
    ep = r.episodes.iloc[0]
    att = r.attackers
    assert ep["outcome"] == outcome  # (deterministic)
    if outcome == "captured":
        assert (att["outcome"] == "captured").all()
        assert ep["end_time_s"] == pytest.approx(att["end_time_s"].max())
    else:  # the first breach ends the episode; the others are still running
        assert (att["outcome"] == "breached").sum() == 1
        assert set(att["outcome"]) == {"breached", "running"}


def test_outcome_codes():
    assert [o.label for o in Outcome] == ["running", "captured", "breached", "timeout"]


def test_detection_log_pairs(fig8):
    r = simulate(fig8)
    det = r.detections
    assert len(det) == 2 * 4 * 1
    first = det.loc[det.observer_team == "defenders", "first_seen_s"].min()
    assert first == r.episodes.iloc[0]["first_detection_by_defenders_s"]


def test_scenario_default_defender_starts_on_chord():
    s = Scenario.from_dict({"defenders": {"count": 4}, "attackers": {"start_km": [[180, 80]]}})
    r = simulate(s, record=1)
    start = r.trajectories["def_pos"][0, 0]
    expected = [[61.94, 48.68], [57.52, 53.10], [53.10, 57.52], [48.68, 61.94]]
    np.testing.assert_allclose(start, expected, atol=0.01)


def test_timeout_with_a_step_that_does_not_add_up(fig8):
    """dt = 0.1 s: the accumulated time falls short of t_max, yet the episode times out."""
    blind = fig8.replace(
        **{
            "defenders.sensor": {"range_km": 0.01, "half_angle_deg": 1.0},
            "attackers.sensor": {"range_km": 0.01, "half_angle_deg": 1.0},
            "protected_area.on_breach": "ignore",
            "dt_s": 0.1,
            "t_max_s": 2305.0,
        }
    )
    row = simulate(blind, defenders="pure-pursuit", attacker="direct", record=0).episodes.iloc[0]
    assert row["outcome"] == "timeout"
    assert row["end_time_s"] == pytest.approx(2305.0, abs=1e-6)


def test_a_breach_ends_the_step_for_everyone(fig8):
    """Two attackers: the first breach ends the episode at that instant (SPEC §0, 6(b))."""
    s = fig8.replace(
        **{
            "attackers.count": 2,
            "attackers.start_km": [[66.0, 40.0], [150, 150]],
            "defenders.sensor": {"range_km": 0.01, "half_angle_deg": 1.0},
        }
    )
    r = simulate(s, defenders="pure-pursuit", attacker="direct")
    ep = r.episodes.iloc[0]
    att = r.attackers
    assert ep["outcome"] == "breached"
    assert ep["end_time_s"] == pytest.approx(1.0 / 0.3063, abs=1e-6)  # 1 km from the edge
    assert list(att["outcome"]) == ["breached", "running"]
    t = r.trajectories
    k = t.steps(0) - 1
    assert t["time_s"][k, 0] == pytest.approx(ep["end_time_s"])
    moved = np.linalg.norm(t["att_pos"][k, 0, 1] - np.array([150.0, 150.0]))
    assert moved == pytest.approx(0.3063 * ep["end_time_s"], abs=1e-4)
