"""The error boundary's other paths (the environment, a bug, Ctrl-C) and output safety:
sanitised names, files signed by the command that wrote them, ``--force``."""

from __future__ import annotations

import errno
import json
from pathlib import Path

import pytest
from typer.testing import CliRunner

from uavintercept import load_scenario
from uavintercept.cli import app
from uavintercept.cli import load as cli_load
from uavintercept.records import output, signed
from uavintercept.records.output import OutputError, default_out, safe_name
from uavintercept.records.signed import carries_signature, check_replaceable, signature

runner = CliRunner()


def _raising(exc: BaseException):
    def load(*args, **kwargs):
        raise exc

    return load


@pytest.mark.parametrize(
    "exc,code,words",
    [
        (OSError(errno.ENOSPC, "No space left on device", "results/x"), 1, "results/x: No space"),
        (PermissionError(errno.EACCES, "Permission denied", "/srv/r"), 1, "/srv/r: Permission"),
        (MemoryError(), 1, "out of memory"),
        (KeyboardInterrupt(), 130, "interrupted"),
    ],
)
def test_environment_problems_are_one_line(monkeypatch, exc, code, words):
    monkeypatch.setattr(cli_load, "load_with_strategies", _raising(exc))
    res = runner.invoke(app, ["run"])
    lines = res.output.strip().splitlines()
    if lines[0].startswith("first run of this installation: "):  # (an empty cache: at once)
        lines = lines[1:]
    assert res.exit_code == code and len(lines) == 1 and words in lines[0], res.output


@pytest.mark.parametrize("exc", [ZeroDivisionError("boom"), RecursionError("deep")])
def test_a_bug_says_so_and_shows_its_traceback(monkeypatch, exc):
    monkeypatch.setattr(cli_load, "load_with_strategies", _raising(exc))
    res = runner.invoke(app, ["run"])
    first, *rest = res.output.splitlines()
    assert res.exit_code == 3
    assert first.startswith("error: internal error in uavintercept") and "a bug" in first
    assert f"{type(exc).__name__}: {exc}" in first and "report it" in first
    assert rest[0] == "Traceback (most recent call last):" and len(rest) < 200


def test_click_usage_errors_are_one_line():
    for args in (["run", "--seed", "x"], ["rn"], ["run", "--nope"], ["experiment"]):
        res = runner.invoke(app, args)
        lines = res.output.strip().splitlines()
        assert res.exit_code == 2 and len(lines) == 1 and lines[0].startswith("error: "), lines


@pytest.mark.parametrize(
    "name,safe",
    [
        ("../../escaped", "escaped"),
        ("/etc/passwd", "etc-passwd"),
        ("a b/c", "a-b-c"),
        (".hidden", "hidden"),
        ("..", "scenario"),
        ("", "scenario"),
        ("x" * 300, "x" * 100),
        ("café-1.2_x", "café-1.2_x"),
    ],
)
def test_safe_names(name, safe):
    assert safe_name(name) == safe
    assert default_out(name).parent.name == "results"


def test_a_scenario_named_to_escape_writes_inside_results(tmp_path, monkeypatch):
    work = tmp_path / "a" / "b"
    work.mkdir(parents=True)
    monkeypatch.chdir(work)
    sc = load_scenario("seed-montecarlo").replace(name="../../escaped", t_max_s=60.0)
    (work / "s.toml").write_text(sc.to_toml())
    res = runner.invoke(app, ["run", "s.toml"])
    assert res.exit_code == 0, res.output
    assert (work / "results" / "escaped" / "episodes.parquet").is_file()
    assert sorted(p.name for p in tmp_path.rglob("*escaped*")) == ["escaped"]


def test_signed_files_may_be_replaced_others_need_force(tmp_path):
    mine, theirs = tmp_path / "report.md", tmp_path / "notes.md"
    mine.write_text(f"<!-- {signature('reproduce')} -->\n# report\n")
    theirs.write_text("# my notes\n")
    check_replaceable(mine, "reproduce")
    with pytest.raises(OutputError, match="not written by uavintercept reproduce.*--force"):
        check_replaceable(theirs, "reproduce")
    with pytest.raises(OutputError, match="not written by uavintercept animate"):
        check_replaceable(mine, "animate")  # another command's file
    check_replaceable(theirs, "reproduce", force=True)
    big = tmp_path / "big.bin"  # the signature near the end of a large file is found
    big.write_bytes(b"\0" * (3 << 20) + signature("animate").encode())
    assert carries_signature(big, "animate") and not carries_signature(big, "reproduce")


def test_replacing_leaves_nothing_on_failure(tmp_path):
    target = tmp_path / "sub" / "a.gif"
    with pytest.raises(RuntimeError), signed.replacing(target, "animate") as tmp:
        tmp.write_bytes(b"half")
        raise RuntimeError
    assert not (tmp_path / "sub").exists()


def short_run(tmp_path: Path) -> Path:
    """The directory ``tmp_path/r`` of a 60 s ``seed-montecarlo`` run (``uavintercept run``)."""
    run_dir = tmp_path / "r"
    sc = load_scenario("seed-montecarlo").replace(t_max_s=60.0)
    (tmp_path / "s.toml").write_text(sc.to_toml())
    assert (
        runner.invoke(app, ["run", str(tmp_path / "s.toml"), "--out", str(run_dir)]).exit_code == 0
    )
    return run_dir


def test_animate_replaces_its_own_gif_and_refuses_others_unless_forced(tmp_path):
    run_dir = short_run(tmp_path)
    gif = tmp_path / "a.gif"
    args = ["animate", str(run_dir), "--out", str(gif), "--dpi", "20", "--step-stride", "20"]
    assert runner.invoke(app, args).exit_code == 0 and carries_signature(gif, "animate")
    assert runner.invoke(app, args).exit_code == 0  # its own: replaced
    gif.write_bytes(b"GIF89a not ours")
    res = runner.invoke(app, args)
    assert res.exit_code == 2 and "--force" in res.output and gif.read_bytes().endswith(b"ours")
    assert runner.invoke(app, [*args, "--force"]).exit_code == 0
    assert carries_signature(gif, "animate")


def test_markers_are_json_of_their_kind(tmp_path):
    d = tmp_path / "d"
    d.mkdir()
    output.mark_directory(d, "run")
    assert json.loads((d / ".uavintercept-run").read_text())["kind"] == "run"
    assert output.directory_kind(d) == "run"
    assert [p.name for p in d.iterdir()] == [".uavintercept-run"]


def test_a_directory_killed_while_marking_is_still_empty(tmp_path):
    """SIGKILL between the marker's temporary file and its rename (found by test_kill): the
    rerun takes the directory as new; a foreign file beside the temporary is still refused."""
    d = tmp_path / "d"
    d.mkdir()
    (d / ".experiment-marker.4242.tmp").write_text("{")
    output.check_output_dir(d, "experiment", {"manifest.json"})
    (d / "notes.txt").write_text("mine")
    with pytest.raises(output.OutputError, match="not written by uavintercept"):
        output.check_output_dir(d, "experiment", {"manifest.json"})


def test_replay_pages_are_signed_and_others_need_force(tmp_path):
    run_dir = short_run(tmp_path)
    page = tmp_path / "p.html"
    args = ["replay", str(run_dir), "--out", str(page)]
    assert runner.invoke(app, args).exit_code == 0
    text = page.read_text()
    assert text.startswith("<!DOCTYPE html>\n<!-- written by uavintercept replay -->\n")
    assert runner.invoke(app, args).exit_code == 0  # its own: replaced
    page.write_text("<p>my page</p>")
    res = runner.invoke(app, args)
    assert res.exit_code == 2 and "not written by uavintercept replay" in res.output
    assert page.read_text() == "<p>my page</p>"
    assert runner.invoke(app, [*args, "--force"]).exit_code == 0
