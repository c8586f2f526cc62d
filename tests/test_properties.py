"""Random valid scenarios (issue 14): random convex regions, team sizes, speeds, turn rates,
sensors and every strategy pairing run with finite outputs, agents inside the region, the turn
limit kept, time limits honoured and outcome columns that agree with each other.

Four pairings run by default (the fused path, the loop with each team's baselines); ``-m
slow`` runs the other pairings and 150 random scenarios of any pairing. Checks against the recording
allow its float32 rounding (``records.trajectory``: 1.5e-5 km, 1.2e-7 rad).
"""

from __future__ import annotations

import math
import warnings

import numpy as np
import pytest
from hypothesis import HealthCheck, assume, given, settings
from hypothesis import strategies as st

from uavintercept import Scenario, ScenarioError, simulate
from uavintercept.config.validation import edge_distances
from uavintercept.records.trajectory import Trajectories
from uavintercept.strategies import known_strategies

BUILT_IN = {k: v for k, v in known_strategies().items() if v.origin == "built-in"}
DEFENDERS = sorted(k for k, v in BUILT_IN.items() if v.team == "defenders")
ATTACKERS = sorted(k for k, v in BUILT_IN.items() if v.team == "attackers")
PAIRINGS = [(d, a) for d in DEFENDERS for a in ATTACKERS]
POS_TOL_KM = 1e-4  # inside the region, recorded in float32 (1.5e-5 km) with margin
TURN_TOL_RAD = 1e-5  # the turn limit, from float32 headings (2.4e-7 rad a difference)


def _inside(rng: np.random.Generator, vertices: np.ndarray, k: int, margin: float) -> list:
    """``k`` random points of the polygon at least ``margin`` km inside (rejection)."""
    lo, hi = vertices.min(axis=0), vertices.max(axis=0)
    out = []
    while len(out) < k:
        p = rng.uniform(lo, hi)
        if edge_distances(vertices, p[None, :]).min() > margin:
            out.append([round(float(p[0]), 3), round(float(p[1]), 3)])
    return out


@st.composite
def scenarios(draw, pairing=None):
    """A random valid scenario (a dict for ``Scenario.from_dict``) and its strategy pairing."""
    seed = draw(st.integers(0, 2**32 - 1))
    rng = np.random.default_rng(seed)
    k = draw(st.integers(3, 8))
    angles = np.sort(rng.uniform(0, 2 * math.pi, k))  # corners on an ellipse: convex, CCW
    gaps = np.diff(np.r_[angles, angles[0] + 2 * math.pi])
    assume(gaps.max() < 0.9 * math.pi and gaps.min() > 0.05)
    size = draw(st.floats(60, 300))
    stretch = draw(st.floats(0.5, 2.0))
    vertices = np.stack([size * np.cos(angles) * stretch, size * np.sin(angles)], axis=1)
    vertices += size * 2
    center = vertices.mean(axis=0)
    margin = float(edge_distances(vertices, center[None, :]).min())
    assume(margin > 10)
    radius = float(draw(st.floats(0.1, 0.4)) * margin)
    n = draw(st.integers(1, 5))
    m = draw(st.integers(1, 4))
    d_name, a_name = pairing or draw(st.sampled_from(PAIRINGS))
    cap = draw(st.floats(0.3, 3.0))

    def team(count: int, strategy: str) -> dict:
        turn = draw(st.one_of(st.floats(1.0, 40.0), st.just("inf")))
        return {
            "count": count,
            "speed_km_s": draw(st.floats(0.05, 0.6)),
            "max_turn_rate_deg_s": turn,
            "sensor": {
                "range_km": draw(st.floats(2.0, 60.0)),
                "half_angle_deg": draw(st.floats(5.0, 180.0)),
            },
            "start_km": _inside(rng, vertices, count, 1.0),
            "strategy": strategy,
        }

    data = {
        "name": "random",
        "seed": seed,
        "dt_s": draw(st.sampled_from([0.5, 1.0, 2.0, 5.0])),
        "t_max_s": draw(st.floats(20.0, 400.0)),
        "capture_radius_km": cap,
        "threat_radius_km": cap + draw(st.floats(0.5, 6.0)),
        "region": {"vertices_km": vertices.round(3).tolist()},
        "protected_area": {
            "center_km": center.round(3).tolist(),
            "radius_km": radius,
            "on_breach": draw(st.sampled_from(["end", "continue", "ignore"])),
        },
        "defenders": team(n, d_name),
        "attackers": team(m, a_name),
        "motion": {"boundary": draw(st.sampled_from(["clamp", "forbid"]))},
    }
    return data


def run(data: dict, episodes: int = 3):
    """Simulate (every episode recorded); None when the scenario is refused as unusable."""
    try:
        sc = Scenario.from_dict(data, "random")
    except ScenarioError:
        return None, None
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")  # (SPEC 10.2 kinematics warnings)
        try:
            res = simulate(sc, episodes=episodes, record=episodes)
        except ScenarioError:
            return sc, None  # a strategy refusing this geometry, with one line: not a crash
    return sc, res


def check_invariants(sc: Scenario, res) -> None:
    ep, att = res.episodes, res.attackers
    t_max = sc.t_max_s
    # finite outputs
    for col in ("end_time_s", "in_fan_time_s", "min_clearance_km"):
        assert np.isfinite(ep[col]).all(), col
    for col in att.columns:
        if att[col].dtype.kind == "f":
            assert not np.isinf(att[col]).any(), col
    assert (ep["end_time_s"] <= t_max + 1e-9).all() and (ep["end_time_s"] >= 0).all()
    # outcome columns agree
    assert set(ep["outcome"]) <= {"captured", "breached", "timeout"}
    assert set(att["outcome"]) <= {"captured", "breached", "timeout", "running"}
    for _, row in ep.iterrows():
        mine = att[att.episode == row.episode]
        outs = set(mine.outcome)
        if row.outcome == "captured":
            assert outs == {"captured"} and 0 <= row.capturing_defender < sc.defenders.count
        elif row.outcome == "breached":
            assert "breached" in outs and sc.protected_area.on_breach.label != "ignore"
        else:
            assert math.isclose(row.end_time_s, t_max, rel_tol=1e-9, abs_tol=1e-6)
            assert "breached" not in outs  # (a breach that does not end play: breached at the end)
            assert row.capturing_defender == -1
        if "running" in outs:  # (still in play when another's breach ended the episode)
            assert row.outcome == "breached" and sc.protected_area.on_breach.label == "end"
        ended = mine[mine.outcome.isin(["captured", "breached"])]
        assert (ended.end_time_s <= row.end_time_s + 1e-9).all()
        assert (mine[mine.outcome == "captured"].capturing_defender >= 0).all()
        assert mine.end_time_s[mine.outcome.isin(["running", "timeout"])].isna().all()
    # the recording: inside the region, turn limit kept
    traj = res.trajectories
    region = sc.region.as_array()
    for e in traj.episodes:
        one: Trajectories = traj.episode(int(e))
        for team, pos_key, head_key, act_key in (
            ("defenders", "def_pos", "def_heading", "def_active"),
            ("attackers", "att_pos", "att_heading", "att_active"),
        ):
            pos = one[pos_key][:, 0].astype(np.float64)  # (T, K, 2)
            assert np.isfinite(pos).all()
            dist = edge_distances(region, pos.reshape(-1, 2)).min(axis=1)
            assert dist.min() > -POS_TOL_KM, (team, dist.min())
            rate = getattr(sc, team).per_agent("max_turn_rate_deg_s")
            head = one[head_key][:, 0].astype(np.float64)
            active = one[act_key][:-1, 0]
            turn = np.abs(np.angle(np.exp(1j * np.diff(head, axis=0))))
            limit = rate * sc.dt_s + TURN_TOL_RAD
            assert (turn[active] <= np.broadcast_to(limit, turn.shape)[active]).all(), team


QUICK = {
    ("voronoi-defense", "vo-evasion"),
    ("pierson", "vo-evasion"),
    ("area-reduction", "cell-centroid"),
    ("pure-pursuit", "direct"),
}


@pytest.mark.parametrize(
    "pairing",
    [
        pytest.param(p, id=f"{p[0]}-vs-{p[1]}", marks=() if p in QUICK else pytest.mark.slow)
        for p in PAIRINGS
    ],
)
@settings(
    max_examples=1,
    deadline=None,
    derandomize=True,
    suppress_health_check=[HealthCheck.too_slow, HealthCheck.filter_too_much],
)
@given(data=st.data())
def test_every_pairing_keeps_the_invariants(pairing, data):
    sc, res = run(data.draw(scenarios(pairing)))
    assume(res is not None)
    check_invariants(sc, res)


@pytest.mark.slow
@settings(max_examples=150, deadline=None, suppress_health_check=list(HealthCheck))
@given(data=scenarios())
def test_random_scenarios_keep_the_invariants(data):
    sc, res = run(data, episodes=4)
    assume(res is not None)
    check_invariants(sc, res)
