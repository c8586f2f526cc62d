"""Several attackers end to end (issue 13, item 6; SPEC 10.1): on_breach, the per-attacker
table, the episode columns that combine the attackers, and their documentation."""

from __future__ import annotations

import re
from pathlib import Path

import numpy as np
import pytest

from uavintercept.game.simulate import simulate
from uavintercept.records.results import ATTACKER_COLUMNS, EPISODE_COLUMNS, OUTCOMES

SPREAD = [[180, 80], [150, 150], [60, 180]]  # seed-fig8 geometry: the defenders catch none
OUTPUTS = (Path(__file__).resolve().parents[1] / "docs" / "outputs.md").read_text()


@pytest.fixture(scope="module")
def three(request):
    from uavintercept.config.loading import load_scenario

    base = load_scenario("seed-fig8").replace(
        **{"attackers.count": 3, "attackers.start_km": SPREAD, "t_max_s": 900.0}
    )
    return {
        mode: simulate(base.replace(**{"protected_area.on_breach": mode}), record=0)
        for mode in ("end", "continue", "ignore")
    }


def test_continue_takes_the_breached_out_and_plays_on(three):
    end, cont = three["end"], three["continue"]
    assert set(end.attackers.outcome) == {"breached", "running"}  # the first breach ends it
    att = cont.attackers
    assert "running" not in set(att.outcome)
    ep = cont.episodes.iloc[0]
    assert ep.outcome == "breached" and ep.attackers_breached == (att.outcome == "breached").sum()
    # the episode lasts until its last attacker is out (or t_max_s), past the first breach
    gone = att.end_time_s.where(att.outcome != "timeout", 900.0)
    assert ep.end_time_s == pytest.approx(gone.max())
    assert ep.end_time_s > end.episodes.iloc[0].end_time_s
    first = att.loc[att.outcome == "breached", "breach_time_s"].min()
    assert first == pytest.approx(end.episodes.iloc[0].end_time_s)  # the same first breach


def test_ignore_logs_the_breach_and_keeps_the_attacker(three):
    att = three["ignore"].attackers
    assert "breached" not in set(att.outcome)
    # every attacker the defenders did not catch got through, and played on
    got_through = att.breach_time_s.notna()
    assert got_through.any() and (got_through | (att.outcome == "captured")).all()


def test_episode_columns_say_how_they_combine_the_attackers(three):
    for res in three.values():
        ep, att = res.episodes.iloc[0], res.attackers
        assert ep.in_fan_time_s == att.in_fan_time_s.max() <= ep.end_time_s + 1e-9
        assert ep.min_clearance_km == att.min_clearance_km.min()
        assert ep.first_detection_by_defenders_s == att.first_detection_by_defenders_s.min()
        j = int(att.first_detection_by_defenders_s.idxmin())
        assert ep.first_detector == att.first_detector.iloc[j]
        assert ep.attackers_captured == (att.outcome == "captured").sum()
        assert ep.attacker_start_bearing_deg == att.start_bearing_deg.iloc[0]
        caught = att.outcome == "captured"
        assert np.array_equal(att.interception_time_s.notna(), caught)
        if ep.outcome == "captured":
            assert ep.interception_time_s == att.interception_time_s.max() == ep.end_time_s
            last = att.interception_time_s.idxmax()
            assert ep.capturing_defender == att.capturing_defender.iloc[last]
        else:
            assert np.isnan(ep.interception_time_s) and ep.capturing_defender == -1


def test_every_column_and_outcome_is_documented(three):
    res = three["continue"]
    documented = set(re.findall(r"`([a-z_0-9]+)`", OUTPUTS))
    for table in (res.episodes, res.attackers, res.detections):
        missing = set(table.columns) - documented
        assert not missing, missing
    assert list(res.attackers.columns) == list(ATTACKER_COLUMNS)
    assert list(res.episodes.columns)[: len(EPISODE_COLUMNS)] == list(EPISODE_COLUMNS)
    for outcome in OUTCOMES:
        assert f"| `{outcome}` |" in OUTPUTS
