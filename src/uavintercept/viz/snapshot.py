"""Figures from recorded trajectories: region, protected area, tracks coloured by role, fans.

Plotting is downstream: it reads a ``Trajectories`` and a ``Scenario`` and never runs the
simulation. The Agg backend is used, so no display is needed.
"""

from __future__ import annotations

from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402
from matplotlib.collections import LineCollection  # noqa: E402
from matplotlib.lines import Line2D  # noqa: E402
from matplotlib.patches import Circle, Polygon, Wedge  # noqa: E402

from uavintercept.config.scenario import Scenario  # noqa: E402
from uavintercept.records.trajectory import Trajectories  # noqa: E402
from uavintercept.strategies.base import RoleCode  # noqa: E402
from uavintercept.viz.overlays import (  # noqa: E402
    CASE_NAMES,
    draw_attacker_cell,
    draw_division,
    draw_evasion,
    evasion_moments,
    first_tracked_step,
)

ROLE_COLORS = {  # the seed's Fig. 8: area reduction green, distance reduction yellow, pursuit red
    RoleCode.SEARCH: "#1f77b4",
    RoleCode.AREA_REDUCTION: "#2ca02c",
    RoleCode.DISTANCE_REDUCTION: "#e6b800",
    RoleCode.PURSUIT: "#d62728",
    RoleCode.PURE_PURSUIT: "#ff7f0e",
    RoleCode.LOITER: "#7f7f7f",
    RoleCode.OVERLAP_AREA_REDUCTION: "#9467bd",
}
ROLE_LABELS = {
    RoleCode.SEARCH: "search",
    RoleCode.AREA_REDUCTION: "area reduction",
    RoleCode.DISTANCE_REDUCTION: "distance reduction",
    RoleCode.PURSUIT: "pursuit (Pierson)",
    RoleCode.PURE_PURSUIT: "pure pursuit",
    RoleCode.LOITER: "loiter",
    RoleCode.OVERLAP_AREA_REDUCTION: "guard, overlap mode",
}
ATTACKER_COLOR = "#000000"


def draw_world(ax, scenario: Scenario) -> None:
    """Region outline and protected area."""
    ax.add_patch(Polygon(scenario.region.as_array(), closed=True, fill=False, lw=1.2, ec="#333333"))
    pa = scenario.protected_area
    ax.add_patch(
        Circle(
            pa.center_km,
            pa.radius_km,
            fc="#9ecae1",
            ec="#3182bd",
            alpha=0.5,
            label="protected area",
        )
    )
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
        return seg, ["#1f77b4"] * len(seg)
    return seg, [ROLE_COLORS.get(RoleCode(int(r)), "#1f77b4") for r in roles[: len(seg)]]


def draw_frame(
    ax,
    traj: Trajectories,
    scenario: Scenario,
    episode: int,
    step: int | None = None,
    fans: bool = True,
    marks: bool = True,
) -> int:
    """Draw one recorded episode up to ``step`` (default: its end). Returns the step drawn."""
    e = traj.column(episode)
    last = traj.steps(episode) - 1
    k = last if step is None else min(step, last)
    draw_world(ax, scenario)
    roles = traj.data.get("defenders.role")
    def_pos, att_pos = traj["def_pos"][: k + 1, e], traj["att_pos"][: k + 1, e]
    for i in range(def_pos.shape[1]):
        seg, colors = _role_segments(def_pos[:, i], None if roles is None else roles[:k, e, i])
        ax.add_collection(LineCollection(seg, colors=colors, lw=1.4))
        ax.plot(*def_pos[-1, i], "o", ms=4, color="#1f3b73")
        ax.annotate(
            f"d{i + 1}", def_pos[-1, i], xytext=(3, 3), textcoords="offset points", fontsize=7
        )
    for j in range(att_pos.shape[1]):
        ax.plot(att_pos[:, j, 0], att_pos[:, j, 1], "--", color=ATTACKER_COLOR, lw=1.2)
        ax.plot(*att_pos[-1, j], "^", ms=6, color=ATTACKER_COLOR)
    if fans:
        _draw_fans(ax, traj, scenario, e, k)
    if marks:
        _mark_detections(ax, traj, e, k)
    ax.set_xlim(
        scenario.region.as_array()[:, 0].min() - 5, scenario.region.as_array()[:, 0].max() + 5
    )
    ax.set_ylim(
        scenario.region.as_array()[:, 1].min() - 5, scenario.region.as_array()[:, 1].max() + 5
    )
    ax.set_title(f"t = {traj['time_s'][k, e]:.1f} s", fontsize=9)
    return k


def _draw_fans(ax, traj: Trajectories, scenario: Scenario, e: int, k: int) -> None:
    ds, at = scenario.defenders.sensor, scenario.attackers.sensor
    for i in range(traj["def_pos"].shape[2]):
        draw_fan(
            ax,
            traj["def_pos"][k, e, i],
            traj["def_heading"][k, e, i],
            ds.range_km,
            ds.half_angle_deg,
            "#1f77b4",
        )
    for j in range(traj["att_pos"].shape[2]):
        if traj["att_active"][k, e, j] or k == traj.steps(traj.episodes[e]) - 1:
            draw_fan(
                ax,
                traj["att_pos"][k, e, j],
                traj["att_heading"][k, e, j],
                at.range_km,
                at.half_angle_deg,
                "#d62728",
            )


def _mark_detections(ax, traj: Trajectories, e: int, k: int) -> None:
    """Stars where the defenders first saw an attacker, diamonds where an attacker first saw."""
    for key, marker, pos_key, label in (
        ("seen_by_defenders", "*", "att_pos", "first detection by defenders"),
        ("seen_by_attackers", "D", "att_pos", "first detection by attacker"),
    ):
        if key not in traj.data:
            continue
        seen = traj[key][: k + 1, e].any(axis=(1, 2))
        hits = np.flatnonzero(seen)
        if len(hits):
            xy = traj[pos_key][hits[0], e, 0]
            ax.plot(
                *xy,
                marker,
                ms=11 if marker == "*" else 6,
                mfc="none",
                mec="#e6550d",
                mew=1.5,
                label=label,
            )


def roles_used(traj: Trajectories, episode: int) -> list[RoleCode]:
    """The roles the defenders of ``episode`` executed at some step, in code order."""
    roles = traj.data.get("defenders.role")
    if roles is None:
        return []
    return sorted({RoleCode(int(r)) for r in np.unique(roles[:, traj.column(episode)])})


def legend(ax, roles: list[RoleCode]) -> None:
    """Legend with the role colours that appear, the attacker and the marks."""
    handles = [Line2D([], [], color=ROLE_COLORS[r], lw=2, label=ROLE_LABELS[r]) for r in roles]
    handles.append(Line2D([], [], color=ATTACKER_COLOR, ls="--", label="attacker"))
    handles += [
        h
        for h in ax.get_legend_handles_labels()[0]
        if isinstance(h, Line2D) or "Voronoi" in h.get_label()
    ]
    if any(isinstance(p, Polygon) and p.get_linestyle() == ":" for p in ax.patches):
        handles.append(Line2D([], [], color="#e6b800", ls=":", label="search division"))
    ax.legend(handles=handles, loc="upper left", fontsize=7, framealpha=0.85)


def draw_evasion_zoom(
    ax, traj: Trajectories, scenario: Scenario, episode: int, k: int, half_km: float = 25.0
) -> None:
    """A close-up of one evasion: positions, fans, threat cones and the decision."""
    e = traj.column(episode)
    draw_frame(ax, traj, scenario, episode, step=k, marks=False)
    draw_evasion(ax, traj, scenario, e, k)
    a = traj["att_pos"][k, e, 0]
    ax.set_xlim(a[0] - half_km, a[0] + half_km)
    ax.set_ylim(a[1] - half_km, a[1] + half_km)
    case = int(traj["attackers.case"][k, e, 0])
    dp, dm = traj["attackers.dplus"][k, e, 0], traj["attackers.dminus"][k, e, 0]
    wish = traj["attackers.desired"][k, e, 0] - traj["att_heading"][k, e, 0]
    turn = np.degrees(np.angle(np.exp(1j * wish)))
    ax.set_title(
        f"why it turned, t = {traj['time_s'][k, e]:.0f} s: {CASE_NAMES.get(case, case)}"
        f"\nmargins CCW {np.degrees(dp):+.1f} deg, CW {np.degrees(dm):+.1f} deg; "
        f"wished turn {turn:+.1f} deg",
        fontsize=8,
    )


def snapshot(
    traj: Trajectories, scenario: Scenario, episode: int, path: Path, title: str = ""
) -> Path:
    """Write the whole-episode figure (trajectories, last-step fans, detection marks) as PNG.

    When the attacker evaded, a second panel zooms on its first evasion and explains it.
    """
    moments = evasion_moments(traj, episode)
    panels = 2 if moments else 1
    fig, axes = plt.subplots(1, panels, figsize=(7.5 * panels, 7.5), dpi=110, squeeze=False)
    ax = axes[0, 0]
    draw_division(ax, scenario)
    draw_frame(ax, traj, scenario, episode)
    e = traj.column(episode)
    k_det = first_tracked_step(traj, episode)
    if k_det is not None:
        draw_attacker_cell(ax, traj, scenario, e, k_det)
    for n, k in enumerate(moments):
        draw_evasion(ax, traj, scenario, e, k, tag=f"E{n + 1}: {traj['time_s'][k, e]:.0f} s")
    legend(ax, roles_used(traj, episode))
    if title:
        ax.set_title(title, fontsize=10)
    if moments:
        draw_evasion_zoom(axes[0, 1], traj, scenario, episode, moments[0])
    fig.tight_layout()
    fig.savefig(path)
    plt.close(fig)
    return path
