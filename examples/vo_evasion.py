"""The attacker's velocity-obstacle evasion in the five cases of the study's Figs. 4-6.

One threat; two threats whose minimal escapes turn the same way; two that turn opposite ways;
three threats within 4d of each other; three spread wider than 4d (SPEC §1.6). Each panel
shows the threat circles (radius d), the velocity-obstacle cone of each threat (relative-
velocity directions from the attacker tangent to its circle), the defenders' velocities, the
attacker's current heading and the heading chosen by :func:`uavintercept.vo_heading`.

Run:  python examples/vo_evasion.py --out vo_evasion_cases.png
"""

from __future__ import annotations

import argparse
import math
from collections.abc import Sequence
from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402
from matplotlib.patches import Circle, Polygon  # noqa: E402

from uavintercept.rules.evasion.vo import VOCase, VOExplanation, vo_explain  # noqa: E402

SPEED_KM_S = 0.3063  # both teams, SPEC §0.5
THREAT_RADIUS_KM = 5.0
ARROW_S = 40.0  # velocity arrows show 40 s of flight
ATTACKER_XY = np.array([0.0, 0.0])
ATTACKER_HEADING_RAD = 0.0
GOAL_XY = np.array([80.0, 0.0])  # the centre O of the protected area, straight ahead

# (title, defender positions km, defender headings deg)
CASES: list[tuple[str, list[list[float]], list[float]]] = [
    ("one threat", [[24.0, 3.0]], [185.0]),
    ("two threats, same side", [[22.0, 3.5], [34.0, 5.0]], [180.0, 190.0]),
    ("two threats, opposite sides", [[22.0, 3.5], [28.0, -4.0]], [180.0, 180.0]),
    ("three threats within 4d", [[22.0, 2.0], [28.0, -3.0], [33.0, 4.0]], [180.0, 170.0, 190.0]),
    ("three threats beyond 4d", [[15.0, 2.0], [30.0, -20.0], [48.0, 10.0]], [195.0, 113.0, 203.0]),
]


def explain_case(positions: list[list[float]], headings_deg: list[float]) -> VOExplanation:
    """The attacker's decision for one case (SPEC 1.6, equal speeds)."""
    return vo_explain(
        attacker_xy=ATTACKER_XY,
        attacker_heading_rad=ATTACKER_HEADING_RAD,
        attacker_speed=SPEED_KM_S,
        threats_xy=np.asarray(positions, dtype=float),
        threats_heading_rad=np.radians(headings_deg),
        threats_speed=SPEED_KM_S,
        threat_radius=THREAT_RADIUS_KM,
        goal_xy=GOAL_XY,
    )


def _arrow(ax: plt.Axes, xy: np.ndarray, heading_rad: float, length_km: float, **style) -> None:
    dx, dy = length_km * math.cos(heading_rad), length_km * math.sin(heading_rad)
    ax.annotate(
        "",
        xy=(xy[0] + dx, xy[1] + dy),
        xytext=(xy[0], xy[1]),
        arrowprops={"arrowstyle": "-|>", "lw": 1.8, "shrinkA": 0, "shrinkB": 0, **style},
    )


def _cone(ax: plt.Axes, def_xy: np.ndarray, is_threat: bool) -> None:
    """The VO cone (SPEC 1.1): u_r directions within phi +- gamma, drawn from the attacker."""
    p = def_xy - ATTACKER_XY
    dist_km = float(np.hypot(*p))
    phi = math.atan2(p[1], p[0])
    gamma = math.asin(min(1.0, THREAT_RADIUS_KM / dist_km))
    reach_km = dist_km + THREAT_RADIUS_KM  # just past the far side of the circle
    arc = np.linspace(phi - gamma, phi + gamma, 24)
    rim = ATTACKER_XY + reach_km * np.stack([np.cos(arc), np.sin(arc)], axis=1)
    color = "tab:red" if is_threat else "0.6"
    wedge = Polygon(np.vstack([ATTACKER_XY, rim]), facecolor=color, alpha=0.1, edgecolor="none")
    ax.add_patch(wedge)
    for edge in (rim[0], rim[-1]):
        ax.plot([ATTACKER_XY[0], edge[0]], [ATTACKER_XY[1], edge[1]], color=color, lw=0.9, ls="--")


def _rule_marks(ax: plt.Axes, res: VOExplanation, positions: np.ndarray) -> None:
    """Mark what the |T| >= 3 rule used: the nearest threat, or the farthest pair's midpoint."""
    idx = np.flatnonzero(res.threats)
    if res.case == VOCase.NEAREST_OF_MANY:
        nearest = idx[np.argmin(np.hypot(*(positions[idx] - ATTACKER_XY).T))]
        ax.add_patch(
            Circle(
                positions[nearest],
                1.35 * THREAT_RADIUS_KM,
                fill=False,
                color="tab:purple",
                lw=1.2,
                ls=":",
            )
        )
        ax.annotate("nearest", positions[nearest] + [0.0, 7.5], ha="center", color="tab:purple")
    elif res.case == VOCase.MIDPOINT:
        pairs = [
            (np.hypot(*(positions[i] - positions[j])), i, j) for i in idx for j in idx if i < j
        ]
        _, i, j = max(pairs)
        mid = 0.5 * (positions[i] + positions[j])
        ax.plot(*positions[[i, j]].T, color="tab:purple", lw=1.0, ls=":")
        ax.plot(*mid, "x", color="tab:purple", ms=9, mew=2)
        ax.annotate("midpoint of the\nfarthest pair", mid + [1.5, 1.5], color="tab:purple")
        ax.plot(*np.stack([ATTACKER_XY, mid]).T, color="tab:green", lw=1.0, ls=":")


def draw_case(ax: plt.Axes, title: str, positions: list[list[float]], headings_deg: list[float]):
    """One panel: circles, cones, velocities, current and chosen headings."""
    res = explain_case(positions, headings_deg)
    pos = np.asarray(positions, dtype=float)
    step_km = SPEED_KM_S * ARROW_S
    for def_xy, heading_deg, is_threat in zip(pos, headings_deg, res.threats, strict=True):
        color = "tab:red" if is_threat else "0.5"
        _cone(ax, def_xy, bool(is_threat))
        ax.add_patch(Circle(def_xy, THREAT_RADIUS_KM, fill=False, color=color, lw=1.2))
        ax.plot(*def_xy, "o", color=color, ms=5)
        _arrow(ax, def_xy, math.radians(heading_deg), step_km, color=color)
    _rule_marks(ax, res, pos)
    if res.case == VOCase.ONE_THREAT:  # the corrected relative velocity rides the cone's edge
        u_r = SPEED_KM_S * np.array([math.cos(res.heading_rad), math.sin(res.heading_rad)])
        u_r -= SPEED_KM_S * np.array(
            [math.cos(math.radians(headings_deg[0])), math.sin(math.radians(headings_deg[0]))]
        )
        _arrow(
            ax,
            ATTACKER_XY,
            math.atan2(u_r[1], u_r[0]),
            ARROW_S * float(np.hypot(*u_r)),
            color="tab:green",
            ls=":",
            lw=1.4,
        )
    _arrow(ax, ATTACKER_XY, ATTACKER_HEADING_RAD, step_km, color="black")
    _arrow(ax, ATTACKER_XY, res.heading_rad, step_km, color="tab:green")
    ax.plot(*ATTACKER_XY, "^", color="black", ms=8)
    turn_deg = math.degrees(res.heading_rad - ATTACKER_HEADING_RAD)
    ax.set_title(f"{title}\n{res.case.name}: turn {turn_deg:+.1f} deg", fontsize=10)
    ax.set_aspect("equal")
    ax.set_xlim(-6, 56)
    ax.set_ylim(-26, 22)
    ax.set_xlabel("x (km)")
    ax.set_ylabel("y (km)")
    ax.grid(alpha=0.3)
    return res


def _legend(ax: plt.Axes) -> None:
    ax.axis("off")
    handles = [
        plt.Line2D([], [], color="black", lw=1.8, label="attacker heading now (toward O)"),
        plt.Line2D([], [], color="tab:green", lw=1.8, label="chosen heading (before turn limit)"),
        plt.Line2D([], [], color="tab:green", lw=1.4, ls=":", label="relative velocity after it"),
        plt.Line2D([], [], color="tab:red", lw=1.2, label="threat: circle of radius d, velocity"),
        Polygon(
            [[0, 0]],
            facecolor="tab:red",
            alpha=0.2,
            edgecolor="tab:red",
            ls="--",
            label="VO cone: u_r directions hitting the circle",
        ),
        plt.Line2D([], [], color="tab:purple", lw=1.2, ls=":", label="|T| >= 3 rule"),
    ]
    ax.legend(handles=handles, loc="center", frameon=False, fontsize=10)
    ax.text(
        0.5,
        0.02,
        f"equal speeds {SPEED_KM_S} km/s; arrows: {ARROW_S:.0f} s of flight",
        ha="center",
        transform=ax.transAxes,
        fontsize=9,
        color="0.3",
    )


def main(argv: Sequence[str] | None = None) -> Path:
    """Draw the five-panel figure; return the path written."""
    parser = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    parser.add_argument("--out", type=Path, default=Path("vo_evasion_cases.png"))
    args = parser.parse_args(argv)
    fig, axes = plt.subplots(2, 3, figsize=(15.0, 9.0))
    for ax, (title, positions, headings) in zip(axes.flat, CASES, strict=False):
        draw_case(ax, title, positions, headings)
    _legend(axes.flat[-1])
    fig.suptitle(
        f"Velocity-obstacle evasion (SPEC 1.6): the study's Fig. 4-6 cases, "
        f"d = {THREAT_RADIUS_KM:.0f} km"
    )
    fig.tight_layout()
    args.out.parent.mkdir(parents=True, exist_ok=True)
    fig.savefig(args.out, dpi=100)
    plt.close(fig)
    return args.out


if __name__ == "__main__":
    print(main())
