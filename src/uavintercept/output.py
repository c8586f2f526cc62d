"""Writing a run's files into an output directory, all or nothing.

Files are written into a hidden sibling directory first and moved into place at the end, so
an interrupted or failed run never leaves a directory that looks complete. A directory is
"ours" when it holds the marker file ``.uavintercept``; an existing non-empty directory
without it is refused rather than overwritten.
"""

from __future__ import annotations

import shutil
import tempfile
from pathlib import Path

from uavintercept import __version__
from uavintercept.results import Results, to_json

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


def write_run(results: Results, out: Path, snapshot: bool = True) -> list[Path]:
    """Write episodes.parquet, attackers.parquet, detections.parquet, summary.json,
    scenario.toml, trajectories.npz and snapshot.png into ``out``; returns the paths."""
    check_output_dir(out)
    out.parent.mkdir(parents=True, exist_ok=True)
    tmp = Path(tempfile.mkdtemp(prefix=f".{out.name}.", dir=out.parent))
    tmp.chmod(0o755)  # mkdtemp makes it private; a results directory is not
    try:
        results.episodes.to_parquet(tmp / "episodes.parquet", index=False)
        results.attackers.to_parquet(tmp / "attackers.parquet", index=False)
        results.detections.to_parquet(tmp / "detections.parquet", index=False)
        (tmp / "scenario.toml").write_text(results.scenario.to_toml())
        if results.trajectories is not None:
            results.trajectories.save(tmp / "trajectories.npz")
            if snapshot:
                from uavintercept.plotting import snapshot as draw

                episode = int(results.trajectories.episodes[0])
                row = results.episodes.set_index("episode").loc[episode]
                title = (
                    f"{results.scenario.name}, episode {episode}: {row['outcome']} at "
                    f"{row['end_time_s']:.1f} s"
                )
                draw(results.trajectories, results.scenario, episode, tmp / "snapshot.png", title)
        (tmp / "summary.json").write_text(to_json(results.summary()))
        (tmp / MARKER).write_text(f"uavintercept {__version__}\n")
        if out.exists():
            shutil.rmtree(out)
        tmp.rename(out)
    except BaseException:
        shutil.rmtree(tmp, ignore_errors=True)
        raise
    return sorted(p for p in out.iterdir() if not p.name.startswith("."))
