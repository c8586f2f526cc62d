"""Scenario loading, TOML round trip and validation messages."""

from __future__ import annotations

import pytest

from uavintercept.config.loading import load_scenario, preset_names
from uavintercept.config.scenario import Scenario, ScenarioError

ISSUE_TOML = """
name = "seed-fig8"
seed = 0
dt_s = 1.0
t_max_s = 3000.0
threat_radius_km = 5.0
capture_radius_km = 1.0
[region]
vertices_km = [[0, 0], [200, 0], [200, 200], [0, 200]]
[protected_area]
center_km = [40, 40]
radius_km = 25
[defenders]
count = 4
speed_km_s = 0.3063
max_turn_rate_deg_s = 5.0
sensor = { range_km = 20.0, half_angle_deg = 60.0 }
start_km = [[61.94, 48.68], [57.52, 53.10], [53.10, 57.52], [48.68, 61.94]]
start_heading_deg = [45, 45, 45, 45]
strategy = "pure-pursuit"
[attackers]
count = 1
speed_km_s = 0.3063
max_turn_rate_deg_s = 5.0
sensor = { range_km = 20.0, half_angle_deg = 60.0 }
start_km = [[180, 80]]
strategy = "direct"
"""


def test_issue_layout_loads_and_matches_preset(fig8):
    s = Scenario.from_toml(ISSUE_TOML)
    assert s.defenders.count == 4 and s.attackers.start_km == [(180.0, 80.0)]
    assert s.defenders.strategy == "pure-pursuit" and s.attackers.strategy == "direct"
    # the preset is the same case with the study's strategies, headings from the search and
    # the defenders on the exact SPEC 4.2 anchors (the issue's layout rounds them to 10 m)
    same = s.replace(
        **{
            "defenders.start_km": None,
            "defenders.strategy": "voronoi-defense",
            "attackers.strategy": "vo-evasion",
            "defenders.start_heading_deg": None,
        }
    )
    assert same == fig8


@pytest.mark.parametrize("name", preset_names())
def test_presets_round_trip_exactly(name):
    s = load_scenario(name)
    assert Scenario.from_toml(s.to_toml()) == s
    assert Scenario.from_toml(s.to_toml()).to_toml() == s.to_toml()


def test_presets_exist():
    assert {"seed-fig8", "seed-montecarlo"} <= set(preset_names())


def test_inf_turn_rate_allowed():
    s = Scenario.from_toml(
        ISSUE_TOML.replace("max_turn_rate_deg_s = 5.0", 'max_turn_rate_deg_s = "inf"', 1)
    )
    assert s.defenders.max_turn_rate_deg_s == "inf"


BAD = [
    ("name = [", "not valid TOML"),
    ("bogus = 1", "unknown key 'bogus'"),
    ("[defenders]\nspeeed_km_s = 1", "unknown key 'defenders.speeed_km_s'"),
    ("[region]\nvertices_km = [[0,0],[200,0],[100,50],[200,200],[0,200]]", "is not convex"),
    ("[region]\nvertices_km = [[0,0],[0,200],[200,200],[200,0]]", "counter-clockwise"),
    ("[protected_area]\ncenter_km = [10, 10]\nradius_km = 25", "not inside the region"),
    ("[attackers]\nstart_km = [[250, 80]]", "attackers.start_km[0]"),
    ("[defenders]\nstart_km = [[-5, 0]]\ncount = 1", "defenders.start_km[0]"),
    ("[defenders]\nspeed_km_s = 0", "speed"),
    ("[defenders]\nspeed_km_s = -1", "speed"),
    ("dt_s = 0", "dt_s"),
    ("dt_s = -1", "dt_s"),
    ("capture_radius_km = 0", "capture_radius_km"),
    ("threat_radius_km = -1", "threat_radius_km"),
    ("[protected_area]\nradius_km = 0", "protected_area.radius_km"),
    (
        "[defenders]\ncount = 3\nstart_km = [[60, 50], [57, 53]]",
        "start_km lists 2 values but count = 3",
    ),
    ('[defenders]\nmax_turn_rate_deg_s = "fast"', "inf"),
    ("threat_radius_km = 1.0\ncapture_radius_km = 1.0", "must be larger than capture_radius_km"),
    ("[evasion]\nmulti_factor = -1", "evasion.multi_factor"),
    ('[tracking]\nattacker_memory = "forever"', "tracking.attacker_memory"),
    ("[attackers]\nstart_radius_km = 300", "outside the region"),
]


@pytest.mark.parametrize(("toml", "expected"), BAD)
def test_bad_input_gives_one_clear_line(toml, expected):
    with pytest.raises(ScenarioError) as info:
        Scenario.from_toml(toml, source="x.toml")
    msg = str(info.value)
    assert expected in msg
    assert "\n" not in msg
    assert msg.startswith("x.toml: ")


def test_unknown_memory_mode_lists_choices():
    with pytest.raises(ScenarioError, match="persistent"):
        Scenario.from_toml('[tracking]\nattacker_memory = "forever"')


def test_unknown_preset_lists_presets():
    with pytest.raises(ScenarioError, match="seed-fig8"):
        load_scenario("no-such-preset")


def test_missing_file():
    with pytest.raises(ScenarioError, match="does not exist"):
        load_scenario("missing.toml")


def test_replace_validates(fig8):
    assert fig8.replace(**{"attackers.strategy": "x"}).attackers.strategy == "x"
    with pytest.raises(ScenarioError, match="dt_s"):
        fig8.replace(dt_s=-1.0)
