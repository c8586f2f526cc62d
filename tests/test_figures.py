"""Figures a reader understands at once (issue 13, items 6 and 7): one meaning per colour, each
attacker named and coloured apart, a legend naming every mark, labels that do not overlap."""

from __future__ import annotations

import itertools
import subprocess
import sys

import pytest

from uavintercept.config.loading import load_scenario
from uavintercept.game.simulate import simulate
from uavintercept.viz import style
from uavintercept.viz.snapshot import snapshot_figure


def test_no_colour_has_two_meanings():
    marks = [
        *style.ROLE_COLORS.values(),
        *style.ATTACKER_COLORS,
        style.DEFENDER_COLOR,
        style.REGION_EDGE,
        style.PROTECTED_FILL,
        style.PROTECTED_EDGE,
        style.DIVISION_COLOR,
        style.SWEEP_COLOR,
        style.CELL_FILL,
        style.CELL_EDGE,
        style.NEUTRAL,
    ]
    assert len({c.lower() for c in marks}) == len(marks)


@pytest.fixture(scope="module", params=[1, 3])
def figure(request):
    m = request.param
    changes = {"attackers.count": m, "protected_area.on_breach": "continue"}
    if m > 1:
        changes["attackers.start_km"] = [[180, 80], [150, 150], [60, 180]]
    scenario = load_scenario("seed-fig8").replace(**changes)
    res = simulate(scenario, record=1)
    fig = snapshot_figure(res.trajectories, scenario, 0, "title")
    return m, fig


def test_the_legend_names_every_attacker_and_mark(figure):
    m, fig = figure
    ax, side, *zoom = fig.axes
    entries = [t.get_text() for t in side.get_legend().get_texts()]
    for j in range(m):
        assert f"attacker A{j + 1}: track, last position" in entries
    for needed in ("protected area", "region", "search division (pieces)",
                   "planned search sweeps", "defender track: search", "defender fan"):  # fmt: skip
        assert needed in entries, entries
    assert any(e.startswith("A1's Voronoi cell when first tracked") for e in entries)
    assert any(e.startswith("threat circle") for e in entries)  # (the attacker evaded)
    assert any(e.startswith("E1, E2, ...: A") for e in entries)
    noted = ax.__dict__["_uav_marks"]
    assert len(entries) == len(noted) + len(ax.__dict__["_uav_roles"]) + m


def test_the_close_up_names_its_attacker_and_has_a_legend(figure):
    _, fig = figure
    zoom = fig.axes[2]
    assert zoom.get_title().startswith("why A")
    entries = [t.get_text() for t in zoom.get_legend().get_texts()]
    assert "heading the rule chose" in entries and "velocity-obstacle cone edges" in entries


def test_labels_do_not_overlap(figure):
    m, fig = figure
    renderer = fig.canvas.get_renderer()
    for ax in (fig.axes[0], fig.axes[2]):
        boxes = [t.get_window_extent(renderer) for t in ax.texts if t.get_text()]
        names = [t.get_text() for t in ax.texts if t.get_text()]
        if ax is fig.axes[0]:
            assert {f"A{j + 1}" for j in range(m)} <= set(names)
            assert {"d1", "d2", "d3", "d4"} <= set(names)
        for (a, na), (b, nb) in itertools.combinations(zip(boxes, names, strict=True), 2):
            assert not a.overlaps(b), (na, nb)


def test_drawing_figures_leaves_the_process_backend_alone(tmp_path):
    """The figure modules select no Matplotlib backend, on import or when they write a file:
    a notebook's inline figures (or a window) go on working beside them. (A fresh process,
    with a backend other than Agg chosen first, as ``%matplotlib inline`` does.)"""
    png = tmp_path / "figure.png"
    code = f"""
import matplotlib
matplotlib.use("pdf")
import matplotlib.pyplot as plt
import uavintercept.envs.render, uavintercept.experiments.report_figures
import uavintercept.experiments.sweep.figures, uavintercept.experiments.sweep.maps
import uavintercept.hj.slices, uavintercept.viz.animation, uavintercept.viz.snapshot
print(matplotlib.get_backend())
from uavintercept.viz.style import figure
fig = figure(figsize=(2, 2))
fig.subplots().plot([0, 1], [1, 0])
fig.savefig({str(png)!r})
print(matplotlib.get_backend(), plt.get_fignums())
"""
    done = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True)
    assert done.stdout.split() == ["pdf", "pdf", "[]"], done.stdout
    assert png.read_bytes().startswith(b"\x89PNG")
