"""Where the project writes, safely: result directories of each kind, and single files.

Every command that writes goes through this module, so that none overwrites what it did not
write:

- A **result directory** (``run``, ``experiment``, and later ``sweep``, ``calibration``) is
  owned by one kind: it holds the marker ``.uavintercept-<kind>`` (JSON: kind, package
  version) and only the names that kind writes (``check_output_dir``). A directory of another
  kind, a directory with a file the kind does not write, or a non-empty directory without a
  marker is refused, so ``run --out <an experiment>`` cannot wipe an experiment. (Directories
  written before markers had kinds hold ``.uavintercept``; their kind is read from their files.)
- A **single file** in a shared directory (``reproduce``'s report and figures, ``animate``'s
  GIF) carries the words ``written by uavintercept <command>`` in its bytes; an existing file
  without them is refused unless the user passes ``--force`` (``records.signed``).
- **Names** that come from a scenario become file names only through ``safe_name``, so no
  output lands outside the chosen folder (a scenario named ``"../../escaped"``).

Files are written into a hidden sibling first and moved into place at the end (``staged``,
``signed.replacing``), so an interrupted or failed command never leaves output that looks complete.
A directory that cannot be created or written is a ``PlaceError`` naming the path and the
cause (exit status 1 on the command line).
"""

from __future__ import annotations

import json
import os
import re
import shutil
import tempfile
from collections.abc import Collection, Iterator
from contextlib import contextmanager
from pathlib import Path

from uavintercept.errors import PlaceError, UserError, shown_path
from uavintercept.files import is_temporary, write_atomically
from uavintercept.version import __version__

LEGACY_MARKER = ".uavintercept"  # written by uavintercept 0.1.0 into runs and experiments alike
MARKER_PREFIX = ".uavintercept-"
RUN_FILES = frozenset(
    {
        "episodes.parquet",
        "attackers.parquet",
        "detections.parquet",
        "scenario.toml",
        "summary.json",
        "snapshot.png",
        "trajectories",
        "trajectories.npz",  # (written before trajectories were streamed)
    }
)
MAX_NAME = 100  # characters of a name made from a scenario's name


class OutputError(UserError):
    """The output place cannot be used; the message says why and what to do."""


def safe_name(name: str, fallback: str = "scenario") -> str:
    """``name`` as a single file name: letters, digits, ``.``, ``_`` and ``-`` kept, every
    other run of characters (``/`` included) made one ``-``, no leading dot or dash, at most
    ``MAX_NAME`` characters; ``fallback`` if nothing is left. ``"../../escaped"`` ->
    ``"escaped"``."""
    cleaned = re.sub(r"[^\w.-]+", "-", name, flags=re.UNICODE).lstrip(".-")[:MAX_NAME]
    cleaned = cleaned.rstrip(".-")
    return cleaned or fallback


def default_out(*parts: str, root: Path = Path("results")) -> Path:
    """``root / safe_name("-".join(parts))``: the default output of a command."""
    return Path(root) / safe_name("-".join(parts))


def marker_name(kind: str) -> str:
    """The marker file of a result directory of ``kind``: ``.uavintercept-<kind>``."""
    return f"{MARKER_PREFIX}{kind}"


def directory_kind(out: Path) -> str | None:
    """The kind of result directory ``out`` is (from its marker), or None if it has none.

    Raises:
        OutputError: more than one marker, or one that is not uavintercept's.
    """
    out = Path(out)
    markers = sorted(
        p for p in out.iterdir() if p.name.startswith(MARKER_PREFIX) and not is_temporary(p.name)
    )
    if len(markers) > 1:
        names = ", ".join(p.name for p in markers)
        raise OutputError(f"{out}: holds the markers of several kinds ({names}); refusing it")
    if markers:
        kind = markers[0].name.removeprefix(MARKER_PREFIX)
        try:
            data = json.loads(markers[0].read_text())
            ok = isinstance(data, dict) and data.get("kind") == kind
        except (OSError, UnicodeDecodeError, ValueError):
            ok = False
        if not ok:
            raise OutputError(
                f"{markers[0]}: not a marker written by uavintercept; delete it or choose "
                "another --out"
            )
        return kind
    if (out / LEGACY_MARKER).is_file():
        return "experiment" if (out / "experiment.json").exists() else "run"
    return None


def with_article(noun: str) -> str:
    """``noun`` after its indefinite article: "an experiment", "a sweep"."""
    return f"an {noun}" if noun[:1] in "aeiou" else f"a {noun}"


def remove_path(path: Path) -> None:
    """Remove a file or a link, or a folder with everything in it."""
    if path.is_dir() and not path.is_symlink():
        shutil.rmtree(path)
    else:
        path.unlink()


def check_output_dir(
    out: Path, kind: str | None = None, names: Collection[str] | None = None
) -> None:
    """Refuse ``out`` unless it is absent, empty, or a directory of ``kind`` holding only
    ``names`` (besides its marker and hidden temporary files).

    Args:
        out: the directory.
        kind: the kind of result directory (``run``, ``experiment``, ...); None accepts any
            directory with a uavintercept marker, as 0.1.0 did (for callers not yet given a
            kind of their own).
        names: the names ``kind`` writes at the top of its directory; None: not checked.

    Raises:
        OutputError: one line naming what is there and what to do.
    """
    out = Path(out)
    if out.exists() and not out.is_dir():
        raise OutputError(f"--out {out}: exists and is not a directory")
    if not out.is_dir():
        return
    # a command killed while writing its marker leaves only a hidden temporary: still empty
    entries = [p.name for p in out.iterdir() if not is_temporary(p.name)]
    if not entries:
        return
    found = directory_kind(out)
    if found is None:
        marker = marker_name(kind or "<kind>")
        raise OutputError(
            f"--out {out}: the directory exists and was not written by uavintercept (no "
            f"{marker} file); choose another directory or empty it"
        )
    if kind is None:
        return
    if found != kind:
        raise OutputError(
            f"--out {out}: holds a uavintercept {found}, not {with_article(kind)}; `{kind}` "
            "does not overwrite it: choose another --out"
        )
    if names is None:
        return
    marks = {marker_name(kind), LEGACY_MARKER}
    foreign = sorted(
        n for n in entries if n not in names and n not in marks and not is_temporary(n)
    )
    if foreign:
        raise OutputError(
            f"--out {out}: holds {foreign[0]!r}, which uavintercept {kind} did not write; move "
            "it away or choose another --out"
        )


def mark_directory(directory: Path, kind: str) -> None:
    """Write the marker of ``kind`` into ``directory`` (and drop a legacy marker)."""
    directory = Path(directory)
    data = {"format": "uavintercept-output", "kind": kind, "version": __version__}
    # atomic (a killed command leaves no half marker), and per process (two workers of one
    # calibration may mark its directory at once)
    write_atomically(directory / marker_name(kind), json.dumps(data) + "\n")
    (directory / LEGACY_MARKER).unlink(missing_ok=True)


def make_dirs(path: Path, what: str = "the output directory") -> list[Path]:
    """``mkdir -p path``; returns the directories made (deepest first).

    Raises:
        OutputError: a file is in the way (the path given is of the wrong kind).
        PlaceError: the system refuses (no permission, a read-only system, a full disk).
    """
    path = Path(path)
    made = [p for p in [path, *path.absolute().parents] if not p.exists()]
    blocker = next((p for p in [path, *path.parents] if p.exists() and not p.is_dir()), None)
    if blocker is not None:  # (a path of the wrong kind is the user's input: exit status 2)
        raise OutputError(
            f"{shown_path(path)}: cannot create {what}: {blocker} is a file, not a directory"
        )
    try:
        path.mkdir(parents=True, exist_ok=True)
    except OSError as err:
        raise PlaceError(
            err.errno, f"cannot create {what}: {err.strerror}", shown_path(path)
        ) from None
    return made


@contextmanager
def staged(out: Path, kind: str = "run", names: Collection[str] = RUN_FILES) -> Iterator[Path]:
    """A hidden temporary sibling of ``out`` to write a result directory into, moved to
    ``out`` at the end (with the marker of ``kind``).

    If the block raises (an error, Ctrl-C), the temporary directory and any parent directory
    made for it are removed and ``out`` is left as it was; if it succeeds, a previous result
    of the same kind in ``out`` is replaced (checked again just before, in case something
    was added meanwhile).

    Raises:
        OutputError: ``out`` is unusable (``check_output_dir``).
        PlaceError: ``out``'s parent cannot be created or written.
    """
    out = Path(out)
    check_output_dir(out, kind, names)
    made = make_dirs(out.parent, f"the parent directory of --out {out}")
    try:
        tmp = Path(tempfile.mkdtemp(prefix=f".{out.name}.tmp-", dir=out.parent))
        tmp.chmod(0o755)  # mkdtemp makes it private; a results directory is not
    except OSError as err:
        remove_made(made)
        raise PlaceError(
            err.errno, f"cannot write into {out.parent}: {err.strerror}", str(out)
        ) from None
    try:
        yield tmp
        with writing_into(out, f"cannot write the {kind} into it"):
            mark_directory(tmp, kind)
            if out.exists():
                check_output_dir(out, kind, names)
            replace_directory(tmp, out)
    except BaseException:
        shutil.rmtree(tmp, ignore_errors=True)
        remove_made(made)
        raise


def replace_directory(new: Path, out: Path) -> None:
    """Move the directory ``new`` to ``out``; a directory already at ``out`` is first moved
    aside (so a refusal of the system leaves it whole) and deleted once ``new`` is in place."""
    if not out.exists():
        new.rename(out)
        return
    old = out.with_name(f".{out.name}.tmp-old-{os.getpid()}")
    out.rename(old)
    try:
        new.rename(out)
    except BaseException:
        old.rename(out)
        raise
    shutil.rmtree(old, ignore_errors=True)


@contextmanager
def writing_into(directory: Path, what: str) -> Iterator[None]:
    """The system's refusal to write inside ``directory`` (no permission, an immutable or
    read-only directory, a full disk) as a ``PlaceError`` naming ``directory`` as the user
    gave it, not a file of the package's inside it (its marker, its manifest)."""
    try:
        yield
    except (PlaceError, UserError):
        raise
    except OSError as err:
        cause = err.strerror or str(err) or type(err).__name__
        raise PlaceError(err.errno, f"{what}: {cause}", shown_path(directory)) from None


def remove_made(made: list[Path]) -> None:
    for parent in made:  # deepest first; one that something else filled meanwhile stays
        try:
            parent.rmdir()
        except OSError:
            break


def listing(out: Path) -> list[Path]:
    """The files and directories of a results directory (not the hidden ones), sorted."""
    return sorted(p for p in Path(out).iterdir() if not p.name.startswith("."))
