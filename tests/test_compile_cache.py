"""Compiled code: never older than the package's sources (compile.cache.check_sources), kept
where Numba keeps it, listed and cleared by ``uavintercept cache``."""

from __future__ import annotations

import os
import shutil
import subprocess
import sys
from pathlib import Path

import pytest
from typer.testing import CliRunner

from uavintercept.cli import app
from uavintercept.compile import cache

SRC = Path(__file__).parents[1] / "src"


def run_turn(src: Path, tmp: Path) -> str:
    """``turn_toward`` (rules/motion.py, which imports ``wrap_angle`` from rules/primitives.py)
    in a fresh interpreter on the package at ``src``, cached beside its sources."""
    code = (
        "from uavintercept.rules.motion import turn_toward\n"
        "print(turn_toward(0.0, 3.0, 10.0), turn_toward.stats.cache_hits)"
    )
    env = {**os.environ, "PYTHONPATH": str(src), "UAVINTERCEPT_CACHE_DIR": str(tmp)}
    env.pop("NUMBA_CACHE_DIR", None)
    out = subprocess.run([sys.executable, "-c", code], env=env, capture_output=True, text=True)
    assert out.returncode == 0, out.stderr
    return out.stdout.strip()


@pytest.mark.slow
def test_an_edit_of_an_imported_module_never_runs_stale_code(tmp_path):
    """Numba keys its cache by each function's own file: editing ``wrap_angle`` in
    primitives.py would leave motion.py's cached ``turn_toward`` stale. Here the edit is
    seen (the stamp of the sources changed, so the package's cached code was removed)."""
    src = tmp_path / "src"
    shutil.copytree(SRC / "uavintercept", src / "uavintercept",
                    ignore=shutil.ignore_patterns("__pycache__"))  # fmt: skip
    first = run_turn(src, tmp_path / "cache")
    assert run_turn(src, tmp_path / "cache").split()[0] == first.split()[0]
    assert "Counter({" in run_turn(src, tmp_path / "cache")  # a cache hit in the third process
    primitives = src / "uavintercept" / "rules" / "primitives.py"
    text = primitives.read_text()
    assert "def wrap_angle(" in text
    patched = "def wrap_angle(a: float) -> float:\n    return 0.25\n"
    primitives.write_text(text.replace("def wrap_angle(a: float) -> float:\n", patched, 1))
    assert run_turn(src, tmp_path / "cache").split()[0] == "0.25"


def test_a_cache_directory_of_other_sources_is_cleared(tmp_path, monkeypatch):
    """A directory whose stamp is another sources' loses its Numba files (and only those),
    once; one stamped with the running sources keeps them."""
    monkeypatch.setenv("UAVINTERCEPT_CACHE_DIR", str(tmp_path / "cache"))
    old, new = tmp_path / "old", tmp_path / "new"
    for d in (old, new):
        d.mkdir()
        (d / "m.f-1.py311.nbi").write_bytes(b"index")
        (d / "m.f-1.py311.1.nbc").write_bytes(b"data")
        (d / "m.cpython-311.pyc").write_bytes(b"bytecode")
    (old / cache.STAMP).write_text("another\n")
    (new / cache.STAMP).write_text(cache.package_stamp() + "\n")
    cache.check_sources(old)
    cache.check_sources(new)
    assert sorted(p.name for p in old.iterdir() if not p.name.startswith(".")) == [
        "m.cpython-311.pyc",
        cache.STAMP,
    ]
    assert (old / cache.STAMP).read_text().strip() == cache.package_stamp()
    assert len(list(new.glob("m.*"))) == 3
    (old / "m.f-1.py311.nbi").write_bytes(b"index")
    cache.check_sources(old)  # once per process: it is not cleared again
    assert (old / "m.f-1.py311.nbi").exists()
    assert old in cache.places() and new not in cache.places()


def test_a_users_functions_are_numbas_alone():
    """A function outside the package is not checked against the package's sources (its
    directory's other cached functions are not the package's to remove)."""
    import numba

    from uavintercept.compile.jit import is_the_packages, registered
    from uavintercept.rules.primitives import wrap_angle

    user = numba.njit(lambda x: x)
    assert registered(user) is user and not is_the_packages(user)
    assert is_the_packages(wrap_angle)


def test_cache_commands(tmp_path, monkeypatch):
    monkeypatch.setenv("UAVINTERCEPT_CACHE_DIR", str(tmp_path / "cache"))
    place = tmp_path / "numba"
    place.mkdir()
    (place / "f-1.py311.nbi").write_bytes(b"1234")
    (place / "keep.pyc").write_bytes(b"1")
    cache.installation_dir().mkdir(parents=True)
    (cache.installation_dir() / cache.PLACES).write_text(f"{place}\n")
    (cache.drivers_dir()).mkdir()
    (cache.drivers_dir() / "d.py").write_text("x = 1\n")
    runner = CliRunner()
    res = runner.invoke(app, ["cache", "info"])
    assert res.exit_code == 0 and str(tmp_path / "cache") in res.output, res.output
    assert f"{place} (1 files" in res.output
    res = runner.invoke(app, ["cache", "clear"])
    assert res.exit_code == 0 and "removed 3 files" in res.output, res.output
    assert not cache.compiled_root().exists()
    assert sorted(p.name for p in place.iterdir()) == ["keep.pyc"]
