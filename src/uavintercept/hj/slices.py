"""Capture-set slices at fixed relative headings, and their figure.

A slice fixes psi = theta_a - theta_d and shows V over the attacker's position (x, y) in the
defender's frame: the defender sits at the origin heading along +x; V <= 0 (shaded, its
boundary drawn) is where it can force capture within the horizon.
"""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np

from uavintercept.hj.table import ValueTable

DEFAULT_PSI_DEG = (0.0, 45.0, 90.0, 135.0, 180.0, -90.0)


def value_slice(table: ValueTable, psi_deg: float) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """V on the (x, y) nodes at heading difference ``psi_deg`` (linear between psi nodes).

    Returns:
        xs (nx,), ys (ny,) km and V (nx, ny) km.
    """
    xs, ys, _ = table.axes()
    X, Y = np.meshgrid(xs, ys, indexing="ij")
    fields, _ = table.interpolate(X, Y, np.full_like(X, math.radians(psi_deg)))
    return xs, ys, fields[..., 0]


def capture_area_km2(table: ValueTable, psi_deg: float) -> float:
    """Area of the capture set's slice at ``psi_deg``, km^2 (node count times cell area)."""
    _, _, v = value_slice(table, psi_deg)
    dx, dy, _ = table.spec.grid.spacing
    return float((v <= 0).sum() * dx * dy)


def touches_box(table: ValueTable) -> bool:
    """Whether the capture set reaches the box's edge (then the box is too small)."""
    inside = table.value <= 0
    return bool(inside[[0, -1]].any() or inside[:, [0, -1]].any())


def plot_slices(
    tables: list[tuple[str, ValueTable]],
    path: Path,
    *,
    psi_deg: tuple[float, ...] = DEFAULT_PSI_DEG,
    extent_km: float | None = None,
) -> Path:
    """One row of slices per table, one column per relative heading; saved as a PNG.

    Args:
        tables: (label, table) pairs, one row each.
        path: output file.
        psi_deg: relative headings of the columns, deg.
        extent_km: half-width of the plotted window, km (default: each table's box).
    """
    from matplotlib.patches import Circle

    from uavintercept.viz.style import figure

    rows, cols = len(tables), len(psi_deg)
    fig = figure(figsize=(2.6 * cols, 2.7 * rows + 0.6))
    axes = fig.subplots(rows, cols, squeeze=False, sharex="row")
    for r, (label, table) in enumerate(tables):
        k = table.spec.kinematics
        half = extent_km or table.spec.grid.box_km
        for c, psi in enumerate(psi_deg):
            ax = axes[r, c]
            xs, ys, v = value_slice(table, psi)
            ax.contourf(xs, ys, v.T, levels=[v.min() - 1, 0.0], colors=["#f4a582"])
            ax.contour(xs, ys, v.T, levels=[0.0], colors="#b2182b", linewidths=1.2)
            ax.contour(xs, ys, v.T, levels=np.arange(1, 20) * 1.0, colors="0.75", linewidths=0.5)
            ax.add_patch(
                Circle((0, 0), k.capture_radius_km, fill=False, ls="--", color="k", lw=0.8)
            )
            ax.annotate(
                "", xy=(0.25 * half, 0), xytext=(0, 0),
                arrowprops={"arrowstyle": "->", "color": "#2166ac", "lw": 1.5},
            )  # fmt: skip
            a, at = math.radians(psi), 0.8 * half
            tip = (at + 0.14 * half * math.cos(a), at + 0.14 * half * math.sin(a))
            ax.annotate(
                "", xy=tip, xytext=(at, at),
                arrowprops={"arrowstyle": "->", "color": "#b2182b", "lw": 1.2},
            )  # fmt: skip
            ax.set_xlim(-half, half)
            ax.set_ylim(-half, half)
            ax.set_aspect("equal")
            ax.tick_params(labelsize=7)
            area = capture_area_km2(table, psi)
            ax.set_title(f"psi = {psi:g} deg, {area:.1f} km$^2$", fontsize=8)
            if c == 0:
                ax.set_ylabel(f"{label}\ny (km)", fontsize=8)
            if r == rows - 1:
                ax.set_xlabel("x (km)", fontsize=8)
    fig.suptitle(
        "Capture sets (V <= 0, shaded, red boundary) over the attacker's position in the "
        "defender's frame: defender at 0 heading +x (blue), attacker heading psi (red arrow);\n"
        "dashed: the capture radius; grey: V = 1, 2, 3, ... km",
        fontsize=8,
    )
    fig.tight_layout(rect=(0, 0, 1, 0.97))
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    fig.savefig(path, dpi=120)
    return path
