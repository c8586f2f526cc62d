"""What identifies a stored result file, and the checks that refuse a foreign or damaged one.

Every table the project writes and reads back (an experiment's chunks, and later a sweep's
tasks) is a Parquet file whose schema metadata holds, under the key ``uavintercept``, a JSON
object: the file's *identity* (format, package version, scenario hash, design, arm, seed,
episode range: what the writer was asked to compute) and ``rows_sha256``, a checksum of the
table's contents. ``read_table`` refuses, by name and with what to do, a file that cannot be
read (truncated, empty, not Parquet), one whose identity is not the one expected (copied
from another experiment), or one whose contents no longer match their checksum (altered).
Trajectory chunks carry the same (``records.store``).
"""

from __future__ import annotations

import hashlib
import json
from pathlib import Path

import numpy as np

from uavintercept.errors import DamagedFileError, shown
from uavintercept.files import replacing
from uavintercept.version import __version__

META_KEY = b"uavintercept"
HASH_BLOCK = 1 << 20  # bytes read at a time when hashing a file


def scenario_digest(scenario) -> str:
    """SHA-256 of the scenario's TOML text: what identifies the scenario a file belongs to."""
    return hashlib.sha256(scenario.to_toml().encode()).hexdigest()


def file_digest(path: Path) -> str:
    """SHA-256 of a file's bytes."""
    h = hashlib.sha256()
    with open(path, "rb") as f:
        while block := f.read(HASH_BLOCK):
            h.update(block)
    return h.hexdigest()


def arrays_digest(arrays: dict[str, np.ndarray]) -> str:
    """SHA-256 of named arrays: names, dtypes, shapes and bytes, in name order."""
    h = hashlib.sha256()
    for name in sorted(arrays):
        a = np.ascontiguousarray(arrays[name])
        h.update(f"{name}\0{a.dtype.str}\0{a.shape}\0".encode())
        h.update(a.tobytes())
    return h.hexdigest()


def table_digest(df) -> str:
    """SHA-256 of a table's column names and values (numbers by their bytes, anything else by
    its text), the same for a table and the one read back from its Parquet file."""
    h = hashlib.sha256()
    for name in df.columns:
        values = df[name].to_numpy()
        h.update(f"{name}\0".encode())
        if values.dtype.kind == "f":  # (every NaN the same bits)
            values = np.where(np.isnan(values), np.nan, values).astype(np.float64)
        if values.dtype.kind in "biuf":
            h.update(values.dtype.kind.encode() + np.ascontiguousarray(values).tobytes())
        else:
            text = "\x1f".join("\x00" if v is None else str(v) for v in values)
            h.update(b"T" + text.encode("utf-8", "surrogatepass"))
    return h.hexdigest()


def hint(force_means: str = "") -> str:
    """What a user can do about a damaged result file."""
    means = f" ({force_means})" if force_means else ""
    return f"delete it (it is computed again) or rerun with --force{means}"


def write_table(df, path: Path, identity: dict) -> None:
    """Write ``df`` to ``path`` atomically (a hidden temporary file renamed), with
    ``identity`` and the contents' checksum in the Parquet schema metadata."""
    import pyarrow as pa
    import pyarrow.parquet as pq

    path = Path(path)
    table = pa.Table.from_pandas(df, preserve_index=False)
    meta = dict(table.schema.metadata or {})
    meta[META_KEY] = json.dumps({**identity, "rows_sha256": table_digest(df)}).encode()
    with replacing(path) as tmp:
        pq.write_table(table.replace_schema_metadata(meta), tmp)


def read_table(path: Path, identity: dict, force_means: str = ""):
    """The table at ``path`` if it is readable, carries ``identity`` and matches its checksum.

    Raises:
        DamagedFileError: ``<path>: <what is wrong>; <hint>``.
    """
    import pyarrow as pa
    import pyarrow.parquet as pq

    path = Path(path)
    what = hint(force_means)
    if not path.is_file():
        kind = "a directory" if path.is_dir() else "missing"
        raise DamagedFileError(f"{path}: {kind}, not a result table; {what}")
    try:
        table = pq.read_table(path)
        df = table.to_pandas()
    except (pa.ArrowException, OSError, ValueError) as err:
        reason = " ".join(str(err).split()).split(": ")[-1].split(". ")[0][:80]
        raise DamagedFileError(f"{path}: not a readable Parquet file ({reason}); {what}") from None
    try:
        stored = json.loads((table.schema.metadata or {}).get(META_KEY, b"null"))
    except ValueError:
        stored = None
    if not isinstance(stored, dict):
        raise DamagedFileError(f"{path}: not written by uavintercept (no identity); {what}")
    differs = sorted(k for k in identity if stored.get(k) != identity[k])
    if differs:
        k = differs[0]
        raise DamagedFileError(
            f"{path}: belongs to another result ({k} is {shown(stored.get(k), 24)}, here "
            f"{shown(identity[k], 24)}); {what}"
        )
    if stored.get("rows_sha256") != table_digest(df):
        raise DamagedFileError(f"{path}: its contents differ from its checksum (altered); {what}")
    return df


def identity_of(version: str = __version__, **fields) -> dict:
    """An identity: ``fields`` with the format's version and the package's."""
    return {"package": "uavintercept", "version": version, **fields}
