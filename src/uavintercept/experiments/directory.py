"""An experiment's directory (``experiments.paired``): its manifest, its chunks, and the checks
that refuse what does not belong to it.

The directory is of kind ``experiment`` (``records.output``): it holds ``experiment.json`` (the
manifest: what was asked), ``chunks/<arm>-<first episode>.parquet`` (one per finished chunk,
each carrying its identity and a checksum, ``records.integrity``) and the final tables. A
manifest that is not JSON, a ``chunks`` that is a file, a chunk that is truncated, altered or
of another experiment, and any other file in ``chunks/`` are refused by name, with what to
do; with ``force`` a damaged chunk is computed again and a directory of another experiment is
started afresh (only the files an experiment writes are ever removed).
"""

from __future__ import annotations

import os
from pathlib import Path

import pandas as pd

from uavintercept.errors import DamagedFileError
from uavintercept.files import is_temporary
from uavintercept.records import resumable
from uavintercept.records.integrity import identity_of, read_table
from uavintercept.records.output import make_dirs, remove_path

MANIFEST = "experiment.json"
CHUNKS = "chunks"
KIND = "experiment"
EXPERIMENT_FILES = frozenset(
    {MANIFEST, CHUNKS, "episodes.parquet", "pairs.parquet", "statistics.json"}
)
CHUNK_FORMAT = "uavintercept-experiment-chunk"


def read_manifest(out: Path) -> dict | None:
    """The stored manifest (None if there is none).

    Raises:
        DamagedFileError: it is a directory, not JSON, or not an object.
    """
    return resumable.read_manifest(out / MANIFEST, KIND)


def prepare(out: Path, manifest: dict, force: bool) -> None:
    """Create ``out`` or check that it holds the same experiment (else refuse or start afresh).

    Raises:
        OutputError: ``out`` holds something else (a file, a run, a foreign file, or without
            ``force`` another experiment).
        DamagedFileError: a damaged manifest or ``chunks`` (without ``force``).
    """
    resumable.prepare(
        out,
        kind=KIND,
        names=EXPERIMENT_FILES,
        manifest_name=MANIFEST,
        manifest=manifest,
        work=CHUNKS,
        force=force,
    )
    make_dirs(out / CHUNKS, "the experiment's directory")


def chunk_identity(manifest: dict, arm: str, first: int, count: int) -> dict:
    return identity_of(
        format=CHUNK_FORMAT,
        version=manifest["version"],
        scenario_sha256=manifest["scenario_sha256"],
        paired=manifest["paired"],
        arm=arm,
        seed=manifest["seed"],
        first_episode=first,
        episodes=count,
        total_episodes=manifest["episodes"],
    )


def chunk_path(out: Path, arm, first: int) -> Path:
    """The file of the chunk of ``arm`` (an ``Arm``) starting at episode ``first``."""
    return out / CHUNKS / f"{arm.name}-{first:06d}.parquet"


def stored_chunk(path: Path, identity: dict, force: bool) -> pd.DataFrame | None:
    """The verified chunk at ``path``, or None when there is none (or, with ``force``, when
    it was damaged and has been deleted to be computed again)."""
    if not os.path.lexists(path):
        return None
    try:
        df = read_table(path, identity)
        first, count = identity["first_episode"], identity["episodes"]
        rows = df["episode"].tolist() if "episode" in df else None
        if rows != list(range(first, first + count)) or set(df.get("arm", [])) != {identity["arm"]}:
            raise DamagedFileError(
                f"{path}: does not hold episodes {first}..{first + count - 1} of arm "
                f"{identity['arm']}; delete it (it is computed again) or rerun with --force"
            )
        return df
    except DamagedFileError:
        if not force:
            raise
        remove_path(path)
        return None


def check_chunk_names(chunks: Path, expected: set[str], force: bool) -> None:
    """Refuse (or with ``force`` delete) anything in ``chunks/`` that is not one of this
    experiment's chunk files (a file copied in, a chunk of another chunk size)."""
    for entry in sorted(chunks.iterdir()):
        if entry.name in expected or is_temporary(entry.name):
            continue
        if not force:
            raise DamagedFileError(
                f"{entry}: not a chunk of this experiment (its chunks are "
                f"<arm>-<first episode>.parquet); delete it or rerun with --force"
            )
        remove_path(entry)
