"""Malformed inputs of the newer commands (issue 30): every case of ``fuzz_commands`` gives
its exit status, no traceback, at most a few lines ending in one ``error:`` line that names
the problem, and starts no work (no results written, nothing solved into the HJ cache).

The damaged directories are damaged copies of real ones: a recorded run (``uavintercept
run``'s files), a finished sweep (``run_sweep`` in this process) and a calibration's
directory as ``calibrate`` prepares it.
"""

from __future__ import annotations

import json
import shutil
import sqlite3
from pathlib import Path

import pandas as pd
import pyarrow as pa
import pyarrow.parquet as pq
import pytest
from fuzz_commands import CALIBRATION, command_cases
from replay_runs import write_fig8
from typer.testing import CliRunner

from uavintercept.cli import app
from uavintercept.experiments.calibrate.model import load_calibration
from uavintercept.experiments.calibrate.runner import prepare
from uavintercept.experiments.sweep import run_sweep

from fuzz_cases import all_cases

runner = CliRunner()
CASES = command_cases()
TINY_SWEEP = """
[sweep]
scenario = "seed-montecarlo"
episodes = 2
set = { t_max_s = 200.0 }

[[sweep.axis]]
key = "capture_radius_km"
values = [1.0, 2.0]
"""


@pytest.fixture(scope="module")
def made(tmp_path_factory) -> Path:
    """A recorded run and a finished sweep, made once; each case damages a copy."""
    root = tmp_path_factory.mktemp("made")
    write_fig8(root / "run", t_max_s=300.0)
    (root / "sweep.toml").write_text(TINY_SWEEP)
    run_sweep(root / "sweep.toml", out=root / "sw", workers=1, figures=False)
    return root


def _marker(directory: Path, kind: str) -> None:
    directory.mkdir()
    (directory / f".uavintercept-{kind}").write_text(json.dumps({"kind": kind}))


def _damage_run(name: str, run: Path) -> None:
    episodes = run / "episodes.parquet"
    if name == "run_truncated_episodes":
        episodes.write_bytes(episodes.read_bytes()[:300])
    elif name == "run_junk_attackers":
        (run / "attackers.parquet").write_text("junk")
    elif name == "run_text_episode":
        table = pd.read_parquet(episodes)
        table["episode"] = table["episode"].astype(str)
        table.to_parquet(episodes)
    elif name == "run_no_column":
        pd.read_parquet(episodes).drop(columns=["end_time_s"]).to_parquet(episodes)
    elif name == "run_no_scenario":
        (run / "scenario.toml").unlink()
    elif name == "run_other_scenario":
        from uavintercept import load_scenario

        (run / "scenario.toml").write_text(load_scenario("seed-montecarlo").to_toml())
    elif name == "run_bad_index":
        (run / "trajectories" / "index.json").write_text("{ not json")
    elif name == "run_dir_html":
        (run.parent / "d.html").mkdir()
    elif name == "run_user_page":
        (run.parent / "mine.html").write_text("<!DOCTYPE html><p>my own page</p>")
    elif name != "run":
        raise AssertionError(name)


def _damage_sweep(name: str, sw: Path, made: Path) -> None:
    cells = sw / "cells.parquet"
    if name == "sweep_no_cells":
        cells.unlink()
    elif name == "sweep_truncated_cells":
        cells.write_bytes(cells.read_bytes()[:200])
    elif name == "sweep_foreign_cells":  # the same rows, without the sweep's identity
        pq.write_table(pq.read_table(cells).replace_schema_metadata(None), cells)
    elif name == "sweep_altered_cells":  # the identity kept, one number changed
        table = pq.read_table(cells)
        frame = table.to_pandas()
        frame.loc[0, "episodes"] = frame.loc[0, "episodes"] + 1
        altered = pa.Table.from_pandas(frame, preserve_index=False)
        pq.write_table(altered.replace_schema_metadata(table.schema.metadata), cells)
    elif name == "sweep_cells_dir":
        cells.unlink()
        cells.mkdir()
    elif name == "sweep_no_manifest":
        (sw / "sweep.json").unlink()
    elif name == "sweep_other_toml":
        (sw / "sweep.toml").write_text(TINY_SWEEP.replace("episodes = 2", "episodes = 3"))
    elif name == "sweep_bad_scenario":
        (sw / "scenario.toml").write_text("dt_s = -1.0\n")
    elif name != "sweep":
        raise AssertionError(name)


def _calibration_dir(name: str, f: Path, out: Path) -> None:
    cal, _, _ = load_calibration(f)
    identity = "another search" if name == "calibration_other" else cal.search_identity()
    prepare(out, CALIBRATION, identity, force=False)
    if name == "calibration_other":
        (out / "search.json").write_text("another search")
        prepare_again = out / "calibration.toml"
        prepare_again.write_text(CALIBRATION)
    db = out / "study.db"
    if name == "calibration_bad_db":
        db.write_text("not a database, just text")
    elif name == "calibration_truncated_db":
        with sqlite3.connect(db) as con:
            con.execute("create table t (x text)")
            con.executemany("insert into t values (?)", [("x" * 200,)] * 2000)
        db.write_bytes(db.read_bytes()[:8192])
    elif name == "calibration_db_dir":
        db.mkdir()


def _setup(name: str | None, tmp: Path, f: Path, request) -> None:
    if name is None:
        return
    if name == "foreign":
        (tmp / "foreign").mkdir()
        (tmp / "foreign" / "mine.txt").write_text("mine")
    elif name == "experiment_marker":
        _marker(tmp / "exp", "experiment")
        (tmp / "exp" / "experiment.json").write_text("{}")
    elif name == "dir_png":
        (tmp / "d.png").mkdir()
    elif name.startswith("run"):
        made = request.getfixturevalue("made")
        shutil.copytree(made / "run", tmp / "run")
        _damage_run(name, tmp / "run")
    elif name.startswith("sweep"):
        made = request.getfixturevalue("made")
        shutil.copytree(made / "sw", tmp / "sw")
        _damage_sweep(name, tmp / "sw", made)
    elif name.startswith("calibration"):
        _calibration_dir(name, f, tmp / "cal")
    else:
        raise AssertionError(name)


def test_the_corpus_is_large_named_and_a_quarter_quick():
    assert len(CASES) >= 100
    names = [c.name for c in CASES]
    assert len(set(names)) == len(names)
    assert not set(names) & {c.name for c in all_cases()}
    quick = sum(c.extra["quick"] for c in CASES)
    assert quick >= len(CASES) / 4 - 1, quick
    commands = {c.args[0] for c in CASES}
    assert {"sweep", "sweep-plot", "calibrate", "replay", "hj", "reproduce"} <= commands


@pytest.mark.parametrize(
    "case",
    [pytest.param(c, id=c.name, marks=() if c.extra["quick"] else pytest.mark.slow) for c in CASES],
)
def test_malformed_input_gets_one_clear_line(case, tmp_path, monkeypatch, request):
    work = tmp_path / "case"
    work.mkdir()
    cache = tmp_path / "cache"
    monkeypatch.chdir(work)
    monkeypatch.setenv("UAVINTERCEPT_CACHE_DIR", str(cache))
    f = work / "case.toml"
    if case.text is not None:
        f.write_bytes(case.text.encode() if isinstance(case.text, str) else case.text)
    _setup(case.setup, work, f, request)
    args = [a.replace("{f}", str(f)).replace("{tmp}", str(work)) for a in case.args]
    res = runner.invoke(app, args)
    out = res.output
    assert res.exit_code == case.code, (case.name, res.exit_code, out[-2000:])
    assert "Traceback" not in out, (case.name, out[-2000:])
    lines = [line for line in out.splitlines() if line.strip()]
    assert 1 <= len(lines) <= 3, (case.name, lines[:5])
    assert lines[-1].startswith("error: "), (case.name, lines)
    assert case.expected in lines[-1], (case.name, case.expected, lines[-1])
    assert not (work / "results").exists()  # nothing written on a refusal
    for written in ("o", "cal/calibration.json", "docs/reproduction.md", "s.png", "p.html"):
        assert not (work / written).exists(), (case.name, written)
    assert not (cache / "hj").exists()  # no solve
