"""The ``vo-evasion`` attacker inside whole engagements."""

from __future__ import annotations

import numpy as np
import pandas as pd

from uavintercept import simulate


def test_without_detection_equals_direct(fig8):
    blind = fig8.replace(**{"attackers.sensor": {"range_km": 0.01, "half_angle_deg": 1.0}})
    a = simulate(blind, attacker="vo-evasion")
    b = simulate(blind, attacker="direct")
    assert np.isnan(a.episodes["first_detection_by_attacker_s"]).all()
    for key in ("att_pos", "att_heading", "def_pos"):
        np.testing.assert_array_equal(a.trajectories[key], b.trajectories[key])
    cols = list(b.episodes.columns)
    pd.testing.assert_frame_equal(a.episodes[cols], b.episodes[cols])


def test_disabled_evasion_equals_direct(montecarlo):
    off = montecarlo.replace(**{"evasion.enabled": False})
    a = simulate(off, episodes=8, attacker="vo-evasion", record=8)
    b = simulate(off, episodes=8, attacker="direct", record=8)
    np.testing.assert_array_equal(a.trajectories["att_pos"], b.trajectories["att_pos"])
    cols = list(b.episodes.columns)
    pd.testing.assert_frame_equal(a.episodes[cols], b.episodes[cols])


def test_fig8_evasion_turns_away_and_is_explained(fig8):
    r = simulate(fig8, attacker="vo-evasion")
    t = r.trajectories
    case = t["attackers.case"][:, 0, 0]
    threats = t["attackers.threats"][:, 0, 0]
    ep = r.episodes.iloc[0]
    assert ep["steps_threat_ge1"] > 0
    assert ep["first_evasion_s"] >= ep["first_detection_by_attacker_s"]
    evading = case >= 1
    assert (threats[evading].any(axis=1)).all()
    assert not threats[case == 0].any()
    # while evading, the wished heading differs from the bearing to O
    k = int(np.flatnonzero(evading)[0])
    to_o = np.arctan2(*(np.array(fig8.protected_area.center_km) - t["att_pos"][k, 0, 0])[::-1])
    assert abs(np.angle(np.exp(1j * (t["attackers.desired"][k, 0, 0] - to_o)))) > 1e-3
