"""A sweep's figures, drawn from ``cells.parquet`` alone (never by running anything).

- one grid axis: ``line-<key>.png``, outcome shares with their 95% Wilson bands and the
  median interception time with its bootstrap interval against the axis (both arms and
  Delta T for a paired sweep);
- two grid axes: ``heatmap.png``, capture share and median interception time (or Delta T);
- the attackers' start swept: outcome maps (``sweep.maps``), one per value of any other axis;
- anything else (samples, three axes or more): ``scatter.png``, the capture share of every
  cell against each swept key.
"""

from __future__ import annotations

import json
import os
from pathlib import Path

import numpy as np
import pandas as pd

from uavintercept.config.reading import flatten
from uavintercept.experiments.sweep.design import Axis
from uavintercept.experiments.sweep.model import START_KEYS
from uavintercept.records.output import OutputError, writing_into
from uavintercept.viz.style import figure

FIGURES = "figures"
OUTCOME_COLORS = {"capture": "#2ca02c", "breach": "#d62728", "timeout": "#7f7f7f"}
ARM_STYLES = ("-", "--")


def arms_of(cells: pd.DataFrame) -> list[tuple[str, str]]:
    """(label, column suffix) of each arm: ``[("", "")]`` unless the sweep is paired."""
    suffixes = [c.removeprefix("episodes") for c in cells.columns if c.startswith("episodes")]
    return [(s.removeprefix("_"), s) for s in suffixes]


def label(key: str) -> str:
    """An axis label from a key: ``defenders.max_turn_rate_deg_s`` -> its words and unit."""
    units = {
        "_deg_s": " (deg/s)",
        "_km_s": " (km/s)",
        "_km": " (km)",
        "_deg": " (deg)",
        "_s": " (s)",
    }
    for tail, unit in units.items():
        if key.endswith(tail):
            return key.removesuffix(tail).replace("_", " ") + unit
    return key.replace("_", " ")


def positions(cells: pd.DataFrame, axis: Axis) -> tuple[np.ndarray, list[str] | None]:
    """x positions of the cells on an axis, and tick labels where the values are not numbers."""
    values = cells[axis.key]
    if pd.api.types.is_numeric_dtype(values) and not pd.api.types.is_bool_dtype(values):
        return values.to_numpy(np.float64), None
    return grid_index(values, axis).astype(np.float64), [_tick(v) for v in axis.values]


def norm(value):
    """A value comparable across TOML and Parquet: numbers as floats, JSON text decoded."""
    if isinstance(value, str) and value[:1] in "[{":
        value = json.loads(value)
    if isinstance(value, list | tuple):
        return tuple(norm(v) for v in value)
    if isinstance(value, dict):
        return tuple(sorted((k, norm(v)) for k, v in value.items()))
    if isinstance(value, int | float | np.number) and not isinstance(value, bool | np.bool_):
        return float(value)
    return value


def grid_index(column: pd.Series, axis: Axis) -> np.ndarray:
    """Each cell's position (0, 1, ...) among a grid axis's values."""
    where = {norm(v): i for i, v in enumerate(axis.values)}
    return np.array([where[norm(v)] for v in column.tolist()], np.int64)


def _band(ax, x, y, lo, hi, color, style, name, categorical):
    if categorical:
        ax.errorbar(
            x, y, yerr=[y - lo, hi - y], color=color, ls=style, marker="o", capsize=3, label=name
        )
    else:
        ax.plot(x, y, color=color, ls=style, marker="o", ms=3, label=name)
        ax.fill_between(x, lo, hi, color=color, alpha=0.15, lw=0)


def dimensions(axes: tuple[Axis, ...]) -> list[tuple[Axis, ...]]:
    """The design's dimensions: the axes grouped by ``group`` (zipped axes are one)."""
    groups: dict[str, list[Axis]] = {}
    for axis in axes:
        groups.setdefault(axis.group, []).append(axis)
    return [tuple(g) for g in groups.values()]


def dim_label(dim: tuple[Axis, ...]) -> str:
    """The label of a dimension: its first key's, and the keys zipped with it."""
    others = ", ".join(a.key for a in dim[1:])
    return label(dim[0].key) + (f"\n(zipped with {others})" if others else "")


def line_plot(cells: pd.DataFrame, dim: tuple[Axis, ...], title: str, path: Path) -> Path:
    """Shares and median interception time against one axis (and Delta T if paired)."""
    axis = dim[0]
    arms = arms_of(cells)
    paired = len(arms) > 1
    fig = figure(figsize=(13.5 if paired else 10, 4))
    axs = fig.subplots(1, 3 if paired else 2)
    cells = cells.sort_values(axis.key) if axis.values is None else cells
    x, names = positions(cells, axis)
    for (arm, sfx), style in zip(arms, ARM_STYLES, strict=False):
        for name, color in OUTCOME_COLORS.items():
            col = f"{name}_share"
            y, lo, hi = (cells[f"{col}{s}{sfx}"].to_numpy() for s in ("", "_lo", "_hi"))
            if paired and name == "timeout" and not y.any():
                continue
            _band(axs[0], x, y, lo, hi, color, style, f"{name} {arm}".strip(), names is not None)
        t, lo, hi = (
            cells[f"interception_time_{s}_s{sfx}"].to_numpy() for s in ("median", "lo", "hi")
        )
        _band(axs[1], x, t, lo, hi, "#1f77b4", style, arm or "median", names is not None)
    axs[0].set(ylabel="share of episodes", ylim=(-0.02, 1.02), title="outcomes (95% Wilson)")
    axs[1].set(ylabel="median interception time (s)", title="captured: median (95% bootstrap)")
    if paired:
        d = cells["delta_t_median_s"].to_numpy()
        lo, hi = cells["delta_t_p5_s"].to_numpy(), cells["delta_t_p95_s"].to_numpy()
        _band(axs[2], x, d, lo, hi, "#9467bd", "-", "median (5-95%)", names is not None)
        axs[2].axhline(0, color="k", lw=0.6)
        axs[2].set(ylabel="Delta T (s)", title=f"T({arms[0][0]}) - T({arms[1][0]}), both captured")
    for ax in axs:
        ax.set_xlabel(dim_label(dim))
        if axis.scale == "log":
            ax.set_xscale("log")
        if names is not None:
            ax.set_xticks(range(len(names)), names, rotation=30 if len(names) > 4 else 0)
        ax.grid(alpha=0.3)
        ax.legend(fontsize=8)
    fig.suptitle(title)
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    return path


def heatmap(
    cells: pd.DataFrame, dims: tuple[tuple[Axis, ...], ...], title: str, path: Path
) -> Path:
    """Capture share and median interception time (or Delta T) over two grid dimensions."""
    (a, b) = (dims[0][0], dims[1][0])
    arms = arms_of(cells)
    panels = [
        (f"capture share {arm}".strip(), f"capture_share{sfx}", "RdYlGn", (0, 1))
        for arm, sfx in arms
    ]
    if len(arms) > 1:
        panels.append(("median Delta T (s)", "delta_t_median_s", "PuOr", None))
    else:
        panels.append(
            ("median interception time (s)", "interception_time_median_s", "viridis", None)
        )
    fig = figure(figsize=(5.2 * len(panels), 4.4))
    axs = fig.subplots(1, len(panels), squeeze=False)
    rows, cols = grid_index(cells[b.key], b), grid_index(cells[a.key], a)
    for ax, (name, col, cmap, lim) in zip(axs[0], panels, strict=True):
        grid = np.full((len(b.values), len(a.values)), np.nan)
        grid[rows, cols] = cells[col].to_numpy(np.float64)
        if lim is None and col.startswith("delta"):
            m = np.nanmax(np.abs(grid)) if np.isfinite(grid).any() else 1.0
            lim = (-m, m)
        im = ax.imshow(
            grid, origin="lower", cmap=cmap, aspect="auto", vmin=lim and lim[0], vmax=lim and lim[1]
        )
        fig.colorbar(im, ax=ax, shrink=0.85)
        if grid.size <= 144:
            for (r, c), v in np.ndenumerate(grid):
                text = "-" if np.isnan(v) else (f"{v:.2f}" if abs(v) < 10 else f"{v:.0f}")
                shade = im.cmap(im.norm(v))[:3] if np.isfinite(v) else (1, 1, 1)
                ink = (
                    "white" if 0.299 * shade[0] + 0.587 * shade[1] + 0.114 * shade[2] < 0.5 else "k"
                )
                ax.text(c, r, text, ha="center", va="center", fontsize=7, color=ink)
        ticks = [_tick(v) for v in a.values]
        turn = 45 if len(a.values) > 6 or max(len(t) for t in ticks) > 5 else 0
        ax.set_xticks(range(len(a.values)), ticks, rotation=turn)
        ax.set_yticks(range(len(b.values)), [_tick(v) for v in b.values])
        ax.set(xlabel=dim_label(dims[0]), ylabel=dim_label(dims[1]), title=name)
    fig.suptitle(title)
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    return path


def scatter(cells: pd.DataFrame, axes: tuple[Axis, ...], title: str, path: Path) -> Path:
    """The capture share of each cell against each swept key (samples, or 3+ axes)."""
    fig = figure(figsize=(4.2 * len(axes), 3.8))
    axs = fig.subplots(1, len(axes), squeeze=False)
    for ax, axis in zip(axs[0], axes, strict=True):
        x, names = (
            positions(cells, axis)
            if axis.values is not None
            else (cells[axis.key].to_numpy(float), None)
        )
        for (arm, sfx), marker in zip(arms_of(cells), "os", strict=False):
            y = cells[f"capture_share{sfx}"].to_numpy()
            lo, hi = (
                cells[f"capture_share_lo{sfx}"].to_numpy(),
                cells[f"capture_share_hi{sfx}"].to_numpy(),
            )
            ax.errorbar(x, y, yerr=[y - lo, hi - y], fmt=marker, ms=3, alpha=0.6, label=arm or None)
        if axis.scale == "log":
            ax.set_xscale("log")
        if names is not None:
            ax.set_xticks(range(len(names)), names)
        ax.set(xlabel=label(axis.key), ylabel="capture share (95% Wilson)", ylim=(-0.02, 1.02))
        ax.grid(alpha=0.3)
        if len(arms_of(cells)) > 1:
            ax.legend(fontsize=8)
    fig.suptitle(title)
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    return path


def _tick(v) -> str:
    return f"{v:g}" if isinstance(v, float) else (json.dumps(v) if isinstance(v, list) else str(v))


def draw_figures(out: str | Path) -> list[Path]:
    """Draw (or redraw) the figures of a finished sweep directory into ``out/figures``.

    Raises:
        OutputError: ``out`` is not a finished sweep's directory (``reader``).
        DamagedFileError: a file of the sweep is damaged, foreign or altered.
    """
    from uavintercept.experiments.sweep.reader import open_sweep

    found = open_sweep(out)
    sweep, cells, axes = found.sweep, found.cells, found.axes
    scenario = found.base.replace(**flatten(sweep.set))
    figures = Path(out) / FIGURES
    if os.path.lexists(figures) and not figures.is_dir():
        raise OutputError(f"{figures}: not a directory (the sweep's figures/); delete it")
    with writing_into(Path(out), "cannot write the figures into it"):
        figures.mkdir(exist_ok=True)
    paired = f", paired {sweep.paired}" if sweep.paired else ""
    each = f"{sweep.episodes} episode{'s' if sweep.episodes > 1 else ''}{paired}"
    title = f"{scenario.name}: {len(cells)} cells x {each}"
    if any(a.key in START_KEYS for a in axes):
        from uavintercept.experiments.sweep.maps import outcome_maps

        return outcome_maps(cells, axes, scenario, each, figures)
    dims = dimensions(axes)
    if len(dims) == 1 and dims[0][0].kind == "grid":
        return [line_plot(cells, dims[0], title, figures / f"line-{dims[0][0].key}.png")]
    if len(dims) == 2 and all(d[0].kind == "grid" for d in dims):
        return [heatmap(cells, (dims[0], dims[1]), title, figures / "heatmap.png")]
    return [scatter(cells, axes, title, figures / "scatter.png")]
