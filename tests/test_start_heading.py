"""A defender that starts on its search anchor never begins with a turn of more than 90 deg
(SPEC 6(b), 4.4): its start heading aims at the first waypoint beyond the follower's reach."""

from __future__ import annotations

import numpy as np
import pytest

from uavintercept import load_scenario, simulate
from uavintercept.config.params import GameParams
from uavintercept.game.initial import initial_state
from uavintercept.game.loop import Stepper
from uavintercept.game.simulate import strategy_headings
from uavintercept.strategies import build_strategy

ROUNDED = [[61.94, 48.68], [57.52, 53.10], [53.10, 57.52], [48.68, 61.94]]  # the old presets
LAYOUTS = {
    "fig8": {},
    "rounded starts": {"defenders.start_km": ROUNDED},
    "two": {"defenders.count": 2},
    "three": {"defenders.count": 3},
    "five": {"defenders.count": 5},
    "six": {"defenders.count": 6},
    "wide sector": {"attackers.approach_bearing_deg": (5.0, 85.0)},
    "swath 30": {"search.swath_km": 30.0},
    "swath 20": {"search.swath_km": 20.0},
    "cross tracks": {"search.track_direction": "cross_threat_axis"},
    "dt 0.2, 25 deg/s": {"dt_s": 0.2, "defenders.max_turn_rate_deg_s": 25.0},
}


def _turn_deg(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    return np.degrees(np.abs(np.angle(np.exp(1j * (a - b)))))


@pytest.mark.parametrize("changes", LAYOUTS.values(), ids=LAYOUTS.keys())
def test_first_search_command_is_within_90_deg_of_the_start_heading(changes):
    scenario = load_scenario("seed-fig8").replace(**changes)
    params = GameParams.from_scenario(scenario)
    defense = build_strategy("voronoi-defense", "defenders", scenario)
    attack = build_strategy("vo-evasion", "attackers", scenario)
    state, rngs = initial_state(scenario, params, np.arange(1), 1, 0)
    state = strategy_headings(scenario, params, state, defense, attack)
    pos, heading = state.defenders.pos, state.defenders.heading
    anchors = defense.plan.anchors
    assert np.linalg.norm(pos[0] - anchors, axis=1).max() < 0.01  # starting on the anchors
    play = Stepper(params, defense, attack, state, rngs)
    view, _ = play.views()
    assert not view.tracked.any()  # the defenders search: the first command is the sweep's
    desired, memory = defense.act(params, view, play.mem_d)
    assert _turn_deg(desired, heading).max() <= 90.0
    # the aimed waypoint is beyond the reach radius (not a point the defender stands on)
    N = heading.shape[1]
    target = defense.plan.waypoints[np.arange(N), memory.progress.index[0]]
    reach = 1.5 * params.defenders.speed * params.dt
    assert (np.linalg.norm(target - pos[0], axis=1) >= reach).all()


@pytest.mark.parametrize("starts", [None, ROUNDED], ids=["exact starts", "rounded starts"])
def test_fig8_defenders_turn_less_than_90_deg_in_their_first_20_s(starts):
    """The old rule turned d0 by 162 deg (rounded starts) and d2 by 105 deg at the start."""
    scenario = load_scenario("seed-fig8").replace(t_max_s=20.0, **{"defenders.start_km": starts})
    heading = simulate(scenario, record=1).trajectories["def_heading"][:, 0]  # (T, N)
    turned = _turn_deg(heading[1:], heading[:-1]).sum(axis=0)
    assert turned.max() < 90.0, turned
