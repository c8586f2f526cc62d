"""A sweep's directory: its manifest, and the per-cell statistics table ``cells.parquet``.

Layout (docs/sweeps.md)::

    sweep.json       the manifest: what sweep this directory holds (a rerun must match it)
    sweep.toml       the sweep file that ran;  scenario.toml: its base scenario
    episodes/        one Parquet dataset partitioned by cell: cell=<k>/<arm>-<first>.parquet
    cells.parquet    one row per cell (written when every task has finished)
    figures/         drawn from cells.parquet (``uavintercept sweep-plot DIR`` redraws them)

Per cell and arm: the shares of captured, breached and timed-out episodes with 95% Wilson
intervals, and the median interception time (captured episodes) with a 95% percentile
bootstrap interval (``scipy.stats.bootstrap``, 2,000 resamples drawn from
``default_rng([cell_seed, 2**63 - 1])``, a stream no episode uses). In a paired design each
of these carries the arm's name as a suffix (``capture_share_evasion``), and the Delta-T
statistics of SPEC 6(c)-4 (``experiments.stats.paired_statistics``) follow.
"""

from __future__ import annotations

import hashlib
import json
import math
from pathlib import Path

import numpy as np
import pandas as pd

from uavintercept.experiments.stats import pair_arms, paired_statistics, wilson_interval
from uavintercept.experiments.sweep.design import UNPAIRED_ARM, Cell, Design
from uavintercept.experiments.sweep.tasks import EPISODES_DIR, read_cell
from uavintercept.files import write_atomically
from uavintercept.records import resumable
from uavintercept.records.integrity import identity_of, write_table
from uavintercept.version import __version__

MANIFEST = "sweep.json"
CELLS = "cells.parquet"
CELLS_FORMAT = "uavintercept-sweep-cells"
KIND = "sweep"  # the kind of result directory (``records.output``)
SWEEP_FILES = frozenset({MANIFEST, "sweep.toml", "scenario.toml", EPISODES_DIR, CELLS, "figures"})
BOOTSTRAP_STREAM = 2**63 - 1
BOOTSTRAP_RESAMPLES = 2000
SHARES = (("captured", "capture"), ("breached", "breach"), ("timeout", "timeout"))


def manifest(design: Design, tasks: int) -> dict:
    """What identifies the sweep in a directory: the file's content, the base scenario, the
    package version and the cutting into tasks."""
    toml = design.base.to_toml()
    return {
        "kind": "uavintercept sweep",
        "version": __version__,
        "sweep": design.sweep.model_dump(mode="json"),
        "scenario_sha256": hashlib.sha256(toml.encode()).hexdigest(),
        "cells": len(design.cells),
        "tasks": tasks,
    }


def cells_identity(man: dict) -> dict:
    """What identifies a sweep's ``cells.parquet`` (in its metadata, with a checksum of its
    rows): the sweep, by its manifest's key."""
    return identity_of(format=CELLS_FORMAT, sweep=key_prefix(man))


def key_prefix(man: dict) -> str:
    """A short name of the sweep for its Dask task keys."""
    text = json.dumps(man, sort_keys=True).encode()
    return "uavintercept-sweep-" + hashlib.sha256(text).hexdigest()[:12]


def prepare(out: Path, man: dict, sweep_text: str, design: Design, force: bool) -> None:
    """Create ``out`` for the sweep, or check that it holds this very sweep (to resume).

    Raises:
        OutputError: ``out`` is a file, a directory uavintercept did not write, the
            directory of a run or an experiment, or (without ``force``) another sweep.
        DamagedFileError: (without ``force``) ``sweep.json`` is not a file, not JSON or not
            a JSON object, or ``episodes`` is not a directory.
    """
    out = Path(out)
    resumable.prepare(
        out,
        kind=KIND,
        names=SWEEP_FILES,
        manifest_name=MANIFEST,
        manifest=man,
        work=EPISODES_DIR,
        force=force,
    )
    write_atomically(out / "sweep.toml", sweep_text)
    write_atomically(out / "scenario.toml", design.base.to_toml())


def median_interval(times_s: np.ndarray, seed: int) -> tuple[float, float, float]:
    """Median of ``times_s`` and its 95% percentile-bootstrap interval (nan where too few)."""
    if len(times_s) == 0:
        return (math.nan, math.nan, math.nan)
    median = float(np.median(times_s))
    if len(times_s) < 2:
        return (median, math.nan, math.nan)
    from scipy.stats import bootstrap

    res = bootstrap(
        (times_s,),
        np.median,
        n_resamples=BOOTSTRAP_RESAMPLES,
        method="percentile",
        rng=np.random.default_rng([seed, BOOTSTRAP_STREAM]),
    )
    ci = res.confidence_interval
    return (median, float(ci.low), float(ci.high))


def arm_statistics(table: pd.DataFrame, seed: int, suffix: str = "") -> dict:
    """Episodes, outcome shares with Wilson intervals, median interception time with its
    bootstrap interval, of one arm of one cell."""
    n = len(table)
    row: dict = {f"episodes{suffix}": n}
    for label, name in SHARES:
        k = int((table["outcome"] == label).sum())
        lo, hi = wilson_interval(k, n)
        row |= {f"{name}_share{suffix}": k / n, f"{name}_share_lo{suffix}": lo}
        row[f"{name}_share_hi{suffix}"] = hi
    times = table.loc[table["outcome"] == "captured", "end_time_s"].to_numpy(np.float64)
    med, lo, hi = median_interval(times, seed)
    row |= {f"interception_time_median_s{suffix}": med}
    row |= {f"interception_time_lo_s{suffix}": lo, f"interception_time_hi_s{suffix}": hi}
    return row


def delta_statistics(table: pd.DataFrame, arms: tuple[str, ...]) -> dict:
    """Delta-T statistics of a paired cell (SPEC 6(c)-4): T(first arm) - T(second arm) over
    the episodes captured in both."""
    a, b = arms
    st = paired_statistics(pair_arms(table, (a, b)), a, b)
    n = st["n_both_captured"]
    row = {"delta_t_pairs": n}
    get = (lambda k: st[k]) if n else (lambda k: math.nan)
    lo, hi = st["p_positive_wilson95"] if n else (math.nan, math.nan)
    row |= {"delta_t_positive_share": get("p_positive"), "delta_t_positive_lo": lo}
    row |= {"delta_t_positive_hi": hi}
    for name in ("median", "mean", "min", "max"):
        row[f"delta_t_{name}_s"] = get(name)
    for q in ("5", "50", "92.4", "95"):
        row[f"delta_t_p{q.replace('.', '_')}_s"] = st["percentiles"][q] if n else math.nan
    row["delta_t_le_5_84_share"] = get("p_le_5_84")
    return row


def axis_value(value):
    """A cell's axis value as a table entry: scalars as they are, lists and tables as JSON."""
    return json.dumps(value) if isinstance(value, list | dict | tuple) else value


def cell_row(out: Path, cell: Cell, design: Design) -> dict:
    """One row of ``cells.parquet``."""
    row = {"cell": cell.index, "cell_seed": cell.seed}
    row |= {key: axis_value(v) for key, v in cell.values.items()}
    table = read_cell(out, cell.index)
    if design.arms == (UNPAIRED_ARM,):
        return row | arm_statistics(table, cell.seed)
    for arm in design.arms:
        row |= arm_statistics(table[table["arm"] == arm], cell.seed, f"_{arm}")
    return row | delta_statistics(table, design.arms)


def write_cells(out: Path, design: Design, man: dict) -> pd.DataFrame:
    """Compute and write ``cells.parquet`` (atomically, with its identity and checksum),
    reading one cell at a time."""
    cells = pd.DataFrame([cell_row(out, c, design) for c in design.cells])
    write_table(cells, Path(out) / CELLS, cells_identity(man))
    return cells
