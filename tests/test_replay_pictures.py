"""The replay page's pictures and links (SPEC 12) in headless Chromium, as in
tests/test_replay_browser.py (marked ``browser``): choosing a defender draws its estimates of the
attackers with their 2-sigma ellipses and a line to the truth; the links layer draws the
defenders within ``comms.range_km`` of each other.

The run is seed-montecarlo with noisy Kalman tracks and 40 km links (``replay_runs.SENSING``);
the steps the tests need are found in the run itself.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest
from playwright.sync_api import expect
from replay_runs import SENSING, unpack, write_sensing, write_without_pictures
from test_replay_browser import Replay, assert_shows_step, settle

from uavintercept.records.store import open_trajectories
from uavintercept.records.trajectory import Trajectories
from uavintercept.viz.replay import replay_payload, write_replay
from uavintercept.viz.replay.browser import launch_chromium, open_offline
from uavintercept.viz.replay.episode import pack
from uavintercept.viz.replay.page import render_page

pytestmark = pytest.mark.browser
PICTURE_FIGURE = Path(__file__).parents[1] / "docs" / "figures" / "replay-picture.png"
# the darkest pixel (255 - its smallest channel) of the 5 x 5 around CSS pixel (px, py)
DARKEST_JS = """([px, py]) => {
  const c = document.getElementById("map"), d = window.devicePixelRatio || 1;
  const x = Math.round(px * d) - 2, y = Math.round(py * d) - 2;
  const img = c.getContext("2d").getImageData(x, y, 5, 5).data;
  let m = 255;
  for (let n = 0; n < img.length; n += 4) m = Math.min(m, img[n], img[n + 1], img[n + 2]);
  return 255 - m;
}"""


@pytest.fixture(scope="module")
def chromium():
    """Debian's Chromium (as tests/test_replay_browser.py's fixture)."""
    from playwright.sync_api import sync_playwright

    with sync_playwright() as p:
        browser = launch_chromium(p)
        yield browser
        browser.close()


@pytest.fixture(scope="module")
def sensing(tmp_path_factory):
    """seed-montecarlo with noisy Kalman tracks and 40 km links (SPEC 12, ``SENSING``)."""
    run = write_sensing(tmp_path_factory.mktemp("sensing") / "run")
    page = write_replay(run, run.parent / "replay.html")
    return Replay(run, page, open_trajectories(run).episode(0), replay_payload(run))


def links_at(traj: Trajectories, k: int, range_km: float) -> list[list[int]]:
    """The pairs (i < n) of active defenders within range_km at step k (SPEC 12.3)."""
    pos, active = traj["def_pos"][k, 0].astype(float), traj["def_active"][k, 0]
    N = len(pos)
    return [
        [i, n]
        for i in range(N)
        for n in range(i + 1, N)
        if active[i] and active[n] and np.hypot(*(pos[i] - pos[n])) <= range_km
    ]


def split_steps(traj: Trajectories, range_km: float) -> list[tuple[int, int, int, float]]:
    """(step, i, n, km) at each step at which some but not all pairs of defenders are linked and
    the pictures of defenders i and n hold a1 the most apart, over 1 km (km: how far)."""
    held, pos = traj["track_known"][:, 0, :, 0], traj["track_pos"][:, 0, :, 0]
    N, found = held.shape[1], []
    for k in range(traj.steps(0)):
        if not 0 < len(links_at(traj, k, range_km)) < N * (N - 1) // 2:
            continue
        apart = np.abs(pos[k, :, None] - pos[k, None, :]).max(-1)
        apart[~(held[k, :, None] & held[k, None, :])] = 0.0
        i, n = np.unravel_index(np.argmax(apart), apart.shape)
        if apart[i, n] > 1.0:
            found.append((k, int(min(i, n)), int(max(i, n)), float(apart[i, n])))
    assert found, "the pictures never differ while the links are split"
    return found


def split_step(traj: Trajectories, range_km: float) -> tuple[int, int, int]:
    """(step, i, n): the first of ``split_steps``."""
    return split_steps(traj, range_km)[0][:3]


def drawn(page) -> dict:
    settle(page)
    return page.evaluate("uavReplay.drawn()")


def test_a_defenders_picture_and_the_links(chromium, sensing):
    traj, R = sensing.traj, SENSING["comms.range_km"]
    k, i0, i1 = split_step(traj, R)
    page, log = open_offline(chromium, sensing.page, hash=f"step={k}")
    try:
        assert_shows_step(page, traj, k)
        options = page.locator("#picture option").all_inner_texts()
        assert page.locator("#picture-box").is_visible()
        assert options == ["none", "d1", "d2", "d3", "d4"]
        links = page.locator('label[for="layer-links"]')
        assert "within 40 km" in links.inner_text()
        assert "Drawn only when the range is finite" in links.get_attribute("title")
        shown = drawn(page)
        assert shown["picture"] is None and shown["links"] == links_at(traj, k, R)
        base = page.locator("#map").screenshot()
        ellipse = unpack(sensing.payload["episodes"][0]["arrays"]["track_ellipse"])
        estimates = {}
        for i in range(traj["def_pos"].shape[2]):
            page.select_option("#picture", str(i))
            picture = drawn(page)["picture"]
            assert picture["defender"] == i and page.locator("#map").screenshot() != base
            (item,) = picture["items"]  # one attacker, in the game and held by every picture
            assert item["attacker"] == 0 and traj["track_known"][k, 0, i, 0]
            assert item["est"] == traj["track_pos"][k, 0, i, 0].tolist()  # (float32, exactly)
            assert item["truth"] == traj["att_pos"][k, 0, 0].tolist()
            assert item["ellipse"] == ellipse[k, i, 0].tolist() and item["ellipse"][0] > 0
            estimates[i] = np.array(item["est"])
            page.locator(f'#agents tr[data-agent="d{i + 1}"]').click()
            off = np.hypot(*(estimates[i] - traj["att_pos"][k, 0, 0]))
            size = f"2\u03c3 {ellipse[k, i, 0, 0]:.2f} \u00d7 {ellipse[k, i, 0, 1]:.2f} km"
            selected = page.locator("#selected")  # (waits for the panel to show the click)
            expect(selected).to_contain_text(f"d{i + 1} (defender)")
            expect(selected).to_contain_text(f"picture: a1 {off:.2f} km off, {size}")
        assert np.abs(estimates[i0] - estimates[i1]).max() > 1.0  # each draws its own picture
        page.keyboard.press("Escape")
        page.select_option("#picture", "-1")
        assert drawn(page)["picture"] is None and page.locator("#map").screenshot() == base
        box = page.locator('input[data-layer="links"]')
        box.uncheck()
        assert drawn(page)["links"] == [] and page.locator("#map").screenshot() != base
        assert "off" in page.locator('#legend li[data-layer="links"]').get_attribute("class")
        box.check()
        assert page.locator("#map").screenshot() == base
        assert log.console_errors() == []
    finally:
        page.context.close()


def test_an_ellipse_is_drawn_along_its_major_axis(chromium, sensing, tmp_path):
    """Every ellipse recorded here is a circle (the model's noise is isotropic), so the page is
    given a tilted one: its stroke lies at the ends of the major axis, not at their mirror
    images about the x axis."""
    traj = sensing.traj
    k, i, _ = split_step(traj, SENSING["comms.range_km"])
    payload = replay_payload(sensing.run)
    arrays = payload["episodes"][0]["arrays"]
    ellipse = unpack(arrays["track_ellipse"]).copy()
    major, minor, theta = 12.0, 3.0, 0.5  # km, km, rad counter-clockwise from +x
    ellipse[k, i, 0] = major, minor, theta
    arrays["track_ellipse"] = pack(ellipse, "<f4")
    path = tmp_path / "tilted.html"
    path.write_text(render_page(payload, title="tilted"), encoding="utf-8")
    page, log = open_offline(chromium, path, hash=f"step={k}")
    try:
        for layer in page.eval_on_selector_all("#layers input", "b => b.map(x => x.dataset.layer)"):
            page.locator(f'input[data-layer="{layer}"]').uncheck()
        page.select_option("#picture", str(i))
        (item,) = drawn(page)["picture"]["items"]
        centre = np.array(item["est"])

        def darkness(angle: float, radius: float) -> int:
            """The darkest pixel (255 - min channel) within 2 px of centre + radius (cos, sin)."""
            x, y = centre + radius * np.array([np.cos(angle), np.sin(angle)])
            return page.evaluate(DARKEST_JS, page.evaluate(f"uavReplay.screenXY({x}, {y})"))

        for angle in (theta, theta + np.pi):  # the major axis's ends, and their mirror images
            assert darkness(angle, major) > 120 and darkness(-angle, major) < 40, angle
        for angle in (theta + np.pi / 2, theta - np.pi / 2):  # the minor axis's ends
            assert darkness(angle, minor) > 120, angle
        assert log.console_errors() == []
    finally:
        page.context.close()


def test_links_without_a_range_are_not_drawn(chromium, sensing, tmp_path):
    """Limited links with no range (a delay or a loss only): every pair is linked, a complete
    graph that the page does not draw, and its layer says so."""
    payload = replay_payload(sensing.run)
    payload["scenario"]["comms"] = {"range_km": None, "limited": True}
    path = tmp_path / "no-range.html"
    path.write_text(render_page(payload, title="no range"), encoding="utf-8")
    page, log = open_offline(chromium, path, hash=f"step={split_step(sensing.traj, 40.0)[0]}")
    try:
        box = page.locator('input[data-layer="links"]')
        assert box.is_disabled() and not box.is_checked()
        label = page.locator('label[for="layer-links"]')
        assert "none drawn (no range limit: every pair is linked)" in label.inner_text()
        assert "Drawn only when the range is finite" in label.get_attribute("title")
        assert (
            drawn(page)["links"] == []
            and page.locator('#legend li[data-layer="links"]').count() == 0
        )
        assert log.console_errors() == []
    finally:
        page.context.close()


def test_a_page_of_a_run_without_pictures_plays(chromium, tmp_path):
    run = write_without_pictures(tmp_path / "run", t_max_s=60.0)
    page, log = open_offline(chromium, write_replay(run, tmp_path / "older.html"))
    try:
        assert page.locator("#picture-box").is_hidden()
        layers = page.eval_on_selector_all("#layers input", "b => b.map(x => x.dataset.layer)")
        assert "links" not in layers
        page.keyboard.press("End")
        assert_shows_step(page, open_trajectories(run).episode(0), 60)
        assert drawn(page) == {"picture": None, "links": []} and log.console_errors() == []
    finally:
        page.context.close()


def test_screenshot_of_a_picture_for_the_docs(chromium, sensing):
    """docs/figures/replay-picture.png: while the links are split, at the step where two
    pictures are the most apart, the picture of the defender farther from the truth."""
    traj = sensing.traj
    k, i, n, _ = max(split_steps(traj, SENSING["comms.range_km"]), key=lambda s: s[3])
    truth = traj["att_pos"][k, 0, 0]
    off = [np.hypot(*(traj["track_pos"][k, 0, d, 0] - truth)) for d in (i, n)]
    d = (i, n)[int(np.argmax(off))]
    page, log = open_offline(chromium, sensing.page, width=1400, height=900, hash=f"step={k}")
    try:
        for layer in ("fans", "assign", "cell", "vo", "sweeps", "division"):
            page.locator(f'input[data-layer="{layer}"]').uncheck()
        page.select_option("#picture", str(d))
        page.locator(f'#agents tr[data-agent="d{d + 1}"]').click()  # its details beside the map
        (item,) = drawn(page)["picture"]["items"]
        middle = (np.array(item["est"]) + truth) / 2
        box = page.locator("#map").bounding_box()
        x, y = page.evaluate(f"uavReplay.screenXY({middle[0]}, {middle[1]})")
        page.mouse.move(box["x"] + x, box["y"] + y)
        page.mouse.wheel(0, -500)  # zoom in about 2.1 times about the estimate and the truth
        page.mouse.move(box["x"] + 5, box["y"] + 5)  # no tooltip
        settle(page)
        assert "picture: a1" in page.inner_text("#selected")
        page.screenshot(path=PICTURE_FIGURE)
        assert PICTURE_FIGURE.stat().st_size > 50_000 and log.console_errors() == []
    finally:
        page.context.close()
