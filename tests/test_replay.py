"""The replay exporter: what the page embeds, read back, against the recording and the tables.

These run without a browser; tests/test_replay_browser.py drives the page in Chromium.
"""

from __future__ import annotations

import json
import re

import numpy as np
import pandas as pd
import pytest
from replay_runs import (
    PICTURE_KEYS,
    unpack,
    write_fig8,
    write_sensing,
    write_two_attackers,
    write_without_pictures,
)
from typer.testing import CliRunner

from uavintercept.cli import app
from uavintercept.config.loading import load_scenario
from uavintercept.records.store import open_trajectories
from uavintercept.viz.overlays import attacker_cell, sigma_ellipse, vo_cone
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


@pytest.fixture(scope="module")
def sensing_run(tmp_path_factory):
    """Noisy Kalman tracks and 40 km links (SPEC 12): each defender's own picture."""
    return write_sensing(tmp_path_factory.mktemp("sensing") / "run")


def test_pictures_are_the_recording(fig8_run, fig8_payload, sensing_run):
    traj = open_trajectories(sensing_run).episode(0)
    arrays = replay_payload(sensing_run)["episodes"][0]["arrays"]
    for key in ("track_known", "track_pos"):
        np.testing.assert_array_equal(unpack(arrays[key]), traj[key][:, 0], err_msg=key)
    # the exact filter with perfect links: every estimate held is the truth, drawn from att_pos;
    # its covariances are zero, no ellipse
    traj = open_trajectories(fig8_run).episode(0)
    arrays = fig8_payload["episodes"][0]["arrays"]
    held = traj["track_known"][:, 0]
    np.testing.assert_array_equal(unpack(arrays["track_known"]), held)
    assert held.any() and "track_pos" not in arrays and "track_ellipse" not in arrays
    drawn = held & traj["att_active"][:, 0, None]  # (the last row repeats the last sensed one)
    truth = np.broadcast_to(traj["att_pos"][:, 0, None], traj["track_pos"][:, 0].shape)
    np.testing.assert_array_equal(traj["track_pos"][:-1, 0][drawn[:-1]], truth[:-1][drawn[:-1]])
    assert not traj["track_cov"].any()
    assert fig8_payload["scenario"]["comms"] == {"range_km": None, "limited": False}


def test_ellipses_are_the_recorded_covariances(sensing_run):
    payload = replay_payload(sensing_run)
    assert payload["scenario"]["comms"] == {"range_km": 40.0, "limited": True}
    traj = open_trajectories(sensing_run).episode(0)
    held, cov = traj["track_known"][:, 0], traj["track_cov"][:, 0]
    ellipse = unpack(payload["episodes"][0]["arrays"]["track_ellipse"])
    assert ellipse.shape == (*held.shape, 3) and ellipse.dtype == np.float32
    expected = np.stack(sigma_ellipse(cov[..., 0], cov[..., 1], cov[..., 2]), -1)
    np.testing.assert_array_equal(ellipse, expected.astype(np.float32))
    assert held.any() and (ellipse[held][:, 0] > 0).all()  # every estimate held has one
    # the pictures differ: at some step two defenders' estimates of a1 are over 1 km apart
    pos = traj["track_pos"][:, 0, :, 0]  # (T, N, 2), M = 1
    apart = np.abs(pos[:, :, None] - pos[:, None, :]).max(-1)  # (T, N, N)
    assert (apart[held[:, :, None, 0] & held[:, None, :, 0]] > 1.0).any()


def test_a_run_recorded_without_pictures(tmp_path):
    run = write_without_pictures(tmp_path / "run", t_max_s=60.0)
    assert not set(PICTURE_KEYS) & set(open_trajectories(run).episode(0).data)
    (part,) = replay_payload(run)["episodes"]
    assert not {"track_known", "track_pos", "track_ellipse"} & set(part["arrays"])
    assert "def_pos" in part["arrays"] and part["steps"] == 61


def _covariances(rng, count: int) -> np.ndarray:
    """(count, 2, 2) random symmetric positive definite matrices; a quarter of them nearly
    singular (rank one plus 1e-12 I: an ellipse that is almost a segment)."""
    a = rng.normal(size=(count, 2, 2)) * rng.uniform(0.01, 3.0, (count, 1, 1))
    a[: count // 4, :, 1] = 0.0
    return a @ a.transpose(0, 2, 1) + np.eye(2) * 1e-12


def test_sigma_ellipse_is_the_eigen_decomposition():
    """Semi-axes 2 sqrt(lambda) and the major axis an eigenvector (numpy's eigh the oracle);
    every point of the ellipse at Mahalanobis distance 2 from its centre."""
    cov = _covariances(np.random.default_rng(26), 500)
    major, minor, theta = sigma_ellipse(cov[:, 0, 0], cov[:, 0, 1], cov[:, 1, 1])
    lam, vec = np.linalg.eigh(cov)  # ascending eigenvalues
    scale = np.sqrt(lam[:, 1])
    np.testing.assert_allclose(major, 2 * scale, rtol=1e-9)
    assert (np.abs(minor - 2 * np.sqrt(np.maximum(lam[:, 0], 0))) <= 1e-6 * scale).all()
    assert (major >= minor).all() and (minor >= 0).all()
    assert (np.abs(theta) <= np.pi / 2 + 1e-12).all()
    axis = np.stack([np.cos(theta), np.sin(theta)], -1)
    aligned = np.abs(np.einsum("ni,ni->n", axis, vec[:, :, 1]))  # |cos| of the angle between
    distinct = lam[:, 1] - lam[:, 0] > 1e-6 * lam[:, 1]
    np.testing.assert_allclose(aligned[distinct], 1.0, atol=1e-6)
    t = np.linspace(0, 2 * np.pi, 13)
    ok = minor > 1e-3 * major  # (a degenerate ellipse has no inverse to test against)
    normal = np.stack([-axis[:, 1], axis[:, 0]], -1)
    points = (major[:, None, None] * np.cos(t)[None, :, None] * axis[:, None]
              + minor[:, None, None] * np.sin(t)[None, :, None] * normal[:, None])  # fmt: skip
    inv = np.linalg.inv(cov[ok])
    mahalanobis2 = np.einsum("nti,nij,ntj->nt", points[ok], inv, points[ok])
    np.testing.assert_allclose(mahalanobis2, 4.0, rtol=1e-6)


def test_sigma_ellipse_cases():
    # isotropic: a circle of radius 2 sigma; axis-aligned; a 45-degree tilt; a zero covariance
    major, minor, theta = sigma_ellipse([4.0, 9.0, 1.0, 0.0, 1.0], [0.0, 0.0, 0.0, 0.0, 0.5],
                                        [4.0, 1.0, 9.0, 0.0, 1.0])  # fmt: skip
    np.testing.assert_allclose(major, [4.0, 6.0, 6.0, 0.0, 2 * np.sqrt(1.5)])
    np.testing.assert_allclose(minor, [4.0, 2.0, 2.0, 0.0, 2 * np.sqrt(0.5)])
    np.testing.assert_allclose(theta, [0.0, 0.0, np.pi / 2, 0.0, np.pi / 4])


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
