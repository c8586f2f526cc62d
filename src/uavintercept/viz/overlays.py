"""Overlays that explain decisions: velocity-obstacle cones, the search division, sweeps,
and the attacker's Voronoi cell. Downstream of the simulation, like ``plotting``."""

from __future__ import annotations

import numpy as np
from matplotlib.patches import Circle, Polygon

from uavintercept.config.scenario import Scenario
from uavintercept.records.trajectory import Trajectories
from uavintercept.rules.geometry import voronoi_cell


def evasion_moments(traj: Trajectories, episode: int, count: int = 3, gap_s: float = 30.0):
    """Steps at which the attacker starts evading a new threat set (at most ``count``, at
    least ``gap_s`` apart)."""
    if "attackers.threats" not in traj.data:
        return []
    e = traj.column(episode)
    threats = traj["attackers.threats"][: traj.steps(episode), e, 0]  # (T, N)
    time = traj["time_s"][:, e]
    prev = np.zeros(threats.shape[1], bool)
    moments: list[int] = []
    for k, row in enumerate(threats):
        if (row & ~prev).any() and (not moments or time[k] - time[moments[-1]] >= gap_s):
            moments.append(k)
        prev = row
    return moments[:count]


def draw_evasion(ax, traj: Trajectories, scenario: Scenario, e: int, k: int, tag: str = "") -> None:
    """Threat circles and velocity-obstacle cones of attacker 0's threats at step ``k``,
    with its heading (solid arrow) and the heading the rule chose (dashed arrow)."""
    d = scenario.threat_radius_km
    a = traj["att_pos"][k, e, 0].astype(float)
    for i in np.flatnonzero(traj["attackers.threats"][k, e, 0]):
        x = traj["def_pos"][k, e, i].astype(float)
        ax.add_patch(Circle(x, d, fill=False, ec="#d62728", lw=1.0, ls=":"))
        hd = float(traj["def_heading"][k, e, i])  # the threat's velocity direction
        ax.annotate(
            "",
            x + 6.0 * np.array([np.cos(hd), np.sin(hd)]),
            x,
            arrowprops=dict(arrowstyle="->", color="#1f3b73", lw=1.0),
        )
        los = x - a
        dist = float(np.hypot(*los))
        gamma = np.arcsin(min(1.0, d / max(dist, 1e-9)))
        phi = np.arctan2(los[1], los[0])
        reach = max(dist, d) * 1.3
        for side in (-1, 1):  # the cone's two tangent rays, SPEC 1.1 gamma = arcsin(d / D)
            ang = phi + side * gamma
            ax.plot(
                [a[0], a[0] + reach * np.cos(ang)],
                [a[1], a[1] + reach * np.sin(ang)],
                color="#d62728",
                lw=0.7,
                alpha=0.8,
            )
    arrow = 12.0
    for key, style in (("att_heading", "-"), ("attackers.desired", "--")):
        h = float(traj[key][k, e, 0])
        ax.annotate(
            "",
            a + arrow * np.array([np.cos(h), np.sin(h)]),
            a,
            arrowprops=dict(arrowstyle="->", color="#000000", ls=style, lw=1.1),
        )
    if tag:
        ax.annotate(
            tag, a, xytext=(-14, -14), textcoords="offset points", fontsize=8, color="#d62728"
        )


CASE_NAMES = {
    0: "no threat",
    1: "one threat",
    2: "two threats",
    3: "nearest of many",
    4: "midpoint of farthest pair",
    5: "union of many",
}


def draw_division(ax, scenario: Scenario) -> None:
    """The searched region and its anchored division (the seed's yellow dotted lines), and
    each defender's planned sweep (thin dashed)."""
    from uavintercept.rules.search.plan import SearchPlan

    try:
        plan = SearchPlan.from_scenario(scenario)
    except ValueError:
        return
    for piece in plan.pieces:
        ax.add_patch(Polygon(piece, closed=True, fill=False, ec="#e6b800", ls=":", lw=1.3))
    for i in range(len(plan.pieces)):
        wp = plan.waypoints[i, : plan.counts[i]]
        ax.plot(wp[:, 0], wp[:, 1], ls="--", lw=0.5, color="#6baed6", alpha=0.8)


def first_tracked_step(traj: Trajectories, episode: int) -> int | None:
    """First recorded step at which the defenders track attacker 0."""
    if "tracked" not in traj.data:
        return None
    e = traj.column(episode)
    hits = np.flatnonzero(traj["tracked"][: traj.steps(episode), e, 0])
    return int(hits[0]) if len(hits) else None


def draw_attacker_cell(ax, traj: Trajectories, scenario: Scenario, e: int, k: int) -> None:
    """Attacker 0's Voronoi cell V_a at step ``k`` (all defenders and attackers as generators)."""
    a = traj["att_pos"][k, e].astype(float)
    d = traj["def_pos"][k, e].astype(float)
    active = traj["att_active"][k, e]
    others = np.concatenate([d, a[1:][active[1:]]])
    cell = voronoi_cell(a[0], others, scenario.region.as_array())
    if len(cell) >= 3:
        ax.add_patch(
            Polygon(
                cell,
                closed=True,
                fc="#fdae6b",
                ec="#e6550d",
                alpha=0.25,
                lw=1.0,
                label=f"attacker's Voronoi cell, t = {traj['time_s'][k, e]:.0f} s",
            )
        )
