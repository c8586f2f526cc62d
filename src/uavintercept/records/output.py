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
  GIF) carries the words ``written by uavintercept <command>`` in its bytes (a comment, a PNG
  text chunk, GIF or MP4 metadata); an existing file without them is refused unless the user
  passes ``--force`` (``check_replaceable``, ``replacing``).
- **Names** that come from a scenario become file names only through ``safe_name``, so no
  output lands outside the chosen folder (a scenario named ``"../../escaped"``).

Files are written into a hidden sibling first and moved into place at the end (``staged``,
``replacing``), so an interrupted or failed command never leaves output that looks complete.
A directory that cannot be created or written is a ``PlaceError`` naming the path and the
cause (exit status 1 on the command line).
"""

from __future__ import annotations

import errno
import json
import os
import re
import shutil
import tempfile
from collections.abc import Collection, Iterator
from contextlib import contextmanager
from pathlib import Path

from uavintercept import __version__
from uavintercept.errors import PlaceError, UserError, shown_path

LEGACY_MARKER = ".uavintercept"  # written by uavintercept 0.1.0 into runs and experiments alike
MARKER = LEGACY_MARKER  # (the old name, for code that still imports it)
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
SIGNATURE = "written by uavintercept"  # the words a single file written by a command carries
SIGNATURE_WINDOW = 1 << 20  # bytes searched for them at each end of a file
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
        p for p in out.iterdir() if p.name.startswith(MARKER_PREFIX) and not _ours_temporary(p.name)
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


def _ours_temporary(name: str) -> bool:
    """A hidden temporary file or directory the project makes while writing (``.<name>.tmp``,
    or ``staged``'s ``.<out>.XXXXXX``), which an interrupted command can leave behind."""
    return name.startswith(".") and (name.endswith(".tmp") or ".tmp-" in name)


def _a(kind: str) -> str:
    return f"an {kind}" if kind[:1] in "aeiou" else f"a {kind}"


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
    entries = [p.name for p in out.iterdir() if not _ours_temporary(p.name)]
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
            f"--out {out}: holds a uavintercept {found}, not {_a(kind)}; `{kind}` does not "
            "overwrite it: choose another --out"
        )
    if names is None:
        return
    marks = {marker_name(kind), LEGACY_MARKER}
    foreign = sorted(
        n for n in entries if n not in names and n not in marks and not _ours_temporary(n)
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
    tmp = directory / f".{kind}-marker.{os.getpid()}.tmp"
    tmp.write_text(json.dumps(data) + "\n")
    tmp.replace(directory / marker_name(kind))
    (directory / LEGACY_MARKER).unlink(missing_ok=True)


def make_dirs(path: Path, what: str = "the output directory") -> list[Path]:
    """``mkdir -p path``; returns the directories made (deepest first).

    Raises:
        PlaceError: it cannot be made (a file in the way, no permission, a read-only system).
    """
    path = Path(path)
    made = [p for p in [path, *path.absolute().parents] if not p.exists()]
    blocker = next((p for p in [path, *path.parents] if p.exists() and not p.is_dir()), None)
    if blocker is not None:
        raise PlaceError(
            errno.ENOTDIR, f"cannot create {what}: {blocker} is a file, not a directory", str(path)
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
        _remove_made(made)
        raise PlaceError(
            err.errno, f"cannot write into {out.parent}: {err.strerror}", str(out)
        ) from None
    try:
        yield tmp
        mark_directory(tmp, kind)
        if out.exists():
            check_output_dir(out, kind, names)
            shutil.rmtree(out)
        tmp.rename(out)
    except BaseException:
        shutil.rmtree(tmp, ignore_errors=True)
        _remove_made(made)
        raise


def _remove_made(made: list[Path]) -> None:
    for parent in made:  # deepest first; one that something else filled meanwhile stays
        try:
            parent.rmdir()
        except OSError:
            break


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
        fd, name = tempfile.mkstemp(
            prefix=f".{path.name}.", suffix=f".tmp{path.suffix}", dir=path.parent
        )
    except OSError as err:
        _remove_made(made)
        raise PlaceError(
            err.errno, f"cannot write into {path.parent}: {err.strerror}", str(path)
        ) from None
    os.close(fd)
    tmp = Path(name)
    try:
        yield tmp
        tmp.chmod(0o644)  # mkstemp makes it private; an output file is not
        tmp.replace(path)
    except BaseException:
        tmp.unlink(missing_ok=True)
        _remove_made(made)
        raise


def listing(out: Path) -> list[Path]:
    """The files and directories of a results directory (not the hidden ones), sorted."""
    return sorted(p for p in Path(out).iterdir() if not p.name.startswith("."))


def write_files(results, directory: Path, snapshot: bool = True) -> None:
    """Write a run's files into ``directory`` (normally the one ``staged`` yields).

    The files: episodes.parquet, attackers.parquet, detections.parquet, scenario.toml,
    summary.json, and if episodes were recorded ``trajectories/`` (``index.json`` and one
    ``chunk-NNNNN.npz`` per simulated chunk, see ``trajectory_store``) and snapshot.png of the
    first recorded episode. Trajectories already streamed into ``directory/trajectories`` stay
    where they are; streamed elsewhere, they are copied file by file; in memory, they are
    written as one chunk. (``staged`` adds the marker when the block ends.)
    """
    from uavintercept.records.results import to_json
    from uavintercept.records.store import TRAJECTORY_DIR, ChunkWriter, TrajectoryStore

    directory = Path(directory)
    results.episodes.to_parquet(directory / "episodes.parquet", index=False)
    results.attackers.to_parquet(directory / "attackers.parquet", index=False)
    results.detections.to_parquet(directory / "detections.parquet", index=False)
    (directory / "scenario.toml").write_text(results.scenario.to_toml())
    traj = results.trajectories
    if traj is not None:
        dest = directory / TRAJECTORY_DIR
        if isinstance(traj, TrajectoryStore):
            if not (dest.exists() and dest.samefile(traj.directory)):
                traj.copy_to(dest)
        else:
            writer = ChunkWriter(dest)
            writer.write(traj)
            writer.close()
        if snapshot:
            from uavintercept.viz.snapshot import snapshot as draw

            episode = int(traj.episodes[0])
            row = results.episodes.set_index("episode").loc[episode]
            title = (
                f"{results.scenario.name}, episode {episode}: {row['outcome']} at "
                f"{row['end_time_s']:.1f} s"
            )
            path = directory / "snapshot.png"
            draw(traj.episode(episode), results.scenario, episode, path, title)
    (directory / "summary.json").write_text(to_json(results.summary()))


def write_run(results, out: Path, snapshot: bool = True) -> list[Path]:
    """Write a run's files (``write_files``) into ``out``, all or nothing; returns the paths."""
    with staged(out) as tmp:
        write_files(results, tmp, snapshot)
    return listing(out)
