"""The directory of a job that resumes (an experiment, a sweep): its manifest, and the checks
that refuse what does not belong to it.

Such a directory holds a marker of its kind (``records.output``), a JSON manifest (what was
asked: a rerun resumes only the same job) and a folder of finished pieces of work (chunks,
tasks). :func:`prepare` writes the marker, then the manifest, and its caller then the work, so
that a job killed at any moment leaves a directory it resumes. Only the files the job writes
are ever removed.
"""

from __future__ import annotations

import json
import os
from collections.abc import Collection
from pathlib import Path

from uavintercept.errors import DamagedFileError
from uavintercept.files import write_atomically
from uavintercept.records.output import (
    OutputError,
    check_output_dir,
    make_dirs,
    mark_directory,
    remove_path,
    with_article,
    writing_into,
)

AFRESH = "rerun with --force (which starts it afresh)"


def read_manifest(path: Path, noun: str) -> dict | None:
    """The manifest at ``path`` (None if there is none).

    Args:
        path: the manifest file.
        noun: what the directory holds (``experiment``, ``sweep``), for the messages.

    Raises:
        DamagedFileError: it is a directory, not JSON, or not a JSON object.
    """
    if not os.path.lexists(path):
        return None
    what = f"delete the directory or {AFRESH}"
    if not path.is_file():
        raise DamagedFileError(f"{path}: not a file, so not this {noun}'s manifest; {what}")
    try:
        data = json.loads(path.read_text(encoding="utf-8"))
    except (UnicodeDecodeError, ValueError):
        raise DamagedFileError(f"{path}: not valid JSON (damaged or truncated); {what}") from None
    if not isinstance(data, dict):
        raise DamagedFileError(f"{path}: not {with_article(noun)} manifest; {what}")
    return data


def remove(out: Path, names: Collection[str]) -> None:
    """Remove the files and folders ``names`` from ``out`` (never anything else)."""
    for name in names:
        if os.path.lexists(out / name):
            remove_path(out / name)


def prepare(
    out: Path,
    *,
    kind: str,
    names: Collection[str],
    manifest_name: str,
    manifest: dict,
    work: str,
    force: bool,
) -> None:
    """Create ``out`` for the job of ``manifest``, or check that it holds this very job.

    A directory whose stored manifest equals ``manifest`` is kept as it is (to resume); one
    killed before its manifest was written, with nothing in ``work`` yet, counts as this job.
    Then the marker and the manifest are written; the caller writes the rest.

    Args:
        out: the directory.
        kind: its kind (``records.output``), which is also the noun of the messages.
        names: every name the job writes at the top of ``out``.
        manifest_name: the manifest's file name.
        manifest: the job's manifest (JSON-ready).
        work: the folder of finished pieces of work (a name in ``names``).
        force: start afresh over another job's directory or a damaged manifest, instead of
            refusing.

    Raises:
        OutputError: ``out`` is a file, a directory uavintercept did not write, one of
            another kind, or (without ``force``) of another job of this kind.
        DamagedFileError: (without ``force``) the manifest is damaged, or ``work`` is not a
            folder.
    """
    check_output_dir(out, kind, names)
    work_dir = out / work
    if out.is_dir() and any(out.iterdir()):
        try:
            old = read_manifest(out / manifest_name, kind)
        except DamagedFileError:
            if not force:
                raise
            old = {}
        missing = old is None
        if missing and not (work_dir.is_dir() and any(work_dir.iterdir())):
            old = manifest  # (killed before its manifest was written: nothing was computed)
        old = old or {}
        broken = os.path.lexists(work_dir) and not work_dir.is_dir()
        if broken and old == manifest and not force:
            raise DamagedFileError(
                f"{work_dir}: not a directory, so not this {kind}'s {work}; delete it or {AFRESH}"
            )
        if old != manifest and not force:
            if missing:
                what = f"results in {work}/ without their {manifest_name}"
            else:
                keys = [*manifest, *(k for k in old if k not in manifest)]
                diff = [k for k in keys if old.get(k) != manifest.get(k)]
                what = f"another {kind} (differs in {', '.join(diff)})"
            raise OutputError(
                f"--out {out}: holds {what}; refusing to resume. Use --force to start it afresh"
            )
        if old != manifest or broken:
            with writing_into(out, f"cannot start the {kind} afresh in it"):
                remove(out, names)
    make_dirs(out, f"the {kind}'s directory")
    with writing_into(out, f"cannot write the {kind} into it"):
        mark_directory(out, kind)
        write_atomically(out / manifest_name, json.dumps(manifest, indent=2) + "\n")
