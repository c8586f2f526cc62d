"""The command line: the default run, a file, and every bad-input case (exit 2, one line)."""

from __future__ import annotations

import json
import subprocess
import sys

import pandas as pd
import pytest
from typer.testing import CliRunner

from uavintercept.cli import app

runner = CliRunner()
FILES = {"episodes.parquet", "summary.json", "trajectories", "snapshot.png"}


def test_run_without_arguments(tmp_path, monkeypatch):
    monkeypatch.chdir(tmp_path)
    res = runner.invoke(app, ["run"])
    assert res.exit_code == 0, res.output
    out = tmp_path / "results" / "seed-fig8"
    assert {p.name for p in out.iterdir()} >= FILES
    assert "seed-fig8" in res.output and "captured" in res.output
    ep = pd.read_parquet(out / "episodes.parquet")
    for col in (
        "episode",
        "seed",
        "outcome",
        "end_time_s",
        "first_detection_by_defenders_s",
        "first_detection_by_attacker_s",
        "engagement_time_s",
        "capturing_defender",
    ):
        assert col in ep.columns
    summary = json.loads((out / "summary.json").read_text())
    assert summary["scenario"]["name"] == "seed-fig8" and summary["version"]
    # rerunning into our own directory is allowed
    assert runner.invoke(app, ["run"]).exit_code == 0


def test_run_with_file_and_options(tmp_path):
    scen = tmp_path / "mine.toml"
    res = runner.invoke(app, ["scenario", "show", "seed-montecarlo"])
    scen.write_text(res.stdout.replace('name = "seed-montecarlo"', 'name = "mine"'))
    out = tmp_path / "o"
    res = runner.invoke(
        app,
        [
            "run",
            str(scen),
            "--episodes",
            "5",
            "--seed",
            "4",
            "--out",
            str(out),
            "--attacker",
            "direct",
            "--defenders",
            "pure-pursuit",
        ],
    )
    assert res.exit_code == 0, res.output
    ep = pd.read_parquet(out / "episodes.parquet")
    assert len(ep) == 5 and (ep["seed"] == 4).all()


def bad_cases(tmp_path):
    foreign = tmp_path / "foreign"
    foreign.mkdir()
    (foreign / "notes.txt").write_text("mine")
    malformed = tmp_path / "bad.toml"
    malformed.write_text("name = [")
    unknown_key = tmp_path / "key.toml"
    unknown_key.write_text("colour = 1")
    negative_seed = tmp_path / "seed.toml"
    negative_seed.write_text("seed = -3")
    return [
        (["run", str(malformed)], "not valid TOML"),
        (["run", str(unknown_key)], "unknown key 'colour'"),
        (["run", "no-such-preset"], "unknown scenario"),
        (["run", "--attacker", "nope"], "unknown strategy 'nope'"),
        (["run", "--defenders", "direct"], "is a strategy for the attackers"),
        (["run", "--out", str(foreign)], "was not written by uavintercept"),
        (["scenario", "validate", str(malformed)], "not valid TOML"),
        (["scenario", "show", "nope"], "unknown scenario"),
        (["run", "--seed", "-1"], "Invalid value for '--seed'"),
        (["experiment", "seed-fig8", "--seed", "-2"], "Invalid value for '--seed'"),
        (["run", str(negative_seed)], "seed: Input should be greater than or equal to 0"),
    ]


def test_bad_input_exit_2_one_line_nothing_left(tmp_path, monkeypatch):
    monkeypatch.chdir(tmp_path)
    for args, expected in bad_cases(tmp_path):
        res = runner.invoke(app, args)
        assert res.exit_code == 2, (args, res.output)
        assert expected in res.output.replace("\n", " "), (args, res.output)
        assert "Traceback" not in res.output
    assert not (tmp_path / "results").exists()
    assert [p.name for p in (tmp_path / "foreign").iterdir()] == ["notes.txt"]


@pytest.mark.parametrize("field", ["dt_s = -1", "[defenders]\ncount = 2\nstart_km = [[60, 50]]"])
def test_real_process_exit_code(tmp_path, field):
    bad = tmp_path / "bad.toml"
    bad.write_text(field)
    proc = subprocess.run(
        [sys.executable, "-m", "uavintercept", "run", str(bad)],
        capture_output=True,
        text=True,
        cwd=tmp_path,
    )
    assert proc.returncode == 2
    assert "Traceback" not in proc.stderr
    assert proc.stderr.strip().count("\n") == 0 and "error:" in proc.stderr
    assert not (tmp_path / "results").exists()


def fresh_python(code: str) -> list[str]:
    """The words ``code`` prints in a new interpreter (which must exit with status 0)."""
    proc = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True)
    assert proc.returncode == 0, proc.stderr
    return proc.stdout.split()


def test_console_entry_point_runs_with_rare_collections():
    """The ``uavintercept`` script's entry (``__main__.main``): the same command, with the
    garbage collector still on but collecting its youngest generation rarely, and what is
    alive at the end frozen (left out of the collections at exit)."""
    code = (
        "import gc, sys; from uavintercept.__main__ import main, GC_THRESHOLDS\n"
        "sys.argv = ['uavintercept', 'scenario', 'list']\n"
        "try:\n    main()\nexcept SystemExit as e:\n    assert not e.code, e.code\n"
        "print(gc.isenabled(), gc.get_threshold() == GC_THRESHOLDS, gc.get_freeze_count() > 0)"
    )
    words = fresh_python(code)
    assert "seed-fig8" in words and words[-3:] == ["True", "True", "True"]


def test_package_names_load_on_first_use():
    code = (
        "import sys, uavintercept as u\n"
        "light = 'uavintercept.game.simulate' not in sys.modules and 'numba' not in sys.modules\n"
        "names = [getattr(u, n) for n in u.__all__]\n"
        "from uavintercept import simulate, load_scenario\n"
        "listed = set(u.__all__) <= set(dir(u))\n"
        "print(light, simulate is u.simulate, listed)\n"
        "try:\n    u.no_such_name\nexcept AttributeError as e:\n    print('no_such_name' in str(e))"
    )
    assert fresh_python(code) == ["True", "True", "True", "True"]


def test_strategies_and_schema():
    res = runner.invoke(app, ["strategies"])
    assert res.exit_code == 0 and "direct" in res.output and "pure-pursuit" in res.output
    res = runner.invoke(app, ["scenario", "schema"])
    assert json.loads(res.stdout)["title"] == "Scenario"
    res = runner.invoke(app, ["scenario", "validate", "seed-fig8"])
    assert res.exit_code == 0 and "ok" in res.output


def test_strategies_prints_brackets_as_they_are(monkeypatch):
    """The table's cells are text, not markup: where the hj extra is not installed, its
    strategies' 'from' says pip install "uavintercept[hj]" with the [hj] (rich dropped it)."""
    import uavintercept.strategies as strategies
    from uavintercept.strategies.registry import StrategyInfo

    origin = 'needs the hj extra: pip install "uavintercept[hj]"'
    info = StrategyInfo("hj-x", "defenders", "a [bold]summary[/bold]", None, origin)
    monkeypatch.setattr(strategies, "known_strategies", lambda: {"hj-x": info})
    res = runner.invoke(app, ["strategies"])
    assert res.exit_code == 0, res.output
    assert '"uavintercept[hj]"' in res.output and "[bold]summary[/bold]" in res.output


def test_animate_command(tmp_path):
    out = tmp_path / "r"
    assert runner.invoke(app, ["run", "--out", str(out)]).exit_code == 0
    res = runner.invoke(
        app,
        [
            "animate",
            str(out),
            "--out",
            str(tmp_path / "a.gif"),
            "--step-stride",
            "60",
            "--dpi",
            "40",
        ],
    )
    assert res.exit_code == 0, res.output
    assert (tmp_path / "a.gif").stat().st_size > 1000
    res = runner.invoke(app, ["animate", str(out), "--out", str(tmp_path / "a.avi")])
    assert res.exit_code == 2 and "unknown format" in res.output
