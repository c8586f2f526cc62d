"""The calibration killed with SIGKILL resumes; two workers share a study; the shipped
``seed-calibrated`` preset plays the figures stored in ``docs/calibration.json``."""

from __future__ import annotations

import json
import math
import os
import signal
import sqlite3
import subprocess
import sys
import time
from pathlib import Path

import pytest
from calibrate_files import tiny_file

ROOT = Path(__file__).resolve().parents[1]
pytestmark = pytest.mark.slow
optuna = pytest.importorskip("optuna")


def _command(file: Path, out: Path, *extra: str) -> list[str]:
    return [sys.executable, "-m", "uavintercept", "calibrate", str(file), "--out", str(out), *extra]


def _env() -> dict:
    return {**os.environ, "PYTHONPATH": str(ROOT / "src")}


def _finished(out: Path) -> int:
    db = out / "study.db"
    if not db.exists():
        return 0
    try:
        with sqlite3.connect(db, timeout=30) as con:
            rows = con.execute(
                "SELECT COUNT(*) FROM trials WHERE state IN ('COMPLETE', 'PRUNED')"
            ).fetchone()
    except sqlite3.OperationalError:  # tables not made yet
        return 0
    return int(rows[0])


def _study(out: Path):
    return optuna.load_study(study_name="tiny", storage=f"sqlite:///{out / 'study.db'}")


def test_sigkill_mid_search_then_resume(tmp_path):
    file, out = tiny_file(tmp_path, trials=8), tmp_path / "out"
    proc = subprocess.Popen(
        _command(file, out), env=_env(), stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL
    )
    deadline = time.monotonic() + 600
    while _finished(out) < 3 and proc.poll() is None and time.monotonic() < deadline:
        time.sleep(0.2)
    assert proc.poll() is None, "the calibration ended before it could be killed"
    proc.send_signal(signal.SIGKILL)
    proc.wait()
    killed_at = _finished(out)
    assert 3 <= killed_at < 8
    assert not (out / "calibration.json").exists()  # nothing that looks finished
    res = subprocess.run(_command(file, out), env=_env(), capture_output=True, text=True)
    assert res.returncode == 0, res.stderr
    data = json.loads((out / "calibration.json").read_text())
    assert data["trials"]["finished"] == 8
    played = [line for line in res.stderr.splitlines() if line.startswith("trial ")]
    assert len(played) == 8 - killed_at  # only the missing trials were played
    states = [t.state for t in _study(out).trials]
    running = states.count(optuna.trial.TrialState.RUNNING)
    failed = states.count(optuna.trial.TrialState.FAIL)
    assert running + failed <= 1  # the trial the kill interrupted, if any: not counted


def test_two_workers_share_one_study(tmp_path):
    file, out = tiny_file(tmp_path, trials=8), tmp_path / "out"
    # the helper fills the study up to 4 trials, the main worker (started once the helper has
    # finished one) up to the file's 8, so each plays some whatever the machine's load: with
    # both started at once and both aiming at 8, a loaded machine let one play them all
    helper = subprocess.Popen(_command(file, out, "--search-only", "--trials", "4"),
                              env=_env(), stderr=subprocess.PIPE, text=True)  # fmt: skip
    seen = []
    for line in helper.stderr:
        seen.append(line)
        if line.startswith("trial "):
            break
    main = subprocess.run(_command(file, out), env=_env(), capture_output=True, text=True)
    _, rest = helper.communicate(timeout=600)
    helper_err = "".join(seen) + rest
    assert helper.returncode == 0 and main.returncode == 0, main.stderr + helper_err
    study = _study(out)
    counted = [t for t in study.trials if t.state.is_finished() and t.state.name != "FAIL"]
    assert len(counted) >= 8
    by_main = sum(line.startswith("trial ") for line in main.stderr.splitlines())
    by_helper = sum(line.startswith("trial ") for line in helper_err.splitlines())
    assert by_main + by_helper == len(counted) and by_main and by_helper
    data = json.loads((out / "calibration.json").read_text())
    assert len(data["costs"]["sessions"]) == 2


def test_shipped_preset_plays_its_stored_figures():
    from uavintercept.config.loading import load_scenario
    from uavintercept.experiments.calibrate.rerun import rerun_preset
    from uavintercept.experiments.requirements import kinematic_requirements

    data = json.loads((ROOT / "docs" / "calibration.json").read_text())
    need = kinematic_requirements(load_scenario("seed-fig8"))
    rerun = rerun_preset(data, one_pass_s=need["one_pass_s"])
    assert rerun["matches_best"]
    stored = data["best"][0]["per_seed"]
    for mine, theirs in zip(rerun["per_seed"], stored, strict=True):
        for key in ("paired.max", "paired.p_positive", "paired.both_captured_share"):
            a, b = mine[key], theirs[key]
            assert (a is None or math.isnan(a)) if b is None else a == pytest.approx(b, abs=1e-9)
    assert rerun["reproduces"]


def _running(out: Path) -> list[int]:
    """Numbers of the trials RUNNING in the study (none while its tables are not made)."""
    try:
        with sqlite3.connect(out / "study.db", timeout=30) as con:
            rows = con.execute("SELECT number FROM trials WHERE state = 'RUNNING'").fetchall()
    except sqlite3.OperationalError:
        return []
    return [int(r[0]) for r in rows]


def test_sigkill_during_a_trial_then_resume_counts_no_trial_twice(tmp_path):
    """Killed while a trial is being played (after 2 finished ones): the rerun plays only the
    missing trials, the interrupted one never counts (left RUNNING, or failed once stale), and
    the study ends with exactly ``trials`` finished trials, each number once."""
    file, out = tiny_file(tmp_path, trials=6), tmp_path / "out"
    proc = subprocess.Popen(
        _command(file, out), env=_env(), stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL
    )
    deadline, interrupted = time.monotonic() + 600, []
    while proc.poll() is None and time.monotonic() < deadline:
        interrupted = _running(out) if _finished(out) >= 2 else []
        if interrupted:
            break
        time.sleep(0.02)
    assert proc.poll() is None and interrupted, "no trial was running when it could be killed"
    proc.send_signal(signal.SIGKILL)
    proc.wait()
    killed_at = _finished(out)
    assert 2 <= killed_at < 6
    assert not (out / "calibration.json").exists()
    res = subprocess.run(
        _command(file, out, "--search-only"), env=_env(), capture_output=True, text=True
    )
    assert res.returncode == 0, res.stderr
    played = [line for line in res.stderr.splitlines() if line.startswith("trial ")]
    assert len(played) == 6 - killed_at  # the interrupted trial is not played again as itself
    trials = _study(out).trials
    done = [t for t in trials if t.state.is_finished() and t.state.name in ("COMPLETE", "PRUNED")]
    assert len(done) == 6
    numbers = [t.number for t in trials]
    assert len(set(numbers)) == len(numbers)
    for number in interrupted:  # the trial the kill interrupted: never counted
        state = trials[number].state
        assert state in (optuna.trial.TrialState.RUNNING, optuna.trial.TrialState.FAIL), state
