"""Single files in shared directories, signed by the command that wrote them.

``reproduce``'s report and figures, ``animate``'s GIF and ``replay``'s page are written among
the user's own files, so each carries the words ``written by uavintercept <command>`` in its
bytes (a comment, a PNG text chunk, GIF or MP4 metadata): an existing file without them is
refused unless the user passes ``--force`` (``check_replaceable``), and a file is written into
a hidden temporary beside its place and renamed only when complete (``replacing``).
Result directories are ``records.output``'s.
"""

from __future__ import annotations

import os
from collections.abc import Iterator
from contextlib import contextmanager
from pathlib import Path

from uavintercept import files
from uavintercept.errors import PlaceError
from uavintercept.records.output import OutputError, make_dirs, remove_made

SIGNATURE = "written by uavintercept"  # the words a single file written by a command carries
SIGNATURE_WINDOW = 1 << 20  # bytes searched for them at each end of a file


def signature(command: str) -> str:
    """The words a single file written by ``uavintercept <command>`` carries."""
    return f"{SIGNATURE} {command}"


def carries_signature(path: Path, command: str) -> bool:
    """Whether the file holds ``signature(command)`` in its first or last ``SIGNATURE_WINDOW``
    bytes (where a comment, a PNG text chunk or GIF and MP4 metadata sit)."""
    words = signature(command).encode()
    with open(path, "rb") as f:
        head = f.read(SIGNATURE_WINDOW)
        if words in head:
            return True
        size = f.seek(0, os.SEEK_END)
        if size <= SIGNATURE_WINDOW:
            return False
        f.seek(max(0, size - SIGNATURE_WINDOW))
        return words in f.read()


def check_replaceable(path: Path, command: str, force: bool = False, option: str = "--out") -> None:
    """Refuse to overwrite ``path`` unless it is absent, was written by ``uavintercept
    <command>`` (``carries_signature``), or ``force``.

    Raises:
        OutputError: ``path`` is a directory or not a regular file, or a file of someone else.
    """
    path = Path(path)
    if not os.path.lexists(path):
        return
    if path.is_dir():
        raise OutputError(f"{option} {path}: is a directory, not a file")
    if not path.is_file():
        raise OutputError(f"{option} {path}: exists and is not a regular file")
    if force:
        return
    try:
        ours = carries_signature(path, command)
    except OSError as err:
        raise PlaceError(err.errno, f"cannot read it: {err.strerror}", str(path)) from None
    if not ours:
        raise OutputError(
            f"{option} {path}: exists and was not written by uavintercept {command}; use "
            "--force to overwrite it, or choose another place"
        )


@contextmanager
def replacing(
    path: Path, command: str, force: bool = False, option: str = "--out"
) -> Iterator[Path]:
    """A hidden temporary path beside ``path``, renamed to ``path`` if the block succeeds
    (``check_replaceable`` first; the parent directory is made if needed)."""
    path = Path(path)
    check_replaceable(path, command, force, option)
    made = make_dirs(path.parent, f"the directory of {option} {path}")
    try:
        with files.replacing(path, keep_suffix=True) as tmp:  # (writers pick by the suffix)
            try:
                tmp.touch()
            except OSError as err:
                raise PlaceError(
                    err.errno, f"cannot write into {path.parent}: {err.strerror}", str(path)
                ) from None
            yield tmp
    except BaseException:
        remove_made(made)
        raise
