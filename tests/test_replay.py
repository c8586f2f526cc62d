"""The replay exporter: what the page embeds, read back, against the recording and the tables.

These run without a browser; tests/test_replay_browser.py drives the page in Chromium.
"""

from __future__ import annotations

import json
import re

import numpy as np
import pandas as pd
import pytest
from replay_runs import unpack, write_fig8, write_two_attackers
from typer.testing import CliRunner

from uavintercept.cli import app
from uavintercept.config.loading import load_scenario
from uavintercept.records.store import open_trajectories
from uavintercept.viz.overlays import attacker_cell, vo_cone
from uavintercept.viz.replay import replay_payload, write_replay
from uavintercept.viz.replay.export import DEFAULT_EPISODES
from uavintercept.viz.replay.page import finite
from uavintercept.viz.snapshot import ROLE_COLORS

runner = CliRunner()


@pytest.fixture(scope="module")
def fig8_run(tmp_path_factory):
    """seed-fig8 cut at 260 s: search, first detection at 183 s, roles, evasion, timeout."""
    return write_fig8(tmp_path_factory.mktemp("replay") / "run", t_max_s=260.0)


@pytest.fixture(scope="module")
def two_run(tmp_path_factory):
    """Two attackers: a1 tracked and evading, a2 unseen until it breaches."""
    return write_two_attackers(tmp_path_factory.mktemp("replay2") / "run")


@pytest.fixture(scope="module")
def fig8_payload(fig8_run):
    return replay_payload(fig8_run)


def test_arrays_are_the_recording(fig8_run, fig8_payload):
    traj = open_trajectories(fig8_run).episode(0)
    (part,) = fig8_payload["episodes"]
    arrays = part["arrays"]
    assert part["steps"] == traj.steps(0) == len(traj["time_s"])
    for key, name in (
        ("def_pos", "def_pos"),
        ("att_pos", "att_pos"),
        ("def_heading", "def_heading"),
        ("att_heading", "att_heading"),
        ("defenders.role", "role"),
        ("defenders.target", "target"),
        ("attackers.threats", "threats"),
        ("seen_by_defenders", "seen_by_defenders"),
        ("known", "known"),
        ("time_s", "time_s"),
    ):
        recorded = traj[key][:, 0]
        np.testing.assert_array_equal(unpack(arrays[name]), recorded, err_msg=key)
    assert unpack(arrays["def_pos"]).dtype == np.float32  # the recording's own precision


def test_cells_and_cones_are_the_figures_own(fig8_run, fig8_payload):
    traj = open_trajectories(fig8_run).episode(0)
    scenario = load_scenario("seed-fig8").replace(t_max_s=260.0)
    arrays = fig8_payload["episodes"][0]["arrays"]
    xy, start = unpack(arrays["cell_xy"]), unpack(arrays["cell_start"])
    tracked = traj["tracked"][:, 0, 0]
    first = int(np.argmax(tracked))  # the first detection's step
    assert first > 0 and not tracked[:first].any() and tracked[first:].all()
    for k in (0, first - 1, first, first + 17, 259):
        cell = xy[start[k] : start[k + 1]]  # M = 1: entry k
        if tracked[k]:
            expected = attacker_cell(traj, scenario, 0, k)
            np.testing.assert_allclose(cell, expected, atol=1e-4)  # float32 of the same cell
        else:
            assert len(cell) == 0
    threats = traj["attackers.threats"][:, 0, 0]
    k, i = (int(v[0]) for v in np.nonzero(threats))
    phi, gamma, dist = vo_cone(traj["att_pos"][k, 0, 0], traj["def_pos"][k, 0, i], 5.0)
    assert dist < 25.0  # a threat within sensing range, its cone well defined
    assert unpack(arrays["cone_phi"])[k, 0, i] == pytest.approx(phi, abs=1e-6)
    assert unpack(arrays["cone_gamma"])[k, 0, i] == pytest.approx(gamma, abs=1e-6)


def test_events_agree_with_the_tables(fig8_run, fig8_payload):
    row = pd.read_parquet(fig8_run / "episodes.parquet").iloc[0]
    events = fig8_payload["episodes"][0]["events"]
    by_kind = {}
    for ev in events:
        by_kind.setdefault(ev["kind"], []).append(ev)
    assert [ev["step"] for ev in events] == sorted(ev["step"] for ev in events)
    assert by_kind["detect_by_defenders"][0]["time_s"] == row["first_detection_by_defenders_s"]
    assert by_kind["detect_by_attacker"][0]["time_s"] == row["first_detection_by_attacker_s"]
    assert by_kind["evasion"][0]["time_s"] == row["first_evasion_s"]
    assert by_kind["evasion"][0]["text"].startswith("a1 evades d1 (one threat)")
    (roles,) = by_kind["roles"]
    assert roles["step"] == round(row["first_detection_by_defenders_s"] / 1.0)  # (dt = 1 s)
    hunter = f"d{int(row['first_detector']) + 1}"
    assert by_kind["detect_by_defenders"][0]["text"] == f"a1 first detected by {hunter}"
    assert f"{hunter} search \u2192 area reduction" in roles["text"]
    assert "d2 search \u2192 distance reduction" in roles["text"]
    assert by_kind["timeout"][0]["step"] == fig8_payload["episodes"][0]["steps"] - 1
    assert fig8_payload["episodes"][0]["outcome"] == "timeout"


def test_style_is_the_snapshots(fig8_payload):
    style = fig8_payload["style"]
    assert {int(k): v[1] for k, v in style["roles"].items()} == {
        int(r): c for r, c in ROLE_COLORS.items()
    }
    assert fig8_payload["search"] is not None  # the defenders searched: division and sweeps
    assert len(fig8_payload["search"]["pieces_km"]) == 4
    assert all(len(p) >= 2 for p in fig8_payload["search"]["sweeps_km"])


def test_two_attackers_are_told_apart(two_run):
    payload = replay_payload(two_run)
    (part,) = payload["episodes"]
    colors = payload["style"]["attackers"][:2]
    assert len(set(colors)) == 2
    texts = [ev["text"] for ev in part["events"]]
    assert any(t.startswith("a1 first detected by") for t in texts)
    assert any(t.startswith("a2 first detects") for t in texts)
    (breach,) = [ev for ev in part["events"] if ev["kind"] == "breach"]
    assert breach["attacker"] == 1 and breach["text"].startswith("a2 breaches")
    active = unpack(part["arrays"]["att_active"])
    assert active[breach["step"] - 1, 1] and not active[breach["step"], 1]
    assert part["attackers"][1]["outcome"] == "breached"
    assert unpack(part["arrays"]["att_pos"]).shape == (part["steps"], 2, 2)


def test_strategies_that_record_less(tmp_path):
    plain = {"defenders": "pure-pursuit", "attacker": "direct"}
    run = write_fig8(tmp_path / "run", strategies=plain)
    (part,) = replay_payload(run)["episodes"]
    assert "threats" not in part["arrays"] and "cone_phi" not in part["arrays"]
    assert "role" in part["arrays"]  # the baseline records its roles (loiter, pure pursuit)
    kinds = [ev["kind"] for ev in part["events"]]
    assert "evasion" not in kinds and kinds[-1] == "capture"
    assert replay_payload(run)["search"] is None  # nobody searched: no division drawn


def test_page_is_one_self_contained_file(fig8_run, fig8_payload, tmp_path):
    out = write_replay(fig8_run, tmp_path / "sub" / "r.html")
    assert sorted(p.name for p in out.parent.iterdir()) == ["r.html"]  # no temporary left
    text = out.read_text(encoding="utf-8")
    assert text.startswith("<!DOCTYPE html>")
    lowered = text.lower()
    for reference in ("http:", "https:", "src=", "href=", "url(", "@import", "<link", "<img"):
        assert reference not in lowered, reference
    assert "default-src 'none'" in text  # the browser itself refuses any load
    assert len(re.findall(r"<script", text)) == 2  # the data and the inlined script
    data = re.search(r'<script type="application/json" id="replay-data">(.*?)</script>', text, re.S)
    assert json.loads(data.group(1)) == json.loads(json.dumps(finite(fig8_payload)))
    assert "/*@" not in text  # every slot filled
    assert out.stat().st_size < 2_000_000


def test_cli_writes_the_page(fig8_run, tmp_path):
    out = tmp_path / "replay.html"
    res = runner.invoke(app, ["replay", str(fig8_run), "--episode", "0", "--out", str(out)])
    assert res.exit_code == 0, res.output
    assert "wrote" in res.output and out.is_file()


def test_default_episodes_are_capped(tmp_path):
    from uavintercept.game.simulate import simulate
    from uavintercept.run_files import write_run

    scenario = load_scenario("seed-fig8").replace(t_max_s=20.0)
    run = tmp_path / "run"
    write_run(simulate(scenario, episodes=12, record=12), run, snapshot=False)
    with pytest.warns(UserWarning, match="12 episodes recorded; the page holds the first 10"):
        payload = replay_payload(run)
    assert [p["episode"] for p in payload["episodes"]] == list(range(DEFAULT_EPISODES))
    chosen = replay_payload(run, episodes=[11, 3, 11])
    assert [p["episode"] for p in chosen["episodes"]] == [11, 3]


@pytest.mark.parametrize(
    "args, message",
    [
        (["{empty}", "--out", "{tmp}/replay.html"], "no trajectories/index.json nor"),
        (["{run}", "--episode", "7", "--out", "{tmp}/replay.html"], "--episode: episode 7 was not"),
        (["{run}", "--out", "{tmp}/page.png"], "--out {tmp}/page.png: the page must end in .html"),
        (["{run}", "--out", "{tmp}/dir.html"], "is a directory"),
    ],
)
def test_bad_input_is_one_line(fig8_run, tmp_path, args, message):
    (tmp_path / "empty").mkdir()
    (tmp_path / "dir.html").mkdir()
    fill = {"run": str(fig8_run), "empty": str(tmp_path / "empty"), "tmp": str(tmp_path)}
    res = runner.invoke(app, ["replay", *[a.format(**fill) for a in args]])
    assert res.exit_code == 2
    lines = res.output.strip().splitlines()
    assert len(lines) == 1 and lines[0].startswith("error: "), res.output
    assert message.format(**fill) in lines[0]
    assert not (tmp_path / "replay.html").exists() and not (tmp_path / "page.png").exists()
