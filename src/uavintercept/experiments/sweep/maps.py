"""Outcome maps: the region coloured by what happens to an attacker starting at each point.

A sweep over the attackers' start (``attacker_start.x_km`` x ``.y_km``, or ``.bearing_deg``
x ``.distance_km`` from O) with the defenders fixed. Each cell is drawn as the patch of the
region around its start point (between the midpoints to its neighbours on the grid; a dot for
sampled starts), coloured by its outcome shares mixed: green captured, red breached, grey
timed out, so a cell where half the episodes were captured and half breached is olive. The
second panel is the median interception time of the captured episodes (blank where none was
captured); in a paired sweep, a mix per arm and the median Delta T. The region's outline, the
protected area and the defenders' starts are drawn on top. One figure per value of any other
axis.
"""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np
import pandas as pd
from matplotlib import colormaps
from matplotlib.collections import PolyCollection
from matplotlib.colors import to_rgb
from matplotlib.lines import Line2D
from matplotlib.patches import Circle, Patch, Polygon

from uavintercept.config.scenario import Scenario
from uavintercept.experiments.sweep.design import Axis
from uavintercept.experiments.sweep.figures import OUTCOME_COLORS, arms_of, norm
from uavintercept.experiments.sweep.model import START_KEYS, START_XY
from uavintercept.rules.search.partition import chord_anchors
from uavintercept.viz.style import figure

ARC_POINTS = 8  # points per arc of a bearing x distance patch


def _edges(values: np.ndarray) -> np.ndarray:
    """Cell boundaries between sorted grid values (midpoints; half a step beyond the ends)."""
    v = np.unique(values)
    if len(v) == 1:
        return np.array([v[0] - 0.5, v[0] + 0.5])
    mid = (v[1:] + v[:-1]) / 2
    return np.concatenate([[v[0] - (mid[0] - v[0])], mid, [v[-1] + (v[-1] - mid[-1])]])


def _patches(a: np.ndarray, b: np.ndarray, polar: bool, center) -> list[np.ndarray]:
    """One polygon (K, 2) in km per cell around its grid point (a, b)."""
    ea, eb = _edges(a), _edges(b)
    ua, ub = np.unique(a), np.unique(b)
    polys = []
    for x, y in zip(a, b, strict=True):
        i, j = np.searchsorted(ua, x), np.searchsorted(ub, y)
        a0, a1, b0, b1 = ea[i], ea[i + 1], eb[j], eb[j + 1]
        if not polar:
            polys.append(np.array([[a0, b0], [a1, b0], [a1, b1], [a0, b1]]))
            continue
        beta = np.radians(np.linspace(a0, a1, ARC_POINTS))
        r0, r1 = max(b0, 0.0), b1
        ring = np.concatenate([r0 * _unit(beta), r1 * _unit(beta[::-1])])
        polys.append(ring + np.asarray(center))
    return polys


def _unit(beta: np.ndarray) -> np.ndarray:
    return np.stack([np.cos(beta), np.sin(beta)], axis=1)


def start_points(cells: pd.DataFrame, polar: bool, center) -> np.ndarray:
    """The cells' start points (C, 2), km."""
    if not polar:
        return cells[list(START_XY)].to_numpy(np.float64)
    beta = np.radians(cells["attacker_start.bearing_deg"].to_numpy(np.float64))
    r = cells["attacker_start.distance_km"].to_numpy(np.float64)
    return np.asarray(center) + r[:, None] * _unit(beta)


def outcome_mix(cells: pd.DataFrame, sfx: str) -> np.ndarray:
    """(C, 3) RGB colours: the outcome colours weighted by the cells' shares."""
    rgb = np.zeros((len(cells), 3))
    for name, color in OUTCOME_COLORS.items():
        rgb += cells[f"{name}_share{sfx}"].to_numpy()[:, None] * np.array(to_rgb(color))
    return np.clip(rgb, 0, 1)


def draw_layout(ax, scenario: Scenario) -> None:
    """Region outline, protected area, O and the defenders' starts."""
    ax.add_patch(Polygon(scenario.region.as_array(), closed=True, fill=False, lw=1.2, ec="#222222"))
    pa = scenario.protected_area
    ax.add_patch(Circle(pa.center_km, pa.radius_km, fc="#1f77b4", alpha=0.25, ec="#1f77b4", lw=1.5))
    ax.plot(*pa.center_km, "+", color="#1f77b4", ms=8)
    d = scenario.defenders
    if d.start_km is not None:
        starts = np.asarray(d.start_km, float)
    else:  # SPEC 4.2, as the initial state places them
        lo, hi = scenario.attackers.approach_bearing_deg
        starts = chord_anchors(pa.center_km, pa.radius_km, lo, hi, d.count)
    ax.plot(starts[:, 0], starts[:, 1], "^", mfc="#ffdd00", mec="k", ms=7, zorder=5)
    vx = scenario.region.as_array()
    pad = 0.03 * np.ptp(vx, axis=0).max()
    ax.set(xlim=(vx[:, 0].min() - pad, vx[:, 0].max() + pad), aspect="equal")
    ax.set(ylim=(vx[:, 1].min() - pad, vx[:, 1].max() + pad), xlabel="x (km)", ylabel="y (km)")


def _legend(fig) -> None:
    handles = [
        Patch(fc=c, label=n.replace("capture", "captured").replace("breach", "breached"))
        for n, c in OUTCOME_COLORS.items()
    ]
    handles += [
        Line2D([], [], ls="", marker="^", mfc="#ffdd00", mec="k", label="defenders' starts"),
        Patch(fc="#1f77b4", alpha=0.25, ec="#1f77b4", label="protected area"),
    ]
    fig.legend(handles=handles, fontsize=8, loc="lower center", ncol=len(handles), frameon=False)


def _panel(ax, polys, points, colors=None, values=None, cmap=None, lim=None):
    """Cells as patches (grid) or dots (samples), by colour or by value."""
    if polys is None:
        if colors is not None:
            return ax.scatter(points[:, 0], points[:, 1], c=colors, s=18, zorder=2)
        return ax.scatter(
            points[:, 0],
            points[:, 1],
            c=values,
            cmap=cmap,
            s=18,
            zorder=2,
            vmin=lim and lim[0],
            vmax=lim and lim[1],
        )
    if colors is not None:
        return ax.add_collection(
            PolyCollection(polys, facecolors=colors, edgecolors="face", lw=0.3)
        )
    cm = colormaps[cmap].with_extremes(bad="#eeeeee")
    coll = PolyCollection(
        polys, array=np.ma.masked_invalid(values), cmap=cm, edgecolors="face", lw=0.3
    )
    if lim is not None:
        coll.set_clim(*lim)
    return ax.add_collection(coll)


def outcome_map(
    cells: pd.DataFrame, axes: tuple[Axis, ...], scenario: Scenario, title: str, path: Path
) -> Path:
    """One outcome map figure of the cells given (every start of one value of the others)."""
    polar = "attacker_start.bearing_deg" in cells.columns
    center = scenario.protected_area.center_km
    points = start_points(cells, polar, center)
    on_grid = all(a.kind == "grid" for a in axes if a.key in START_KEYS)
    keys = ("attacker_start.bearing_deg", "attacker_start.distance_km") if polar else START_XY
    polys = (
        _patches(*(cells[k].to_numpy(np.float64) for k in keys), polar, center) if on_grid else None
    )
    arms = arms_of(cells)
    paired = len(arms) > 1
    fig = figure(figsize=(5.6 * (len(arms) + 1), 5.2))
    axs = fig.subplots(1, len(arms) + 1, squeeze=False)
    axs = axs[0]
    for ax, (arm, sfx) in zip(axs, arms, strict=False):
        _panel(ax, polys, points, colors=outcome_mix(cells, sfx))
        ax.set_title(f"outcome shares{', ' + arm if arm else ''}")
    if paired:
        d = cells["delta_t_median_s"].to_numpy(np.float64)
        m = np.nanmax(np.abs(d)) if np.isfinite(d).any() else 1.0
        art = _panel(axs[-1], polys, points, values=d, cmap="PuOr", lim=(-m, m))
        axs[-1].set_title(f"median Delta T = T({arms[0][0]}) - T({arms[1][0]}) (s)")
    else:
        t = cells["interception_time_median_s"].to_numpy(np.float64)
        art = _panel(axs[-1], polys, points, values=t, cmap="viridis")
        axs[-1].set_title("median interception time (s); grey: none captured")
    fig.colorbar(art, ax=axs[-1], shrink=0.8)
    for ax in axs:
        draw_layout(ax, scenario)
    _legend(fig)
    fig.suptitle(title)
    fig.tight_layout(rect=(0, 0.05, 1, 1))
    fig.savefig(path, dpi=110)
    return path


def outcome_maps(
    cells: pd.DataFrame, axes: tuple[Axis, ...], scenario: Scenario, each: str, figures: Path
) -> list[Path]:
    """The outcome maps of a start sweep: one figure, or one per value of the other axes.

    ``each``: what each start played (``"1 episode"``), for the titles.
    """
    others = [a for a in axes if a.key not in START_KEYS]
    title = f"{scenario.name}: {{}} starts x {each}"
    if not others:
        path = figures / "outcome-map.png"
        return [outcome_map(cells, axes, scenario, title.format(len(cells)), path)]
    paths = []
    group = cells[[a.key for a in others]].map(norm).apply(tuple, axis=1)
    for k, value in enumerate(dict.fromkeys(group)):
        part = cells[group == value]
        where = ", ".join(f"{a.key} = {_show(v)}" for a, v in zip(others, value, strict=True))
        path = figures / f"outcome-map-{k}.png"
        paths.append(outcome_map(part, axes, scenario, f"{title.format(len(part))}\n{where}", path))
    return paths


def _show(v) -> str:
    return f"{v:g}" if isinstance(v, float) and math.isfinite(v) else str(v)
