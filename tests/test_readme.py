"""The README's and the docs' snippets run as shown (issue 13, item 8).

Every ``python`` block of README.md and docs/*.md (less docs/SPEC.md, whose blocks are the
specification's pseudo-code) runs as written, on a smaller run (``episodes=100`` becomes 4); a
``# -> TEXT`` comment after a ``print`` is output the block must print. A ``py`` block reads
what a long command shown above it writes (a sweep's tables, say): it must compile, and is not
run. Every ``uavintercept`` command line of a ``bash`` block names a command that exists and
only options it has.
"""

from __future__ import annotations

import contextlib
import io
import re
import shlex
from pathlib import Path

import pytest
import typer
from typer.testing import CliRunner

from uavintercept.cli import app

ROOT = Path(__file__).resolve().parents[1]
PAGES = [
    ROOT / "README.md",
    *sorted(p for p in (ROOT / "docs").glob("*.md") if p.name != "SPEC.md"),
]


def blocks(language: str) -> list[tuple[Path, str]]:
    found = []
    for page in PAGES:
        for code in re.findall(rf"```{language}\n(.*?)```", page.read_text(), flags=re.S):
            found.append((page, code))
    return found


PYTHON = blocks("python")


@pytest.mark.parametrize("n", range(len(blocks("py"))))
def test_py_blocks_compile(n):
    page, code = blocks("py")[n]
    compile(code, str(page), "exec")


def test_there_are_snippets():
    assert len(PYTHON) >= 2 and len(blocks("bash")) >= 3


@pytest.mark.parametrize("n", range(len(PYTHON)))
def test_python_blocks_run(n, tmp_path, monkeypatch):
    page, code = PYTHON[n]
    monkeypatch.chdir(tmp_path)
    small = code.replace("episodes=100", "episodes=4")  # the same code, a smaller run
    printed = io.StringIO()
    with contextlib.redirect_stdout(printed):
        exec(compile(small, str(page), "exec"), {})
    for expected in re.findall(r"print\(.*\)\s+# -> (.*)", code):
        assert expected.strip() in printed.getvalue(), (page.name, expected, printed.getvalue())


def commands() -> dict[tuple[str, ...], object]:
    """Every command path of the CLI and its click command."""
    found = {}

    def walk(command, prefix: tuple[str, ...]) -> None:
        found[prefix] = command
        for name, sub in getattr(command, "commands", {}).items():
            walk(sub, (*prefix, name))

    walk(typer.main.get_command(app), ())
    return found


def command_lines() -> list[tuple[str, str]]:
    lines = []
    for page, code in blocks("bash"):
        for line in code.splitlines():
            line = line.split("  #")[0].strip()
            for part in line.split("&&"):
                part = part.strip()
                if part.startswith("uavintercept "):
                    lines.append((page.name, part))
    return lines


def test_every_command_line_shown_exists_with_its_options():
    known = commands()
    runner = CliRunner()
    lines = command_lines()
    assert len(lines) >= 8
    for page, line in lines:
        words = shlex.split(line.replace("[", " ").replace("]", " "))[1:]
        path: tuple[str, ...] = ()
        while words and (*path, words[0]) in known:
            path, words = (*path, words[0]), words[1:]
        assert path, (page, line)
        helptext = runner.invoke(app, [*path, "--help"]).output
        for option in (w for w in words if w.startswith("--")):
            assert option.split("=")[0] in helptext, (page, line, option)
