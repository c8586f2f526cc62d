"""The replay page in a real browser: Debian's headless Chromium driven by Playwright, with every
network request refused and recorded. Marked ``browser``: ``python3 -m pytest -m browser``.

The page is the full seed-fig8 run, as ``uavintercept run`` writes it: search, first detection
at 168 s, roles, three evasions, capture by d3 at 530.7 s (the times the tests need are read
from the run itself, except the docs figure's step).
"""

from __future__ import annotations

import re
from dataclasses import dataclass
from pathlib import Path

import numpy as np
import pytest
from replay_runs import write_fig8

from uavintercept.config.loading import load_scenario
from uavintercept.game.simulate import simulate
from uavintercept.records.store import open_trajectories
from uavintercept.records.trajectory import Trajectories
from uavintercept.run_files import write_run
from uavintercept.viz.replay import replay_payload, write_replay
from uavintercept.viz.replay.browser import launch_chromium, open_offline
from uavintercept.viz.replay.events import role_name

pytestmark = pytest.mark.browser
DOCS_FIGURE = Path(__file__).parents[1] / "docs" / "figures" / "replay.png"
DOCS_STEP = 495  # seed-fig8 at 495 s: a1 evades d1 and d4 at once (two threats)


@dataclass
class Replay:
    run: Path
    page: Path
    traj: Trajectories
    payload: dict


@pytest.fixture(scope="module")
def chromium():
    try:
        from playwright.sync_api import sync_playwright
    except ImportError:  # pragma: no cover
        pytest.fail("the browser tests need Playwright: pip install -e '.[browser]'")
    with sync_playwright() as p:
        browser = launch_chromium(p)
        yield browser
        browser.close()


@pytest.fixture(scope="module")
def fig8(tmp_path_factory):
    run = write_fig8(tmp_path_factory.mktemp("fig8") / "run")
    page = write_replay(run, run.parent / "replay.html")
    return Replay(run, page, open_trajectories(run).episode(0), replay_payload(run))


@pytest.fixture
def opened(chromium, fig8):
    page, log = open_offline(chromium, fig8.page)
    yield page, log
    page.context.close()


def first_detection(fig8: Replay) -> int:
    """The step at which the defenders first detect the attacker."""
    events = fig8.payload["episodes"][0]["events"]
    return next(ev["step"] for ev in events if ev["kind"] == "detect_by_defenders")


def settle(page) -> None:
    """Wait until the page has drawn what the last input asked for (it draws in the next
    animation frame)."""
    page.evaluate("() => new Promise(r => requestAnimationFrame(() => requestAnimationFrame(r)))")


def shown_step(page) -> int:
    settle(page)
    return int(re.fullmatch(r"step (\d+) / \d+", page.inner_text("#step")).group(1))


def agent_rows(page) -> dict[str, list[str]]:
    rows = page.eval_on_selector_all(
        "#agents tbody tr", "rows => rows.map(r => [...r.cells].map(c => c.textContent))"
    )
    return {row[0]: row[1:] for row in rows}


def assert_shows_step(page, traj: Trajectories, k: int) -> None:
    """The page shows step k: its time, and every agent's position, heading and role."""
    assert shown_step(page) == k
    time = float(re.fullmatch(r"t = (\S+) s", page.inner_text("#time")).group(1))
    assert abs(time - traj["time_s"][k, 0]) <= 0.05 + 1e-9
    rows = agent_rows(page)
    for team, pos, heading in (("d", "def_pos", "def_heading"), ("a", "att_pos", "att_heading")):
        for n in range(traj[pos].shape[2]):
            x, y, h, state, _ = rows[f"{team}{n + 1}"]
            recorded = traj[pos][k, 0, n].astype(float)
            assert abs(float(x) - recorded[0]) <= 0.005 + 1e-9  # shown to 0.01 km
            assert abs(float(y) - recorded[1]) <= 0.005 + 1e-9
            turn = (float(h) - np.degrees(float(traj[heading][k, 0, n]))) % 360.0
            assert min(turn, 360.0 - turn) <= 0.05 + 1e-9  # shown to 0.1 deg
            if team == "d":
                assert state == role_name(traj["defenders.role"][k, 0, n])


def test_loads_offline_with_no_error(opened, fig8):
    page, log = opened
    assert log.console_errors() == []
    assert log.requests == [(fig8.page.resolve().as_uri(), True)]  # the page itself, nothing else
    assert page.inner_text("#time") == "t = 0.0 s"
    (end,) = fig8.payload["episodes"][0]["attackers"]
    assert end["outcome"] == "captured"
    shown = f"captured by d{end['capturer'] + 1} at {end['time_s']:.1f} s"
    assert page.inner_text("#outcome") == shown
    assert page.locator("#events li").count() == len(fig8.payload["episodes"][0]["events"])
    assert_shows_step(page, fig8.traj, 0)
    pixels = page.locator("#map").screenshot()
    assert len(pixels) > 20_000  # a drawn map, not a blank canvas (a blank PNG is ~3 kB)


def test_requests_beyond_the_page_are_refused_and_recorded(chromium, tmp_path):
    probe = tmp_path / "probe.html"
    probe.write_text('<!DOCTYPE html><img src="https://example.org/x.png"><p>probe</p>')
    page, log = open_offline(chromium, probe, replay=False)
    page.wait_for_load_state("load")
    assert ("https://example.org/x.png", False) in log.requests
    assert (probe.resolve().as_uri(), True) in log.requests
    page.context.close()


def test_play_advances_the_time_and_pause_stops_it(opened):
    from playwright.sync_api import expect

    page, _ = opened
    start = shown_step(page)
    page.click("#play")
    expect(page.locator("#step")).not_to_have_text(re.compile(r"^step 0 / "))
    page.wait_for_timeout(300)
    page.click("#play")  # pause
    paused = shown_step(page)
    assert paused > start
    assert page.inner_text("#time") != "t = 0.0 s"
    page.wait_for_timeout(300)
    assert shown_step(page) == paused
    page.keyboard.press("Space")  # play again with the key
    expect(page.locator("#step")).not_to_have_text(re.compile(rf"^step {paused} / "))
    page.keyboard.press("Space")
    assert shown_step(page) > paused


def test_events_jump_to_their_recorded_state(opened, fig8):
    page, log = opened
    events = fig8.payload["episodes"][0]["events"]
    kinds = {ev["kind"] for ev in events}
    assert {"detect_by_defenders", "detect_by_attacker", "roles", "evasion", "capture"} <= kinds
    for n, ev in enumerate(events):
        page.locator("#events button").nth(n).click()
        assert_shows_step(page, fig8.traj, ev["step"])
        current = page.locator("#events li.current button").first
        assert current.get_attribute("data-step") == str(ev["step"])
    last = fig8.traj.steps(0) - 1
    assert events[-1]["kind"] == "capture" and events[-1]["step"] == last
    assert log.console_errors() == []


def test_buttons_keys_and_slider_step_through_time(opened, fig8):
    page, _ = opened
    traj, last = fig8.traj, fig8.traj.steps(0) - 1
    page.click("#forward")
    assert_shows_step(page, traj, 1)
    page.keyboard.press("ArrowRight")
    page.keyboard.press("Shift+ArrowRight")
    assert shown_step(page) == 12
    page.click("#back")
    page.keyboard.press("ArrowLeft")
    assert_shows_step(page, traj, 10)
    page.click("#last")
    assert_shows_step(page, traj, last)
    page.keyboard.press("Home")
    assert shown_step(page) == 0
    page.keyboard.press("End")
    assert shown_step(page) == last
    detected = first_detection(fig8)
    page.click("#first")
    page.keyboard.press("n")  # the next event: the first detection
    assert_shows_step(page, traj, detected)
    page.keyboard.press("n")
    assert shown_step(page) > detected
    page.keyboard.press("p")
    assert shown_step(page) == detected
    page.locator("#scrub").fill("250")
    assert_shows_step(page, traj, 250)


def test_each_layer_changes_what_is_drawn(opened, fig8):
    page, _ = opened
    page.locator('#events button[data-kind="evasion"]').first.click()  # everything is shown
    base = page.locator("#map").screenshot()
    layers = page.eval_on_selector_all("#layers input", "boxes => boxes.map(b => b.dataset.layer)")
    assert set(layers) == {
        *("trails", "fans", "cell", "assign", "vo", "division", "sweeps", "marks", "labels")
    }
    for layer in layers:
        box = page.locator(f'input[data-layer="{layer}"]')
        box.uncheck()
        assert page.locator("#map").screenshot() != base, layer
        legend = page.locator(f'#legend li[data-layer="{layer}"]')
        if legend.count():
            assert "off" in legend.first.get_attribute("class"), layer
        box.check()
        assert page.locator("#map").screenshot() == base, layer  # back as it was


def test_hover_and_click_an_agent_show_its_details(opened, fig8):
    page, _ = opened
    page.keyboard.press("n")  # the first detection; then seven steps on, a1 evading d1
    for _ in range(7):
        page.keyboard.press("ArrowRight")
    k, traj = first_detection(fig8) + 7, fig8.traj
    assert shown_step(page) == k
    box = page.locator("#map").bounding_box()
    x, y = page.evaluate("uavReplay.agentScreenXY('a1')")
    page.mouse.move(box["x"] + x, box["y"] + y)
    tip = page.locator("#tooltip")
    assert tip.is_visible()
    ax, ay = traj["att_pos"][k, 0, 0].astype(float)
    assert f"position ({ax:.2f}, {ay:.2f}) km" in tip.inner_text()
    assert "threats: d1" in tip.inner_text() and "evading: one threat" in tip.inner_text()
    page.mouse.click(box["x"] + x, box["y"] + y)
    settle(page)
    details = page.locator("#selected")
    assert details.is_visible() and details.inner_text().startswith("a1 (attacker)")
    assert "selected" in page.locator('#agents tr[data-agent="a1"]').get_attribute("class")
    page.keyboard.press("Escape")
    settle(page)
    assert details.is_hidden()
    page.locator('#agents tr[data-agent="d1"]').click()  # a table row chooses its agent too
    settle(page)
    text = details.inner_text()
    assert "role: area reduction" in text and "tracks: acts on a1; sees a1" in text
    dx, dy = traj["def_pos"][k, 0, 0].astype(float)
    assert f"position ({dx:.2f}, {dy:.2f}) km" in text


def test_several_episodes_have_a_selector(chromium, tmp_path):
    scenario = load_scenario("seed-montecarlo").replace(t_max_s=300.0)
    run = tmp_path / "run"
    write_run(simulate(scenario, episodes=2, seed=5), run, snapshot=False)
    page_file = write_replay(run, tmp_path / "two.html")
    store = open_trajectories(run)
    page, log = open_offline(chromium, page_file)
    assert page.locator("#episode option").all_inner_texts() == [
        "episode 0 (timeout)",
        "episode 1 (timeout)",
    ]
    page.select_option("#episode", "1")
    page.keyboard.press("End")
    traj = store.episode(1)
    assert_shows_step(page, traj, traj.steps(1) - 1)
    start = store.episode(0)["att_pos"][0, 0, 0]
    assert abs(start - traj["att_pos"][0, 0, 0]).max() > 1.0  # the episodes differ
    assert log.console_errors() == []
    page.context.close()


def test_screenshot_of_a_known_step_for_the_docs(chromium, fig8):
    page, log = open_offline(chromium, fig8.page, width=1400, height=900, hash=f"step={DOCS_STEP}")
    assert_shows_step(page, fig8.traj, DOCS_STEP)
    page.locator('#agents tr[data-agent="a1"]').click()  # its details beside the map
    page.check("#follow")  # a1 in the middle of the map
    box = page.locator("#map").bounding_box()
    page.mouse.move(box["x"] + box["width"] / 2, box["y"] + box["height"] / 2)
    page.mouse.wheel(0, -700)  # zoom in about 2.9 times
    page.mouse.move(box["x"] + 5, box["y"] + 5)  # no tooltip over the engagement
    settle(page)
    assert "threats: d1, d4" in page.inner_text("#selected")
    DOCS_FIGURE.parent.mkdir(parents=True, exist_ok=True)
    page.screenshot(path=DOCS_FIGURE)
    assert DOCS_FIGURE.stat().st_size > 50_000
    assert log.console_errors() == []
    page.context.close()


def test_a_page_of_strategies_that_record_less_plays(chromium, tmp_path):
    run = write_fig8(
        tmp_path / "run", strategies={"defenders": "pure-pursuit", "attacker": "direct"}
    )
    page, log = open_offline(chromium, write_replay(run, tmp_path / "plain.html"))
    layers = page.eval_on_selector_all("#layers input", "boxes => boxes.map(b => b.dataset.layer)")
    assert "vo" not in layers and "division" not in layers  # nothing of theirs to draw
    page.keyboard.press("End")
    traj = open_trajectories(run).episode(0)
    assert_shows_step(page, traj, traj.steps(0) - 1)
    assert "captured" in page.inner_text("#agents")
    assert log.console_errors() == []
    page.context.close()


def test_the_benchmark_measures_playback(chromium, fig8):
    import sys

    sys.path.insert(0, str(Path(__file__).parents[1] / "benchmarks"))
    from replay_page import cpu_per_frame, measure_playback

    baseline, stats = measure_playback(chromium, fig8.page, 0.5, 1)
    assert baseline > 0 and stats["frames"] > 2 and stats["fps"] > 0
    assert 0 < stats["draw_ms_mean"] <= stats["draw_ms_max"]
    cpu, frames = cpu_per_frame(chromium, fig8.page, 0.5)
    assert frames > 2 and cpu["renderer main thread"] > 0 and cpu["display compositor"] > 0


@pytest.fixture(scope="module")
def waves(tmp_path_factory):
    """swarm-32v16-waves cut at 400 s: launches at 120, 240 and 360 s, assignment lines."""
    scenario = load_scenario("swarm-32v16-waves").replace(t_max_s=400.0)
    run = tmp_path_factory.mktemp("waves") / "run"
    write_run(simulate(scenario, episodes=1, record=1), run, snapshot=False)
    return write_replay(run, run.parent / "replay.html"), replay_payload(run)


def test_a_swarm_page_shows_launches_and_assignments(chromium, waves):
    path, payload = waves
    launches = [ev for ev in payload["episodes"][0]["events"] if ev["kind"] == "launch"]
    assert [ev["attacker"] for ev in launches] == list(range(4, 16))
    assert {round(ev["time_s"]) for ev in launches} == {120, 240, 360}
    page, log = open_offline(chromium, path)
    try:
        buttons = page.locator('#events button[data-kind="launch"]')
        assert buttons.count() == 12 and "a5 launched at 120.0 s" in buttons.first.inner_text()
        buttons.last.click()  # the last wave enters: every attacker assigned a defender
        assert shown_step(page) == launches[-1]["step"]
        base = page.locator("#map").screenshot()
        box = page.locator('input[data-layer="assign"]')
        box.uncheck()
        assert page.locator("#map").screenshot() != base
        assert "off" in page.locator('#legend li[data-layer="assign"]').get_attribute("class")
        box.check()
        assert page.locator("#map").screenshot() == base
        assert not log.console_errors() and all(ok for _, ok in log.requests)
    finally:
        page.context.close()
