"""Solved tables on disk, one ``<key>.npz`` per solve, keyed by everything it depends on.

The directory is ``<cache_dir>/hj``, beside the drivers (``compile.cache.cache_dir``:
``$UAVINTERCEPT_CACHE_DIR``, else ``$NUMBA_CACHE_DIR/uavintercept``, else
``$XDG_CACHE_HOME/uavintercept``, else ``~/.cache/uavintercept``); ``uavintercept cache clear``
leaves it alone. The key (:func:`~uavintercept.hj.spec.cache_key`) hashes the speeds, turn
rates, capture radius, horizon, grid, accuracy, slice interval, table format and the versions
of hj-reachability, jax and jaxlib, so a changed value or an upgraded package never reads a
stale table. A ``<key>.json`` beside each table states what it holds, for people and for
:func:`find`.
"""

from __future__ import annotations

import json
import warnings
from functools import lru_cache
from pathlib import Path

from uavintercept.compile.cache import cache_dir as _cache_root
from uavintercept.errors import DamagedFileError
from uavintercept.files import write_atomically
from uavintercept.hj.spec import Kinematics, SolveSpec, cache_key, package_versions
from uavintercept.hj.table import ValueTable


def cache_dir() -> Path:
    """Where solved tables live: ``<compile.cache.cache_dir()>/hj`` (not created here)."""
    return _cache_root() / "hj"


def table_path(spec: SolveSpec, versions: dict[str, str] | None = None) -> Path:
    """The file a solve of ``spec`` is cached in (with the installed package versions)."""
    versions = package_versions() if versions is None else versions
    return cache_dir() / f"{cache_key(spec, versions)}.npz"


def store(table: ValueTable) -> Path:
    """Write ``table`` into the cache (atomically) and return its path."""
    path = table_path(table.spec, table.versions)
    path.parent.mkdir(parents=True, exist_ok=True)
    table.save(path)
    meta = {
        "spec": table.spec.to_dict(),
        "versions": table.versions,
        "solve_s": table.solve_s,
        "cpu_s": table.cpu_s,
        "load_average": list(table.load_average),
        "cores": table.cores,
        "file": path.name,
    }
    write_atomically(path.with_suffix(".json"), json.dumps(meta, indent=2) + "\n")
    return path


def load(spec: SolveSpec) -> ValueTable | None:
    """The cached table of ``spec`` for the installed packages, or None (a damaged one is
    not a solution: a warning names it, and solving again replaces it)."""
    path = table_path(spec)
    return _read_or_none(path) if path.is_file() else None


def _read_or_none(path: Path) -> ValueTable | None:
    try:
        return _read(str(path), path.stat().st_mtime_ns)
    except DamagedFileError as err:
        warnings.warn(f"{err}; ignored (solving again replaces it)", UserWarning, stacklevel=3)
        return None


def solve_cached(spec: SolveSpec, *, refresh: bool = False) -> tuple[ValueTable, bool]:
    """The table of ``spec`` from the cache, or solved now and stored.

    Returns:
        The table and whether it came from the cache.
    """
    if not refresh:
        table = load(spec)
        if table is not None:
            return table, True
    from uavintercept.hj.solve import solve

    table = solve(spec)
    store(table)
    return table, False


def find(kinematics: Kinematics, prefer: SolveSpec | None = None) -> ValueTable | None:
    """A cached table for ``kinematics`` and the installed packages, or None.

    ``prefer`` first; else, of the tables solved for these kinematics, the one with the
    most grid nodes (then the longest horizon).
    """
    if prefer is not None and prefer.kinematics == kinematics:
        table = load(prefer)
        if table is not None:
            return table
    versions = package_versions()
    best, best_rank = None, None
    folder = cache_dir()
    for meta_path in sorted(folder.glob("*.json")) if folder.is_dir() else []:
        try:
            meta = json.loads(meta_path.read_text())
            spec = SolveSpec.from_dict(meta["spec"])
        except (OSError, ValueError, KeyError, TypeError):
            continue  # (a foreign or half-written file is not a solution)
        if spec.kinematics != kinematics or meta.get("versions") != versions:
            continue
        path = meta_path.with_suffix(".npz")
        if path.name != table_path(spec, versions).name or not path.is_file():
            continue
        nodes = spec.grid.shape[0] * spec.grid.shape[1] * spec.grid.shape[2]
        rank = (nodes, spec.horizon_s)
        if best_rank is None or rank > best_rank:
            best, best_rank = path, rank
    return None if best is None else _read_or_none(best)


@lru_cache(maxsize=8)
def _read(path: str, mtime_ns: int) -> ValueTable:
    """Read a table once per file version (strategies are built once per ``simulate``)."""
    return ValueTable.load(Path(path))
