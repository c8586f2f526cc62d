"""Sweeps: a scenario over a grid or a sample of its keys, run in tasks on Dask (docs/sweeps.md).

``model`` (the sweep file), ``design`` (its cells and their seeds), ``tasks`` (what a worker
runs), ``engines`` (in-process, LocalCluster, an existing cluster), ``outputs`` (the sweep
directory and ``cells.parquet``), ``figures`` and ``maps`` (drawn from the tables), ``run``
(``run_sweep``, which ties them together).
"""

from uavintercept.experiments.sweep.model import SweepError, SweepFile, parse_sweep, read_sweep
from uavintercept.experiments.sweep.run import (
    SweepProgress,
    SweepResults,
    load_design,
    run_sweep,
)

__all__ = [
    "SweepError",
    "SweepFile",
    "SweepProgress",
    "SweepResults",
    "load_design",
    "parse_sweep",
    "read_sweep",
    "run_sweep",
]
