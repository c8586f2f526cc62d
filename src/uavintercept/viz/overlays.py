"""Overlays that explain decisions: velocity-obstacle cones, the search division, sweeps,
an attacker's Voronoi cell, a track's 2-sigma ellipse, and a swarm's assignment. Downstream
of the simulation, like ``snapshot``.

Every overlay of an attacker is drawn in that attacker's colour (``style.attacker_color``) and
noted for the legend (``style.note``).
"""

from __future__ import annotations

import numpy as np
from matplotlib.patches import Circle, Polygon

from uavintercept.config.scenario import Scenario
from uavintercept.records.trajectory import Trajectories
from uavintercept.rules.checked_geometry import voronoi_cell
from uavintercept.viz.style import (
    CELL_EDGE,
    CELL_FILL,
    DEFENDER_COLOR,
    DIVISION_COLOR,
    SWEEP_COLOR,
    attacker_color,
    attacker_name,
    note,
)


def evasion_moments(
    traj: Trajectories, episode: int, count: int = 3, gap_s: float = 30.0, attacker: int = 0
) -> list[int]:
    """Steps at which ``attacker`` starts evading a new threat set (at most ``count``, at
    least ``gap_s`` apart)."""
    if "attackers.threats" not in traj.data:
        return []
    e = traj.column(episode)
    threats = traj["attackers.threats"][: traj.steps(episode), e, attacker]  # (T, N)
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


def sigma_ellipse(cov_xx, cov_xy, cov_yy, sigmas: float = 2.0):
    """The ``sigmas``-sigma ellipse of a 2-D Gaussian position with covariance
    [[xx, xy], [xy, yy]] (km^2; a track's ``track_cov``, SPEC 12.2).

    The eigenvalues of the symmetric 2 x 2 matrix, lambda = (xx + yy) / 2 +- sqrt(((xx - yy) /
    2)^2 + xy^2), give the semi-axes ``sigmas * sqrt(lambda)``; the major axis is at
    theta = atan2(2 xy, xx - yy) / 2 (an isotropic covariance: a circle, theta = 0). Rounding
    can make the smaller eigenvalue a hair negative: it is taken as 0.

    Returns:
        major, minor (...) km, major >= minor >= 0; theta (...) rad, the major axis's
        direction, counter-clockwise from +x, in [-pi/2, pi/2].
    """
    xx, xy, yy = (np.asarray(v, float) for v in (cov_xx, cov_xy, cov_yy))
    mean, half_diff = (xx + yy) / 2, (xx - yy) / 2
    radius = np.hypot(half_diff, xy)
    major = sigmas * np.sqrt(np.maximum(mean + radius, 0.0))
    minor = sigmas * np.sqrt(np.maximum(mean - radius, 0.0))
    return major, minor, np.arctan2(2 * xy, xx - yy) / 2


def first_evader(traj: Trajectories, episode: int) -> int | None:
    """The attacker that evaded first (the lowest index on a tie); None if none evaded."""
    firsts = []
    for j in range(traj["att_pos"].shape[2]):
        moments = evasion_moments(traj, episode, count=1, attacker=j)
        if moments:
            firsts.append((moments[0], j))
    return min(firsts)[1] if firsts else None


def draw_evasion(
    ax, traj: Trajectories, scenario: Scenario, e: int, k: int, attacker: int = 0
) -> None:
    """Threat circles and velocity-obstacle cones of ``attacker``'s threats at step ``k``,
    with its heading (solid arrow), the heading the rule chose (dashed arrow) and each
    threat's heading (a dark blue arrow from the defender), all in the attacker's colour."""
    d = scenario.threat_radius_km
    color = attacker_color(attacker)
    a = traj["att_pos"][k, e, attacker].astype(float)
    for i in np.flatnonzero(traj["attackers.threats"][k, e, attacker]):
        x = traj["def_pos"][k, e, i].astype(float)
        ax.add_patch(Circle(x, d, fill=False, ec=color, lw=1.0, ls=":"))
        hd = float(traj["def_heading"][k, e, i])  # the threat's velocity direction
        ax.annotate(
            "",
            x + 6.0 * np.array([np.cos(hd), np.sin(hd)]),
            x,
            arrowprops=dict(arrowstyle="->", color=DEFENDER_COLOR, lw=1.0),
        )
        phi, gamma, dist = (float(v) for v in vo_cone(a, x, d))
        reach = max(dist, d) * 1.3
        for side in (-1, 1):  # the cone's two tangent rays, SPEC 1.1 gamma = arcsin(d / D)
            ang = phi + side * gamma
            ax.plot(
                [a[0], a[0] + reach * np.cos(ang)],
                [a[1], a[1] + reach * np.sin(ang)],
                color=color,
                lw=0.7,
                alpha=0.8,
            )
        note(ax, "threat", color)
        note(ax, "cone", color)
        note(ax, "threat heading", DEFENDER_COLOR)
    arrow = 12.0
    for key, style, kind in (
        ("att_heading", "-", "heading"),
        ("attackers.desired", "--", "chosen"),
    ):
        h = float(traj[key][k, e, attacker])
        ax.annotate(
            "",
            a + arrow * np.array([np.cos(h), np.sin(h)]),
            a,
            arrowprops=dict(arrowstyle="->", color=color, ls=style, lw=1.1),
        )
        note(ax, kind, color)


CASE_NAMES = {
    0: "no threat",
    1: "one threat",
    2: "two threats",
    3: "nearest of many",
    4: "midpoint of farthest pair",
    5: "union of many",
}


def draw_division(ax, scenario: Scenario) -> None:
    """The searched region's anchored division (dotted grey) and each defender's planned
    sweep (thin dashed light blue)."""
    from uavintercept.rules.search.plan import SearchPlan

    try:
        plan = SearchPlan.from_scenario(scenario)
    except ValueError:
        return
    for piece in plan.pieces:
        ax.add_patch(Polygon(piece, closed=True, fill=False, ec=DIVISION_COLOR, ls=":", lw=1.3))
    note(ax, "division", DIVISION_COLOR)
    for i in range(len(plan.pieces)):
        wp = plan.waypoints[i, : plan.counts[i]]
        ax.plot(wp[:, 0], wp[:, 1], ls="--", lw=0.5, color=SWEEP_COLOR, alpha=0.8)
    if len(plan.pieces):
        note(ax, "sweep", SWEEP_COLOR)


def first_tracked_step(traj: Trajectories, episode: int, attacker: int = 0) -> int | None:
    """First recorded step at which the defenders track ``attacker``."""
    if "tracked" not in traj.data:
        return None
    e = traj.column(episode)
    hits = np.flatnonzero(traj["tracked"][: traj.steps(episode), e, attacker])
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


def first_tracked(traj: Trajectories, episode: int) -> tuple[int, int] | None:
    """(step, attacker) of the first track of any attacker (the lowest index on a tie)."""
    found = []
    for j in range(traj["att_pos"].shape[2]):
        k = first_tracked_step(traj, episode, attacker=j)
        if k is not None:
            found.append((k, j))
    return min(found) if found else None


def draw_attacker_cell(
    ax, traj: Trajectories, scenario: Scenario, e: int, k: int, attacker: int = 0, when: bool = True
) -> None:
    """``attacker``'s Voronoi cell V_a at step ``k`` (every defender and every other active
    attacker a generator); ``when`` puts the time in its legend label."""
    cell = attacker_cell(traj, scenario, e, k, attacker)
    if len(cell) >= 3:
        ax.add_patch(
            Polygon(cell, closed=True, fc=CELL_FILL, ec=CELL_EDGE, alpha=0.45, lw=1.0, zorder=0.9)
        )
        label = f"{attacker_name(attacker)}'s Voronoi cell"
        label += f" when first tracked, t = {traj['time_s'][k, e]:.0f} s" if when else ""
        note(ax, "cell", CELL_EDGE, label)


def assignment_step(traj: Trajectories, e: int) -> int | None:
    """The step of column ``e`` at which the most attackers in play have a defender acting
    on them (``defenders.target``; the first of equals), or None: no swarm (one attacker) or
    no assignment recorded."""
    target = traj.data.get("defenders.target")
    if target is None or traj["att_active"].shape[2] < 2:
        return None
    n = traj.steps(traj.episodes[e])
    tg, active = target[:n, e], traj["att_active"][:n, e]  # (T, N), (T, M)
    M = active.shape[1]
    covered = np.stack([(tg == j).any(axis=1) & active[:, j] for j in range(M)], -1).sum(-1)
    return int(np.argmax(covered)) if covered.max() > 0 else None


def draw_assignment(ax, traj: Trajectories, e: int) -> None:
    """Swarms (SPEC 11.3): at the step when the most attackers have a defender
    (:func:`assignment_step`), a thin line from each defender to the attacker it acts on, in
    that attacker's colour, both at their positions of that step."""
    k = assignment_step(traj, e)
    if k is None:
        return
    tg, dpos, apos = traj["defenders.target"][k, e], traj["def_pos"][k, e], traj["att_pos"][k, e]
    t = traj["time_s"][k, e]
    for i, j in enumerate(tg):
        if j >= 0 and traj["att_active"][k, e, j]:
            c = attacker_color(int(j))
            ax.plot(*np.stack([dpos[i], apos[j]]).T, "-", color=c, lw=0.7, alpha=0.7)
            ax.plot(*dpos[i], ".", color=c, ms=3, alpha=0.7)
            note(ax, "assignment", c, f"defender to its assigned attacker, t = {t:.0f} s")
