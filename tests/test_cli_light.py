"""``--help`` stays light: no heavy library is imported to answer it (issue 13, item 2).

Help must answer in well under half a second (``benchmarks/first_contact.py`` times it); these
tests keep out what would make it slow: NumPy, Numba, pandas, pydantic, matplotlib, pyarrow,
rich (typer's rich help imports Markdown and syntax highlighting) and the simulator itself.
"""

from __future__ import annotations

import json
import subprocess
import sys

import typer

from uavintercept.cli import app

HEAVY = (
    "numpy",
    "numba",
    "pandas",
    "pyarrow",
    "pydantic",
    "matplotlib",
    "rich",
    "scipy",
    "uavintercept.game",
    "uavintercept.config.scenario",
)


def command_paths() -> list[list[str]]:
    """Every command path: [], ["run"], ..., ["scenario", "show"], ..."""
    paths: list[list[str]] = []

    def walk(command, prefix: list[str]) -> None:
        paths.append(prefix)
        for name, sub in getattr(command, "commands", {}).items():
            walk(sub, [*prefix, name])

    walk(typer.main.get_command(app), [])
    return paths


PROBE = """
import json, sys
from uavintercept.__main__ import main
paths, heavy = json.loads(sys.argv[1]), json.loads(sys.argv[2])
for path in paths:
    sys.argv = ["uavintercept", *path, "--help"]
    try:
        main()
    except SystemExit as e:
        assert not e.code, (path, e.code)
loaded = sorted(m for m in sys.modules if any(m == h or m.startswith(h + ".") for h in heavy))
print(json.dumps(loaded))
"""


def test_every_help_imports_no_heavy_library():
    paths = command_paths()
    assert ["run"] in paths and ["scenario", "show"] in paths and len(paths) >= 10
    proc = subprocess.run(
        [sys.executable, "-c", PROBE, json.dumps(paths), json.dumps(HEAVY)],
        capture_output=True,
        text=True,
    )
    assert proc.returncode == 0, proc.stderr
    *helps, loaded = proc.stdout.strip().splitlines()
    assert json.loads(loaded) == []
    assert "Usage: uavintercept scenario show" in proc.stdout


def test_no_arguments_prints_the_help():
    proc = subprocess.run(
        [sys.executable, "-m", "uavintercept"], capture_output=True, text=True, check=False
    )
    assert "Usage: uavintercept" in proc.stdout + proc.stderr
    assert "run" in proc.stdout + proc.stderr and "Traceback" not in proc.stderr


def test_a_compile_notice_is_one_line_at_once_in_a_log(capsys):
    """Not on a terminal (a pipe, a CI log) the spinner cannot show: the notice is printed as
    one line when the progress starts, before any compiling."""
    from uavintercept.cli.display import LazyProgress

    notice = "compiling the simulator for a against b: once " + "x" * 100
    progress = LazyProgress("run", notice=notice)
    assert capsys.readouterr().err == notice + "\n"
    progress.start -= 10  # past the bar's delay: still no bar (it would leave blank lines)
    progress(1, 2)
    progress.close()
    assert progress.bar is None and capsys.readouterr().err == ""
    assert LazyProgress("run").status is None
