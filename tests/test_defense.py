"""Voronoi defence in whole engagements: capture guarantees, dA/dt <= 0, roles, search."""

from __future__ import annotations

import math

import numpy as np
import pytest

from uavintercept import simulate
from uavintercept.config.options import GuardRule, RoleCode
from uavintercept.config.params import GameParams
from uavintercept.config.scenario import Scenario, ScenarioError
from uavintercept.game.initial import initial_state
from uavintercept.game.loop import rollout
from uavintercept.records.recorder import Recorder
from uavintercept.rules.voronoi.cell import MIN_EDGE_KM, area_rate, site_cell
from uavintercept.strategies import build_strategy

from reference.voronoi_oracle import random_convex_region, random_interior_points

SPEED = 0.3


def capture_study(region: np.ndarray, attacker: str, dt: float = 1.0, t_max: float = 4000.0):
    """Simple motion, breach disabled, every defender sees everything from t = 0."""
    c = region.mean(axis=0)
    inner = random_interior_points(np.random.default_rng(0), region, 5)
    sensor = {"range_km": 1e4, "half_angle_deg": 180.0}
    team = {"speed_km_s": SPEED, "max_turn_rate_deg_s": "inf", "sensor": sensor}
    return Scenario.from_dict(
        {
            "dt_s": dt,
            "t_max_s": t_max,
            "threat_radius_km": 5.0,
            "capture_radius_km": 1.0,
            "region": {"vertices_km": region.tolist()},
            "protected_area": {"center_km": c.tolist(), "radius_km": 1.0, "on_breach": "ignore"},
            "defenders": {
                "count": 4,
                **team,
                "start_km": inner[:4].tolist(),
                "strategy": "area-reduction",
            },
            "attackers": {"count": 1, **team, "start_km": inner[4:].tolist(), "strategy": attacker},
            "search": {"region": "whole", "anchors": "start_projected"},
        }
    )


def run_random_starts(scenario: Scenario, rng, episodes: int, record: bool = False):
    params = GameParams.from_scenario(scenario)
    state, rngs = initial_state(scenario, params, np.arange(episodes), episodes, 0)
    region = scenario.region.as_array()
    pts = np.stack([random_interior_points(rng, region, 5) for _ in range(episodes)])
    heading = rng.uniform(-np.pi, np.pi, (episodes, 5))
    state = state._replace(
        defenders=state.defenders._replace(pos=pts[:, :4].copy(), heading=heading[:, :4].copy()),
        attackers=state.attackers._replace(pos=pts[:, 4:].copy(), heading=heading[:, 4:].copy()),
    )
    d = build_strategy(scenario.defenders.strategy, "defenders", scenario)
    a = build_strategy(scenario.attackers.strategy, "attackers", scenario)
    rec = Recorder(np.arange(episodes), np.arange(episodes), d.record, a.record) if record else None
    out = rollout(params, d, a, state, rngs, rec)
    return out, (rec.result() if rec else None)


@pytest.mark.parametrize(
    "attacker",
    [
        # slow: the same guarantee as the quick case, against the slowest evader and against
        # a straight line (a driver of its own to compile)
        pytest.param("cell-centroid", marks=pytest.mark.slow),
        pytest.param("direct", marks=pytest.mark.slow),
        "vo-evasion",
    ],
)
def test_area_reduction_always_captures_with_simple_motion(attacker):
    rng = np.random.default_rng(42)
    captured = total = 0
    for _ in range(25):  # 25 random convex regions x 20 random starts = 500 episodes
        scenario = capture_study(random_convex_region(rng), attacker)
        out, _ = run_random_starts(scenario, rng, 20)
        captured += int((out.log.outcome == 1).sum())
        total += 20
    assert total == 500
    assert captured == total


def test_area_rate_never_positive_and_matches_finite_difference():
    rng = np.random.default_rng(7)
    worst, checked = -np.inf, 0
    for _ in range(6):
        scenario = capture_study(random_convex_region(rng), "cell-centroid", t_max=400.0)
        region = scenario.region.as_array()
        _, traj = run_random_starts(scenario, rng, 4, record=True)
        for e in range(4):
            for k in range(traj.steps(e) - 2):
                a = traj["att_pos"][k, e, 0].astype(float)
                d = traj["def_pos"][k, e].astype(float)
                u_a = SPEED * np.array(
                    [
                        np.cos(traj["att_heading"][k + 1, e, 0]),
                        np.sin(traj["att_heading"][k + 1, e, 0]),
                    ]
                )
                h = traj["def_heading"][k + 1, e].astype(float)
                u_d = SPEED * np.stack([np.cos(h), np.sin(h)], axis=1)
                _, _, _, _, length, mid = site_cell(a, d, np.ones(4, bool), region, MIN_EDGE_KM)
                rate = area_rate(a, d, u_a, u_d, length, mid)
                worst = max(worst, rate)
                checked += 1
                if k % 25 == 0:  # SPEC 2.2 against a central finite difference of the area
                    eps = 1e-5
                    areas = [
                        site_cell(
                            a + s * eps * u_a,
                            d + s * eps * u_d,
                            np.ones(4, bool),
                            region,
                            MIN_EDGE_KM,
                        )
                        for s in (1, -1)
                    ]
                    fd = (_area(*areas[0][:2]) - _area(*areas[1][:2])) / (2 * eps)
                    assert rate == pytest.approx(fd, rel=1e-4, abs=1e-6)
    assert checked > 500
    # float32 trajectories: headings carry ~1e-7 rad of rounding
    assert worst <= 1e-4


def _area(cell, n):
    x, y = cell[:n, 0], cell[:n, 1]
    return 0.5 * (np.dot(x, np.roll(y, -1)) - np.dot(y, np.roll(x, -1)))


@pytest.mark.slow  # quick cover: test_voronoi's area rate and test_area_rate_never_positive_...
def test_small_steps_never_grow_the_cell():
    rng = np.random.default_rng(3)
    growth = []
    for _ in range(3):
        scenario = capture_study(random_convex_region(rng), "cell-centroid", dt=0.05, t_max=150.0)
        _, traj = run_random_starts(scenario, rng, 3, record=True)
        area = traj["defenders.cell_area"][:, :, 0]
        for e in range(3):
            series = area[1 : traj.steps(e) - 1, e]
            series = series[np.isfinite(series)]
            growth.append(np.max(series[1:] / series[:-1] - 1))
    assert max(growth) <= 1e-6


def test_roles_follow_the_study(fig8):
    r = simulate(fig8, defenders="voronoi-defense", attacker="direct")
    t = r.trajectories
    role = t["defenders.role"][:, 0]
    k = int(np.flatnonzero(t["tracked"][:, 0, 0])[0])
    assert (role[:k] == RoleCode.SEARCH).all()
    hunter = int(r.episodes.iloc[0]["first_detector"])
    after = role[k : t.steps(0) - 1]
    assert (after[:, hunter] == RoleCode.AREA_REDUCTION).all()
    others = np.delete(after, hunter, axis=1)
    guard_like = np.isin(others, [RoleCode.DISTANCE_REDUCTION, RoleCode.OVERLAP_AREA_REDUCTION])
    assert (guard_like.sum(axis=1) == 1).all()  # exactly one guard each step
    assert ((others == RoleCode.PURSUIT) | guard_like).all()


def test_simple_guard_is_fixed(fig8):
    s = fig8.replace(
        **{"defense.guard_rule": "nearest_center_at_detection", "defense.guard_mode": "dr_only"}
    )
    t = simulate(s, attacker="direct").trajectories
    role = t["defenders.role"][:, 0]
    k = int(np.flatnonzero(t["tracked"][:, 0, 0])[0])
    guards = {
        int(np.flatnonzero(row == RoleCode.DISTANCE_REDUCTION)[0])
        for row in role[k : t.steps(0) - 1]
    }
    assert len(guards) == 1


def test_switching_mode_uses_ar_far_from_the_area(fig8):
    s = fig8.replace(**{"defense.guard_mode": "switching", "defense.guard_band_km": 1.0})
    t = simulate(s, attacker="direct").trajectories
    role = t["defenders.role"][:, 0]
    k = int(np.flatnonzero(t["tracked"][:, 0, 0])[0])
    # just after detection the cell is far from E (clearance >> 1 km): nobody uses DR
    early = role[k : k + 20]
    assert not (early == RoleCode.DISTANCE_REDUCTION).any()
    assert ((early == RoleCode.AREA_REDUCTION).sum(axis=1) == 2).all()  # hunter and guard


def test_several_attackers_get_hunters_and_guards(fig8):
    s = fig8.replace(
        **{
            "attackers.count": 2,
            "attackers.start_km": [[180, 80], [150, 160]],
            "defenders.count": 6,
            "defenders.start_km": None,
        }
    )
    r = simulate(s, attacker="direct")
    assert set(r.attackers["outcome"]) <= {"captured", "breached", "running"}
    role = r.trajectories["defenders.role"][:, 0]
    assert (role == RoleCode.AREA_REDUCTION).any()


def test_search_covers_each_piece(fig8):
    """With no attacker in sight, the fans sweep >= 99% of every piece in one cycle."""
    from uavintercept.rules.search.plan import SearchPlan

    plan = SearchPlan.from_scenario(fig8)
    assert (plan.coverage >= 0.99).all()
    blind = fig8.replace(
        **{
            "attackers.start_km": [[199.0, 1.0]],
            "attackers.speed_km_s": 1e-6,
            "attackers.sensor": {"range_km": 0.01, "half_angle_deg": 1.0},
            "t_max_s": 2600.0,
        }
    )
    t = simulate(blind, defenders="voronoi-defense", attacker="direct").trajectories
    pos, heading = t["def_pos"][:, 0].astype(float), t["def_heading"][:, 0].astype(float)
    R, psi = fig8.defenders.sensor.range_km, np.radians(fig8.defenders.sensor.half_angle_deg)
    for i, piece in enumerate(plan.pieces):
        grid = _grid(piece, 2.0)
        seen = np.zeros(len(grid), bool)
        for k in range(0, len(pos)):
            rel = grid - pos[k, i]
            dist = np.hypot(rel[:, 0], rel[:, 1])
            off = np.angle(np.exp(1j * (np.arctan2(rel[:, 1], rel[:, 0]) - heading[k, i])))
            seen |= (dist <= R) & (np.abs(off) <= psi)
        assert seen.mean() >= 0.99, (i, seen.mean())


def _grid(poly: np.ndarray, step: float) -> np.ndarray:
    lo, hi = poly.min(axis=0), poly.max(axis=0)
    xs, ys = np.meshgrid(np.arange(lo[0], hi[0], step), np.arange(lo[1], hi[1], step))
    pts = np.stack([xs.ravel(), ys.ravel()], axis=1)
    e = np.roll(poly, -1, axis=0) - poly
    rel = pts[:, None, :] - poly[None]
    inside = (e[None, :, 0] * rel[..., 1] - e[None, :, 1] * rel[..., 0] >= 0).all(axis=1)
    return pts[inside]


BAD_SEARCH = [
    ({"search.area_shares": [4000.0] * 4}, "search.area_shares add up to 16000 km^2"),
    (
        {
            "search.anchors": "start",
            "defenders.start_km": [[70, 60], [57.52, 53.1], [53.1, 57.52], [48.68, 61.94]],
        },
        'defenders.start_km (search.anchors = "start"): anchor 0',
    ),
    ({"search.region": "whole"}, "the chord anchors"),
    (
        {"search.region": "polygon", "search.polygon_km": [[0, 0], [10, 0], [20, 0]]},
        "search.polygon_km is degenerate",
    ),
    ({"search.swath_km": 0.0}, "search.swath_km"),
    ({"search.swath_km": -3.0}, "search.swath_km"),
]


@pytest.mark.parametrize(("changes", "expected"), BAD_SEARCH)
def test_bad_search_settings_name_the_field(fig8, changes, expected):
    with pytest.raises(ScenarioError) as info:
        simulate(fig8.replace(**changes))
    assert expected in str(info.value)
    assert "\n" not in str(info.value)


def test_projected_starts_and_given_areas_work(fig8):
    from uavintercept.rules.search.partition import polygon_area
    from uavintercept.rules.search.plan import SearchPlan

    starts = [[70, 60], [57.5, 53.1], [53.1, 57.5], [48.7, 61.9]]
    s = fig8.replace(**{"search.anchors": "start_projected", "defenders.start_km": starts})
    plan = SearchPlan.from_scenario(s)
    total = polygon_area(plan.region)
    np.testing.assert_allclose([polygon_area(p) for p in plan.pieces], total / 4, rtol=1e-9)
    shares = [0.4 * total, 0.2 * total, 0.2 * total, 0.2 * total]
    pieces = SearchPlan.from_scenario(fig8.replace(**{"search.area_shares": shares})).pieces
    np.testing.assert_allclose([polygon_area(p) for p in pieces], shares, rtol=1e-9)


def plain_nearest_guard(free, pos, qx, qy, previous, hysteresis):
    """pick_guard's nearest-point rule with a hypot for every free defender."""
    best, best_d, g_d = -1, np.inf, np.inf
    for i in range(len(free)):
        if free[i]:
            d = math.hypot(pos[i, 0] - qx, pos[i, 1] - qy)
            if i == previous:
                g_d = d
            if d < best_d:
                best, best_d = i, d
    if previous >= 0 and free[previous] and g_d <= best_d + hysteresis:
        return previous
    return best


def test_pick_guard_is_the_plain_nearest_rule_with_hysteresis():
    from uavintercept.rules.defense import guards

    rng = np.random.default_rng(3)
    checked = 0
    for trial in range(3000):
        n = int(rng.integers(1, 7))
        q = rng.uniform(-50, 50, 2)
        if trial % 3 == 0:  # exact and near ties: the same distance along other directions
            r = rng.uniform(0.1, 30.0)
            ang = rng.uniform(-math.pi, math.pi, n)
            pos = q + r * np.stack([np.cos(ang), np.sin(ang)], axis=1)
            pos[rng.random(n) < 0.3] = q + [3.0, 4.0]  # hypot exactly 5 ...
            pos[rng.random(n) < 0.3] = q + [5.0, 0.0]  # ... along another axis
        else:
            pos = rng.uniform(-60, 60, (n, 2))
        free = rng.random(n) < 0.8
        previous = int(rng.integers(-1, n))
        hysteresis = float(rng.choice([0.0, 1e-15, 0.5]))
        critical = np.array([[q]])
        got = guards.pick_guard(
            0, 0, int(GuardRule.NEAREST_CRITICAL_POINT), free, pos[None], np.zeros((1, 1, 2)),
            np.zeros(2), critical, np.zeros((1, 1, n, 2)), np.zeros((1, 1, n)),
            np.full((1, 1), -1), np.full((1, 1), previous), hysteresis,
        )  # fmt: skip
        assert got == plain_nearest_guard(free, pos, q[0], q[1], previous, hysteresis)
        checked += 1
    assert checked == 3000
