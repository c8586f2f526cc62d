"""Malformed inputs (issue 14): every case of ``fuzz_cases`` gives its exit status, no
traceback, at most a few lines, and a message naming the problem; plus Hypothesis fuzzing of
scenario text. The calls run in-process (typer's CliRunner); a few go through a real process.
"""

from __future__ import annotations

import json
import os
import socket
import subprocess
import sys
from pathlib import Path

import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st
from typer.testing import CliRunner

from uavintercept.cli import app

from fuzz_cases import Case, all_cases, issue_examples

runner = CliRunner()
CASES = all_cases()
QUICK_EVERY = 8  # the default suite runs the issue's examples and every 8th other case


def _param(k: int, case: Case):
    quick = case.name.startswith("issue:") or k % QUICK_EVERY == 0
    return pytest.param(case, id=case.name, marks=() if quick else pytest.mark.slow)


def _marker(directory: Path, kind: str) -> None:
    directory.mkdir()
    (directory / f".uavintercept-{kind}").write_text(json.dumps({"kind": kind}))


def _setup(name: str | None, tmp: Path) -> None:
    if name == "dir":
        (tmp / "adir.toml").mkdir()
    elif name == "fifo":
        os.mkfifo(tmp / "fifo")
    elif name == "socket":
        s = socket.socket(socket.AF_UNIX)
        s.bind(str(tmp / "sock"))
        s.close()
    elif name == "loop":
        os.symlink(tmp / "loop.toml", tmp / "loop.toml")
    elif name == "foreign":
        (tmp / "foreign").mkdir()
        (tmp / "foreign" / "mine.txt").write_text("mine")
    elif name == "experiment_marker":
        _marker(tmp / "exp", "experiment")
        (tmp / "exp" / "experiment.json").write_text("{}")
    elif name in ("run_marker", "run_marker_notes"):
        _marker(tmp / "run", "run")
        (tmp / "run" / "episodes.parquet").write_text("")
        if name == "run_marker_notes":
            (tmp / "run" / "notes.txt").write_text("mine")
    elif name == "two_markers":
        _marker(tmp / "run", "run")
        (tmp / "run" / ".uavintercept-experiment").write_text("{}")
    elif name == "bad_marker":
        (tmp / "run").mkdir()
        (tmp / "run" / ".uavintercept-run").write_text("not json")
    elif name == "user_report":
        (tmp / "docs").mkdir()
        (tmp / "docs" / "reproduction.md").write_text("# my own notes\n")
    elif name == "user_gif":
        (tmp / "mine.gif").write_bytes(b"GIF89a my own picture")
    elif name == "dir_gif":
        (tmp / "d.gif").mkdir()


def run_case(case: Case, tmp: Path):
    """Invoke the case's command in ``tmp`` (the working directory); the result."""
    f = tmp / "case.toml"
    if case.text is not None:
        f.write_bytes(case.text.encode() if isinstance(case.text, str) else case.text)
    _setup(case.setup, tmp)
    args = [a.replace("{f}", str(f)).replace("{tmp}", str(tmp)) for a in case.args]
    return runner.invoke(app, args)


def check(case: Case, res) -> None:
    out = res.output
    assert res.exit_code == case.code, (case.name, res.exit_code, out[-2000:])
    assert "Traceback" not in out, (case.name, out[-2000:])
    lines = [line for line in out.splitlines() if line.strip()]
    if case.code == 0:
        return
    assert 1 <= len(lines) <= 3, (case.name, lines[:5])
    assert lines[-1].startswith("error: "), (case.name, lines)
    assert case.expected in out, (case.name, case.expected, out)


def test_the_corpus_is_large_and_named():
    assert len(CASES) >= 300
    assert len({c.name for c in CASES}) == len(CASES)


@pytest.mark.parametrize("case", [_param(k, c) for k, c in enumerate(CASES)])
def test_malformed_input_gets_one_clear_line(case, tmp_path, monkeypatch):
    if case.setup == "fifo" or "/dev/null" in case.args:
        pytest.skip("in a real process below (a FIFO must never be opened in this one)")
    monkeypatch.chdir(tmp_path)
    check(case, run_case(case, tmp_path))
    assert not (tmp_path / "results").exists()  # nothing written on a refusal


REAL_PROCESS = [c for c in issue_examples() if c.setup == "fifo" or "/dev/null" in c.args] + [
    c for c in issue_examples() if c.name in ("issue: --seed 2**63", "issue: nested arrays")
]


@pytest.mark.parametrize(
    "case",
    [
        pytest.param(c, id=c.name, marks=() if c.setup == "fifo" else pytest.mark.slow)
        for c in REAL_PROCESS
    ],
)
def test_real_process(case, tmp_path):
    """The same through ``python -m uavintercept``: the exit status a shell sees, stderr only."""
    f = tmp_path / "case.toml"
    if case.text is not None:
        f.write_bytes(case.text.encode() if isinstance(case.text, str) else case.text)
    _setup(case.setup, tmp_path)
    args = [a.replace("{f}", str(f)).replace("{tmp}", str(tmp_path)) for a in case.args]
    proc = subprocess.run(
        [sys.executable, "-m", "uavintercept", *args],
        capture_output=True,
        text=True,
        cwd=tmp_path,
        timeout=120,
    )
    assert proc.returncode == case.code, proc.stderr
    assert proc.stderr.count("\n") == 1 and proc.stderr.startswith("error: ")
    assert case.expected in proc.stderr and "Traceback" not in proc.stderr
    assert proc.stdout == ""


@pytest.mark.slow
def test_non_utf8_argument_in_a_real_process(tmp_path):
    """An undecodable byte on the command line (as a shell passes it) is shown escaped."""
    proc = subprocess.run(
        [sys.executable.encode(), b"-m", b"uavintercept", b"run", b"--attacker", b"\xff"],
        capture_output=True,
        cwd=tmp_path,
        timeout=120,
    )
    err = proc.stderr.decode()
    assert proc.returncode == 2 and err.count("\n") == 1, err
    assert "error: --attacker: not UTF-8 text (got '\\udcff')" in err


VALID = (
    Path(__file__).parent.parent / "src/uavintercept/config/presets/seed-fig8.toml"
).read_text()
JUNK = st.sampled_from(
    ['"x"', "true", "-1", "0", "1e300", "nan", "inf", "[]", "{}", "[[1]]", "9" * 30, "1979-05-27"]
)


@settings(
    max_examples=15, deadline=None, suppress_health_check=[HealthCheck.function_scoped_fixture]
)
@given(data=st.data())
def test_mutated_scenarios_never_crash(data, tmp_path):
    """A preset with one value replaced by junk, or its text cut or spliced with random
    characters: ``scenario validate`` says ok or gives one error line, never a traceback."""
    lines = VALID.splitlines()
    how = data.draw(st.sampled_from(["value", "cut", "splice"]))
    if how == "value":
        k = data.draw(st.sampled_from([i for i, line in enumerate(lines) if " = " in line]))
        lines[k] = lines[k].split(" = ")[0] + " = " + data.draw(JUNK)
        text = "\n".join(lines)
    elif how == "cut":
        text = VALID[: data.draw(st.integers(0, len(VALID)))]
    else:
        at = data.draw(st.integers(0, len(VALID)))
        text = VALID[:at] + data.draw(st.text(max_size=20)) + VALID[at:]
    f = tmp_path / "m.toml"
    f.write_bytes(text.encode("utf-8", "surrogatepass"))
    res = runner.invoke(app, ["scenario", "validate", str(f)])
    assert res.exit_code in (0, 2), res.output
    assert "Traceback" not in res.output
    if res.exit_code == 2:
        lines = [line for line in res.output.splitlines() if line.strip()]
        assert len(lines) == 1 and lines[0].startswith(f"error: {f}"), lines
