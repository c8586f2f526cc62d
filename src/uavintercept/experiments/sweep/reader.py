"""A finished sweep's directory read back for its figures (``sweep-plot``), each file checked.

A directory that is not a sweep's (missing, a file, a run's or an experiment's, one without
a marker) or a sweep that has not finished is the user's input: an ``OutputError`` saying what
the directory is. A file of the sweep that is damaged (``sweep.json``, ``sweep.toml``,
``scenario.toml``, ``cells.parquet``: missing, truncated, not what the sweep wrote, of
another sweep, altered after its checksum) is a ``DamagedFileError`` naming the file and what
to do. Nothing of a dependency (Arrow, TOML, pydantic) reaches the user as a traceback.
"""

from __future__ import annotations

import json
from dataclasses import dataclass
from pathlib import Path

import pandas as pd

from uavintercept.config.loading import load_scenario
from uavintercept.config.scenario import Scenario, ScenarioError
from uavintercept.errors import DamagedFileError
from uavintercept.experiments.sweep.design import Axis, axes_of
from uavintercept.experiments.sweep.model import Sweep, read_sweep
from uavintercept.experiments.sweep.outputs import CELLS, KIND, MANIFEST, SHARES, cells_identity
from uavintercept.records import resumable
from uavintercept.records.integrity import META_KEY, scenario_digest, table_digest
from uavintercept.records.output import OutputError, directory_kind, marker_name, with_article

AGAIN = "rerun `uavintercept sweep` with its file and this --out (it writes the tables again)"


@dataclass(frozen=True)
class FinishedSweep:
    """What the figures of a sweep are drawn from."""

    directory: Path
    sweep: Sweep
    base: Scenario
    axes: tuple[Axis, ...]
    cells: pd.DataFrame


def stat_columns(sweep: Sweep) -> list[str]:
    """The columns of ``cells.parquet`` its figures read (``outputs.cell_row``)."""
    from uavintercept.experiments.paired import DESIGNS

    suffixes = [f"_{a.name}" for a in DESIGNS[sweep.paired]] if sweep.paired else [""]
    names = ["episodes", "interception_time_median_s", "interception_time_lo_s"]
    names += ["interception_time_hi_s"]
    names += [f"{s}_share{b}" for _, s in SHARES for b in ("", "_lo", "_hi")]
    columns = [f"{n}{sfx}" for sfx in suffixes for n in names]
    if sweep.paired:
        columns += ["delta_t_median_s", "delta_t_p5_s", "delta_t_p95_s"]
    return columns


def check_sweep_directory(out: Path) -> None:
    """Refuse ``out`` unless it is a sweep's directory holding its ``cells.parquet``.

    Raises:
        OutputError: missing, not a directory, another kind, no marker, or not finished.
    """
    hint = "give the --out of a `uavintercept sweep`"
    if not out.is_dir():
        what = "does not exist" if not out.exists() else "is not a directory"
        raise OutputError(f"{out}: {what}; {hint}")
    kind = directory_kind(out)
    if kind is None:
        raise OutputError(f"{out}: not a sweep's directory (no {marker_name(KIND)} file); {hint}")
    if kind != KIND:
        raise OutputError(f"{out}: holds a uavintercept {kind}, not {with_article(KIND)}; {hint}")
    if not (out / CELLS).exists():
        raise OutputError(
            f"{out}: no {CELLS}: the sweep has not finished; rerun `uavintercept sweep` with "
            "its file and this --out to finish it"
        )


def read_cells(out: Path, man: dict) -> pd.DataFrame:
    """``cells.parquet``, readable and matching its identity and checksum (a table without
    them, rewritten by another program or written before tables carried them, is refused:
    rerunning the sweep writes it again from its tasks' files)."""
    import pyarrow as pa
    import pyarrow.parquet as pq

    path = out / CELLS
    if not path.is_file():
        raise DamagedFileError(f"{path}: not a file, so not this sweep's cells table; {AGAIN}")
    try:
        table = pq.read_table(path)
        cells = table.to_pandas()
    except (pa.ArrowException, OSError, ValueError) as err:
        reason = " ".join(str(err).split()).split(": ")[-1].split(". ")[0][:80]
        raise DamagedFileError(f"{path}: not a readable Parquet file ({reason}); {AGAIN}") from None
    stored = (table.schema.metadata or {}).get(META_KEY)  # (None: copied in, or rewritten)
    try:
        stored = json.loads(stored)
    except (TypeError, ValueError):
        stored = None
    expected = cells_identity(man)
    if not isinstance(stored, dict) or any(stored.get(k) != v for k, v in expected.items()):
        raise DamagedFileError(f"{path}: not the cells table of this sweep (another sweep's, "
                               f"or copied in); {AGAIN}")  # fmt: skip
    if stored.get("rows_sha256") != table_digest(cells):
        raise DamagedFileError(f"{path}: its contents differ from its checksum (altered); {AGAIN}")
    return cells


def _own(path: Path, read, what: str):
    """``read(path)`` with a refusal of the file made a DamagedFileError naming it."""
    if not path.is_file():
        raise DamagedFileError(f"{path}: missing or not a file, so not this sweep's {what}; "
                               f"{AGAIN}")  # fmt: skip
    try:
        return read(path)
    except ScenarioError as err:
        raise DamagedFileError(f"{err} (the sweep's own {what}); {AGAIN}") from None


def check_cells(cells: pd.DataFrame, path: Path, sweep: Sweep, axes, man: dict) -> None:
    """Refuse a cells table without the columns, rows or axis values of its sweep."""
    from uavintercept.experiments.sweep.figures import norm

    missing = [c for c in ["cell", *(a.key for a in axes), *stat_columns(sweep)] if c not in cells]
    if missing:
        raise DamagedFileError(
            f"{path}: not the cells table of this sweep (no column {missing[0]!r}); {AGAIN}"
        )
    if isinstance(man.get("cells"), int) and len(cells) != man["cells"]:
        raise DamagedFileError(
            f"{path}: holds {len(cells):,} cells, the sweep {man['cells']:,}; {AGAIN}"
        )
    for axis in axes:
        if axis.values is None:
            continue
        allowed = {json.dumps(norm(v)) for v in axis.values}
        if any(json.dumps(norm(v)) not in allowed for v in cells[axis.key].tolist()):
            raise DamagedFileError(
                f"{path}: its {axis.key} values are not those of sweep.toml's axis; {AGAIN}"
            )


def open_sweep(directory: Path | str) -> FinishedSweep:
    """The finished sweep in ``directory``, every file checked (see the module notes).

    Raises:
        OutputError: not a finished sweep's directory.
        DamagedFileError: a damaged, foreign or altered file of the sweep.
    """
    out = Path(directory)
    check_sweep_directory(out)
    man = resumable.read_manifest(out / MANIFEST, KIND)
    if man is None:
        raise DamagedFileError(f"{out / MANIFEST}: missing (the sweep's manifest); {AGAIN}")
    sweep = _own(out / "sweep.toml", lambda p: read_sweep(p)[0], "sweep.toml").sweep
    base = _own(out / "scenario.toml", load_scenario, "scenario.toml")
    if man.get("sweep") != sweep.model_dump(mode="json"):
        raise DamagedFileError(f"{out / 'sweep.toml'}: not the sweep of its {MANIFEST}; {AGAIN}")
    if man.get("scenario_sha256") != scenario_digest(base):
        raise DamagedFileError(
            f"{out / 'scenario.toml'}: not the base scenario of its {MANIFEST}; {AGAIN}"
        )
    axes = axes_of(sweep)
    cells = read_cells(out, man)
    check_cells(cells, out / CELLS, sweep, axes, man)
    return FinishedSweep(out, sweep, base, axes, cells)
