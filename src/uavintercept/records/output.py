"""Writing a run's files into an output directory, all or nothing.

Files are written into a hidden sibling directory first (``staged``) and moved into place at
the end, so an interrupted or failed run never leaves a directory that looks complete; the
command line streams the trajectories into that hidden directory while the run goes on. A
directory is "ours" when it holds the marker file ``.uavintercept``; an existing non-empty
directory without it is refused rather than overwritten.
"""

from __future__ import annotations

import shutil
import tempfile
from collections.abc import Iterator
from contextlib import contextmanager
from pathlib import Path

from uavintercept import __version__
from uavintercept.records.results import Results, to_json
from uavintercept.records.store import TRAJECTORY_DIR, ChunkWriter, TrajectoryStore

MARKER = ".uavintercept"


class OutputError(ValueError):
    """The output directory cannot be used; the message says why."""


def check_output_dir(out: Path) -> None:
    """Refuse an existing path that is a file, or a non-empty directory that is not ours."""
    if out.exists() and not out.is_dir():
        raise OutputError(f"--out {out}: exists and is not a directory")
    if out.is_dir() and any(out.iterdir()) and not (out / MARKER).exists():
        raise OutputError(
            f"--out {out}: the directory exists and was not written by uavintercept "
            f"(no {MARKER} file); choose another directory or empty it"
        )


@contextmanager
def staged(out: Path) -> Iterator[Path]:
    """A hidden temporary sibling of ``out`` to write a run into, moved to ``out`` at the end.

    If the block raises (an error, Ctrl-C), the temporary directory and any parent directory
    made for it are removed and ``out`` is left as it was; if it succeeds, a previous run in
    ``out`` is replaced.

    Raises:
        OutputError: ``out`` is unusable (``check_output_dir``).
    """
    out = Path(out)
    check_output_dir(out)
    made = [p for p in out.absolute().parents if not p.exists()]
    out.parent.mkdir(parents=True, exist_ok=True)
    tmp = Path(tempfile.mkdtemp(prefix=f".{out.name}.", dir=out.parent))
    tmp.chmod(0o755)  # mkdtemp makes it private; a results directory is not
    try:
        yield tmp
        if out.exists():
            shutil.rmtree(out)
        tmp.rename(out)
    except BaseException:
        shutil.rmtree(tmp, ignore_errors=True)
        for parent in made:  # deepest first; one that something else filled meanwhile stays
            try:
                parent.rmdir()
            except OSError:
                break
        raise


def write_files(results: Results, directory: Path, snapshot: bool = True) -> None:
    """Write a run's files into ``directory`` (normally the one ``staged`` yields).

    The files: episodes.parquet, attackers.parquet, detections.parquet, scenario.toml,
    summary.json, and if episodes were recorded ``trajectories/`` (``index.json`` and one
    ``chunk-NNNNN.npz`` per simulated chunk, see ``trajectory_store``) and snapshot.png of the
    first recorded episode. Trajectories already streamed into ``directory/trajectories`` stay
    where they are; streamed elsewhere, they are copied file by file; in memory, they are
    written as one chunk. The marker file comes last.
    """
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
    (directory / MARKER).write_text(f"uavintercept {__version__}\n")


def listing(out: Path) -> list[Path]:
    """The files and directories of a results directory (not the hidden ones), sorted."""
    return sorted(p for p in Path(out).iterdir() if not p.name.startswith("."))


def write_run(results: Results, out: Path, snapshot: bool = True) -> list[Path]:
    """Write a run's files (``write_files``) into ``out``, all or nothing; returns the paths."""
    with staged(out) as tmp:
        write_files(results, tmp, snapshot)
    return listing(out)
