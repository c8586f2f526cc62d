"""``calibrate()``: the whole calibration into one directory, resumable.

The directory holds ``calibration.toml`` (the latest file run on it), ``search.json`` (what
defines the trials: a rerun with a file that searches differently is refused unless
``force``), ``study.db`` (the Optuna study), and at the end
``calibration.json`` and ``seed-calibrated.toml`` (``results``). Those two are written only
once the search and the re-evaluation are done, each atomically, so a directory holding them
holds a finished calibration.
"""

from __future__ import annotations

import warnings
from collections.abc import Callable
from pathlib import Path

from uavintercept.config.loading import load_scenario
from uavintercept.experiments.calibrate import finish, results
from uavintercept.experiments.calibrate.model import CalibrationError, load_calibration
from uavintercept.experiments.calibrate.search import run_search, study_errors
from uavintercept.experiments.calibrate.size import check_size
from uavintercept.files import is_temporary, write_atomically
from uavintercept.records.output import (
    LEGACY_MARKER,
    check_output_dir,
    make_dirs,
    mark_directory,
    marker_name,
    writing_into,
)

COPY = "calibration.toml"  # the latest file that worked on the study
IDENTITY = "search.json"  # what defines its trials (CalibrationFile.search_identity)
KIND = "calibration"  # the kind of result directory (``records.output``)
CALIBRATION_FILES = frozenset(
    {
        COPY,
        IDENTITY,
        "study.db",
        "study.db-journal",
        "study.db-wal",
        "study.db-shm",
        "calibration.json",
        "seed-calibrated.toml",
    }
)


def prepare(out: Path, text: str, identity: str, force: bool) -> None:
    """Create ``out``, or check that it holds the same search (``search_identity``).

    Safe against another worker preparing the same directory at the same moment: the marker
    comes first, the files are written atomically, and a directory holding nothing but the
    marker counts as new. The file's copy is updated to the latest text.
    """
    out = Path(out)
    check_output_dir(out, KIND, CALIBRATION_FILES)
    ident = out / IDENTITY
    contents = {p.name for p in out.iterdir()} if out.is_dir() else set()
    marks = {LEGACY_MARKER, marker_name(KIND)}
    started = {n for n in contents if n not in marks and not is_temporary(n)}
    if started and (not ident.exists() or ident.read_text() != identity):
        if not force:
            raise CalibrationError(
                f"--out {out}: holds a calibration of another search (its targets, space, "
                "base scenarios, seed or rungs differ); refusing to resume. Use --force to "
                "start it afresh"
            )
        with writing_into(out, "cannot start the calibration afresh in it"):
            for name in CALIBRATION_FILES:  # only what a calibration writes
                (out / name).unlink(missing_ok=True)
    make_dirs(out, "the calibration's directory")
    with writing_into(out, "cannot write the calibration into it"):
        mark_directory(out, KIND)
        for name, body in ((IDENTITY, identity), (COPY, text)):
            write_atomically(out / name, body)


def calibrate(
    file: Path,
    *,
    out: Path,
    trials: int | None = None,
    search_only: bool = False,
    force: bool = False,
    command: str | None = None,
    on_trial: Callable[[object, int], None] | None = None,
    on_progress: Callable[[str], None] | None = None,
) -> Path | None:
    """Run (or resume) a calibration.

    Args:
        file: the calibration TOML file.
        out: its directory.
        trials: finished trials the study should hold (default: the file's budget).
        search_only: add trials only (an extra worker on a shared study); no final stage.
        force: start afresh in a directory holding a calibration of another file.
        command: the command line recorded in the report data.
        on_trial: callback (frozen trial, finished trials) after each trial.
        on_progress: callback with a line describing the final stage's step.

    Returns:
        The path of ``calibration.json``, or None with ``search_only``.
    """
    say = on_progress or (lambda msg: None)
    cal, mc, fig8 = load_calibration(file)
    n = trials or cal.budget.trials
    check_size(cal, n, mc, str(file))  # (before the directory is made)
    prepare(out, Path(file).read_text(encoding="utf-8"), cal.search_identity(), force)
    with study_errors(out):  # (a damaged study.db: one line naming it)
        study = run_search(cal, mc, fig8, out, trials=n, on_trial=on_trial)
        if search_only:
            return None
        with warnings.catch_warnings():
            warnings.simplefilter("ignore", UserWarning)  # the scenarios' kinematics notes
            best = finish.reevaluate(study, cal, mc, fig8, say)
            sens = None
            if best and cal.budget.sensitivity:
                sens = finish.sensitivity(study, cal, mc, fig8, best[0], say)
        imp = finish.importances(study, cal)
        command = command or f"uavintercept calibrate {file} --trials {n} --out {out}"
        data = results.build(
            study, cal, mc, file=str(file), command=command, best=best, sens=sens, imp=imp
        )
        preset = None
        if best:
            ref = cal.scenario
            with warnings.catch_warnings():
                warnings.simplefilter("ignore", UserWarning)
                base = load_scenario(Path(file).parent / ref if ref.endswith(".toml") else ref)
                preset = results.preset_scenario(base, data)
    return results.write(out, data, preset)
