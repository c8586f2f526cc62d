"""Figures from recorded trajectories: region, protected area, tracks coloured by role, fans.

Plotting is downstream: it reads a ``Trajectories`` and a ``Scenario`` and never runs the
simulation. Its figures are drawn on their own Agg canvas (:func:`uavintercept.viz.style.figure`):
no display is needed, and pyplot's backend is left as it is. Colours and the legend come from
:mod:`uavintercept.viz.style`; labels are placed apart by :mod:`uavintercept.viz.labels`.
"""

from __future__ import annotations

import textwrap
from pathlib import Path

import numpy as np
from matplotlib.collections import LineCollection
from matplotlib.patches import Circle, Polygon, Wedge

from uavintercept.config.scenario import Scenario
from uavintercept.records.trajectory import Trajectories
from uavintercept.strategies.base import RoleCode
from uavintercept.viz.labels import Label, place_labels
from uavintercept.viz.overlays import (
    CASE_NAMES,
    draw_assignment,
    draw_attacker_cell,
    draw_division,
    draw_evasion,
    evasion_moments,
    first_evader,
    first_tracked,
)
from uavintercept.viz.style import (  # noqa: F401  (ROLE_* and ATTACKER_COLOR: re-exported)
    ATTACKER_COLOR,
    DEFENDER_COLOR,
    PROTECTED_EDGE,
    PROTECTED_FILL,
    REGION_EDGE,
    ROLE_COLORS,
    ROLE_LABELS,
    attacker_color,
    attacker_name,
    defender_name,
    figure,
    legend_items,
    note,
    note_attacker,
    note_role,
)

MAP_IN = (7.5, 7.0)  # the map's column: width, and the map's height, inches
LEGEND_IN = 3.3  # the legend's column, inches
LEGEND_CHARS = 50  # a longer label of the map's legend wraps: it would run into the close-up
ZOOM_IN = (5.6, 2.2)  # the close-up's column: width, and the room below it for its legend
HEIGHT_IN = 8.2


def draw_world(ax, scenario: Scenario) -> None:
    """Region outline and protected area."""
    ax.add_patch(
        Polygon(scenario.region.as_array(), closed=True, fill=False, lw=1.2, ec=REGION_EDGE)
    )
    pa = scenario.protected_area
    ax.add_patch(
        Circle(pa.center_km, pa.radius_km, fc=PROTECTED_FILL, ec=PROTECTED_EDGE, alpha=0.5)
    )
    note(ax, "region", REGION_EDGE)
    note(ax, "protected", PROTECTED_EDGE)
    ax.set_aspect("equal")
    ax.set_xlabel("x (km)")
    ax.set_ylabel("y (km)")


def draw_fan(ax, xy, heading_rad: float, range_km: float, half_angle_deg: float, color: str):
    """A translucent sensor fan."""
    h = np.degrees(heading_rad)
    ax.add_patch(
        Wedge(
            xy,
            range_km,
            h - half_angle_deg,
            h + half_angle_deg,
            fc=color,
            alpha=0.12,
            ec=color,
            lw=0.6,
        )
    )


def _role_segments(xy: np.ndarray, roles: np.ndarray | None):
    seg = np.stack([xy[:-1], xy[1:]], axis=1)
    if roles is None:
        return seg, [ROLE_COLORS[RoleCode.SEARCH]] * len(seg), []
    codes = [RoleCode(int(r)) for r in roles[: len(seg)]]
    return seg, [ROLE_COLORS.get(c, ROLE_COLORS[RoleCode.SEARCH]) for c in codes], set(codes)


def draw_frame(
    ax,
    traj: Trajectories,
    scenario: Scenario,
    episode: int,
    step: int | None = None,
    fans: bool = True,
    marks: bool = True,
    labels: list[Label] | None = None,
) -> int:
    """Draw one recorded episode up to ``step`` (default: its end). Returns the step drawn.

    Defender tracks take their role's colour, each attacker its own (dashed). The names
    d1, ..., A1, ... at the last positions are appended to ``labels`` for
    :func:`~uavintercept.viz.labels.place_labels` (drawn at once, unplaced, when None).
    """
    e = traj.column(episode)
    last = traj.steps(episode) - 1
    k = last if step is None else min(step, last)
    draw_world(ax, scenario)
    roles = traj.data.get("defenders.role")
    def_pos, att_pos = traj["def_pos"][: k + 1, e], traj["att_pos"][: k + 1, e]
    names: list[Label] = []
    for i in range(def_pos.shape[1]):
        seg, colors, used = _role_segments(
            def_pos[:, i], None if roles is None else roles[:k, e, i]
        )
        ax.add_collection(LineCollection(seg, colors=colors, lw=1.4))
        for r in used or [RoleCode.SEARCH]:
            note_role(ax, r)
        ax.plot(*def_pos[-1, i], "o", ms=4, color=DEFENDER_COLOR)
        names.append(Label(defender_name(i), tuple(def_pos[-1, i]), DEFENDER_COLOR))
    note(ax, "defender", DEFENDER_COLOR)
    for j in range(att_pos.shape[1]):
        c = attacker_color(j)
        ax.plot(att_pos[:, j, 0], att_pos[:, j, 1], "--", color=c, lw=1.2)
        ax.plot(*att_pos[-1, j], "^", ms=6, color=c)
        note_attacker(ax, j)
        names.append(Label(attacker_name(j), tuple(att_pos[-1, j]), c, weight="bold"))
    if fans:
        _draw_fans(ax, traj, scenario, e, k)
    if marks:
        _mark_detections(ax, traj, e, k)
    region = scenario.region.as_array()
    ax.set_xlim(region[:, 0].min() - 5, region[:, 0].max() + 5)
    ax.set_ylim(region[:, 1].min() - 5, region[:, 1].max() + 5)
    ax.set_title(f"t = {traj['time_s'][k, e]:.1f} s", fontsize=9)
    if labels is None:
        for lab in names:
            ax.annotate(lab.text, lab.xy, xytext=(3, 3), textcoords="offset points",
                        fontsize=lab.fontsize, color=lab.color, weight=lab.weight)  # fmt: skip
    else:
        labels.extend(names)
    return k


def _draw_fans(ax, traj: Trajectories, scenario: Scenario, e: int, k: int) -> None:
    ds, at = scenario.defenders.sensor, scenario.attackers.sensor
    for i in range(traj["def_pos"].shape[2]):
        xy, h = traj["def_pos"][k, e, i], traj["def_heading"][k, e, i]
        draw_fan(ax, xy, h, ds.range_km, ds.half_angle_deg, DEFENDER_COLOR)
    note(ax, "defender fan", DEFENDER_COLOR)
    for j in range(traj["att_pos"].shape[2]):
        if traj["att_active"][k, e, j] or k == traj.steps(traj.episodes[e]) - 1:
            xy, h = traj["att_pos"][k, e, j], traj["att_heading"][k, e, j]
            draw_fan(ax, xy, h, at.range_km, at.half_angle_deg, attacker_color(j))
            note(ax, "attacker fan", attacker_color(j))


def _mark_detections(ax, traj: Trajectories, e: int, k: int) -> None:
    """Stars where the defenders first saw each attacker, diamonds where each attacker first
    saw a defender, in the attacker's colour."""
    for key, marker, kind, axes in (
        ("seen_by_defenders", "*", "detected", 1),  # (T, N, M): any defender saw j
        ("seen_by_attackers", "D", "detects", 2),  # (T, M, N): j saw any defender
    ):
        if key not in traj.data:
            continue
        seen = traj[key][: k + 1, e].any(axis=axes)  # (T, M)
        for j in range(seen.shape[1]):
            hits = np.flatnonzero(seen[:, j])
            if len(hits):
                c = attacker_color(j)
                xy = traj["att_pos"][hits[0], e, j]
                ax.plot(*xy, marker, ms=11 if marker == "*" else 6, mfc="none", mec=c, mew=1.5)
                note(ax, kind, c)


def roles_used(traj: Trajectories, episode: int) -> list[RoleCode]:
    """The roles the defenders of ``episode`` executed at some step, in code order."""
    roles = traj.data.get("defenders.role")
    if roles is None:
        return []
    return sorted({RoleCode(int(r)) for r in np.unique(roles[:, traj.column(episode)])})


def legend(ax, roles: list[RoleCode] | None = None, **kwargs) -> None:
    """A legend naming every mark drawn on ``ax`` (``style.legend_items``); ``roles`` adds
    roles not drawn on this axes (e.g. flown later in the episode), ``kwargs`` go to
    ``ax.legend`` (default: upper left, inside)."""
    for r in roles or ():
        note_role(ax, r)
    handles, labels = legend_items(ax)
    opts = dict(loc="upper left", fontsize=7, framealpha=0.85)
    ax.legend(handles, labels, **{**opts, **kwargs})


def draw_evasion_zoom(
    ax, traj: Trajectories, scenario: Scenario, episode: int, k: int, attacker: int = 0,
    half_km: float = 25.0, labels: list[Label] | None = None,
) -> None:  # fmt: skip
    """A close-up of one evasion of ``attacker``: positions, fans, threat cones and the
    decision, titled with the attacker's name."""
    e = traj.column(episode)
    draw_frame(ax, traj, scenario, episode, step=k, marks=False, labels=labels)
    draw_evasion(ax, traj, scenario, e, k, attacker=attacker)
    a = traj["att_pos"][k, e, attacker]
    ax.set_xlim(a[0] - half_km, a[0] + half_km)
    ax.set_ylim(a[1] - half_km, a[1] + half_km)
    case = int(traj["attackers.case"][k, e, attacker])
    dp, dm = traj["attackers.dplus"][k, e, attacker], traj["attackers.dminus"][k, e, attacker]
    wish = traj["attackers.desired"][k, e, attacker] - traj["att_heading"][k, e, attacker]
    turn = np.degrees(np.angle(np.exp(1j * wish)))
    ax.set_title(
        f"why {attacker_name(attacker)} turned, t = {traj['time_s'][k, e]:.0f} s: "
        f"{CASE_NAMES.get(case, case)}\nescape margins: counter-clockwise {np.degrees(dp):+.1f}"
        f" deg, clockwise {np.degrees(dm):+.1f} deg\nwished turn {turn:+.1f} deg",
        fontsize=8,
    )


def snapshot(
    traj: Trajectories, scenario: Scenario, episode: int, path: Path, title: str = ""
) -> Path:
    """Write the whole-episode figure (``snapshot_figure``) as PNG."""
    fig = snapshot_figure(traj, scenario, episode, title)
    fig.savefig(path)
    return path


def snapshot_figure(traj: Trajectories, scenario: Scenario, episode: int, title: str = ""):
    """The whole-episode figure (trajectories, last-step fans, detection marks), with a
    legend beside the map naming every mark.

    When an attacker evaded, its first evasions are marked E1, E2, ... on the map, and a
    second panel zooms on its first evasion, names it and explains the turn, with a legend.
    The figure's axes are [map, legend, close-up (if any)].
    """
    evader = first_evader(traj, episode)
    moments = [] if evader is None else evasion_moments(traj, episode, attacker=evader)
    # a fixed layout (inches): map, its legend, the close-up with its legend below; no layout
    # engine, so the labels are placed on the final positions and the figure is drawn once
    width = MAP_IN[0] + LEGEND_IN + (ZOOM_IN[0] if moments else 0.0)
    fig = figure(figsize=(width, HEIGHT_IN), dpi=110)

    def rect(x0: float, y0: float, w: float, h: float) -> tuple:
        return (x0 / width, y0 / HEIGHT_IN, w / width, h / HEIGHT_IN)

    ax = fig.add_axes(rect(0.7, 0.6, MAP_IN[0] - 1.0, MAP_IN[1]))
    side = fig.add_axes(rect(MAP_IN[0], 0.3, LEGEND_IN, HEIGHT_IN - 0.6))
    side.axis("off")
    names: list[Label] = []
    draw_division(ax, scenario)
    draw_frame(ax, traj, scenario, episode, labels=names)
    e = traj.column(episode)
    tracked = first_tracked(traj, episode)
    if tracked is not None:
        draw_attacker_cell(ax, traj, scenario, e, tracked[0], attacker=tracked[1])
    draw_assignment(ax, traj, e)
    c = attacker_color(0 if evader is None else evader)
    for n, k in enumerate(moments):
        draw_evasion(ax, traj, scenario, e, k, attacker=evader)
        xy = tuple(traj["att_pos"][k, e, evader])
        names.append(Label(f"E{n + 1}: {traj['time_s'][k, e]:.0f} s", xy, c, fontsize=8))
        note(ax, "evasion", c, f"E1, E2, ...: {attacker_name(evader)}'s first evasions")
    handles, labels = legend_items(ax)
    labels = [textwrap.fill(lab, LEGEND_CHARS, subsequent_indent="  ") for lab in labels]
    side.legend(handles, labels, loc="upper left", fontsize=7.5, frameon=False, title="map")
    if title:
        ax.set_title(title, fontsize=10)
    place_labels(ax, names)
    if moments:
        x0 = MAP_IN[0] + LEGEND_IN + 0.7
        zax = fig.add_axes(rect(x0, ZOOM_IN[1], ZOOM_IN[0] - 0.9, HEIGHT_IN - ZOOM_IN[1] - 0.8))
        zoom_names: list[Label] = []
        draw_evasion_zoom(
            zax, traj, scenario, episode, moments[0], attacker=evader, labels=zoom_names
        )
        skip = ("region", "protected", "division", "sweep")  # (and the tracks: see "map")
        zh, zl = legend_items(zax, skip=skip, tracks=False)
        zax.legend(zh, zl, loc="upper center", bbox_to_anchor=(0.5, -0.09), ncol=2, fontsize=7,
                   frameon=False, title="close-up (tracks as on the map)")  # fmt: skip
        place_labels(zax, [lab for lab in zoom_names if _inside(zax, lab.xy)])
    return fig


def _inside(ax, xy) -> bool:
    (x0, x1), (y0, y1) = ax.get_xlim(), ax.get_ylim()
    return x0 <= xy[0] <= x1 and y0 <= xy[1] <= y1
