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


def vo_cone(attacker_xy, threat_xy, threat_radius_km: float):
    """The collision cone of a threat circle seen from the attacker (SPEC 1.1).

    Args:
        attacker_xy: (..., 2) attacker positions, km.
        threat_xy: (..., 2) threat (defender) positions, km, broadcastable with them.
        threat_radius_km: d, the threat circle's radius.

    Returns:
        phi (...) the line-of-sight bearing, rad; gamma (...) the cone half-angle
        arcsin(min(1, d / D)), rad; dist (...) D, km. The tangent rays are phi +- gamma.
    """
    los = np.asarray(threat_xy, float) - np.asarray(attacker_xy, float)
    dist = np.hypot(los[..., 0], los[..., 1])
    gamma = np.arcsin(np.minimum(1.0, threat_radius_km / np.maximum(dist, 1e-9)))
    return np.arctan2(los[..., 1], los[..., 0]), gamma, dist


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
        phi, gamma, dist = (float(v) for v in vo_cone(a, x, d))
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


def attacker_cell(traj: Trajectories, scenario: Scenario, e: int, k: int, j: int = 0):
    """Attacker ``j``'s Voronoi cell V_j at step ``k`` of recorded column ``e``: (n, 2) km, CCW.

    The generators are the active defenders and the other active attackers (SPEC 2.1, 10.1).
    """
    a = traj["att_pos"][k, e].astype(float)
    d = traj["def_pos"][k, e].astype(float)[traj["def_active"][k, e]]
    others = traj["att_active"][k, e].copy()
    others[j] = False
    return voronoi_cell(a[j], np.concatenate([d, a[others]]), scenario.region.as_array())


def draw_attacker_cell(ax, traj: Trajectories, scenario: Scenario, e: int, k: int) -> None:
    """Attacker 0's Voronoi cell V_a at step ``k`` (all defenders and attackers as generators)."""
    cell = attacker_cell(traj, scenario, e, k)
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
