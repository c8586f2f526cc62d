"""Compiled code: keyed by the sources it came from (no edit runs stale code), kept where the
cache directory says, and Numba's threading layer is TBB."""

from __future__ import annotations

import os
import platform
import shutil
import subprocess
import sys
from pathlib import Path

import numba
import numpy as np
import pytest
from typer.testing import CliRunner

from uavintercept import jit
from uavintercept.cli import app

SRC = Path(__file__).parents[1] / "src"


def test_every_kernel_file_shares_the_stamp_of_all_kernel_sources():
    a = jit.source_stamp(str(jit.PACKAGE_DIR / "rules" / "motion.py"))
    b = jit.source_stamp(str(jit.PACKAGE_DIR / "rules" / "geom.py"))
    assert a == b == jit.package_stamp()


def run_turn(src: Path, cache: Path) -> str:
    """``turn_toward`` (rules/motion.py, which imports ``wrap_angle`` from rules/geom.py)
    in a fresh interpreter on the package at ``src``."""
    code = (
        "from uavintercept.rules.motion import turn_toward\n"
        "print(turn_toward(0.0, 3.0, 10.0), turn_toward.stats.cache_hits)"
    )
    env = {**os.environ, "PYTHONPATH": str(src), "UAVINTERCEPT_CACHE_DIR": str(cache)}
    env.pop("NUMBA_CACHE_DIR", None)
    out = subprocess.run([sys.executable, "-c", code], env=env, capture_output=True, text=True)
    assert out.returncode == 0, out.stderr
    return out.stdout.strip()


@pytest.mark.slow
def test_an_edit_of_an_imported_module_never_runs_stale_code(tmp_path):
    """Numba keys its cache by each function's own file: editing ``wrap_angle`` in geom.py
    would leave motion.py's cached ``turn_toward`` stale. Here the edit is seen."""
    src = tmp_path / "src"
    shutil.copytree(SRC / "uavintercept", src / "uavintercept",
                    ignore=shutil.ignore_patterns("__pycache__"))  # fmt: skip
    cache = tmp_path / "cache"
    first = run_turn(src, cache)
    assert run_turn(src, cache).split()[0] == first.split()[0]  # cached, the same answer
    assert "Counter({" in run_turn(src, cache)  # a cache hit in the third process
    geom = src / "uavintercept" / "rules" / "geom.py"
    text = geom.read_text()
    assert "def wrap_angle(" in text
    patched = "def wrap_angle(a: float) -> float:\n    return 0.25\n"
    geom.write_text(text.replace("def wrap_angle(a: float) -> float:\n", patched, 1))
    assert run_turn(src, cache).split()[0] == "0.25"


def test_cache_commands(tmp_path, monkeypatch):
    monkeypatch.setenv("UAVINTERCEPT_CACHE_DIR", str(tmp_path))
    (tmp_path / "compiled" / "x").mkdir(parents=True)
    (tmp_path / "compiled" / "x" / "f.nbc").write_bytes(b"1234")
    runner = CliRunner()
    res = runner.invoke(app, ["cache", "info"])
    assert res.exit_code == 0 and str(tmp_path) in res.output and "1 files" in res.output
    res = runner.invoke(app, ["cache", "clear"])
    assert res.exit_code == 0 and "removed 1 files" in res.output
    assert not (tmp_path / "compiled").exists()


@numba.njit(parallel=True)
def _parallel_sum(x):
    s = 0.0
    for i in numba.prange(x.shape[0]):
        s += x[i]
    return s


@pytest.mark.skipif(platform.machine() != "x86_64", reason="the tbb wheel is for x86-64")
def test_llvm_settings_follow_the_environment():
    """Loop vectorizer off and optimisation level 1 unless the user's environment sets them."""
    code = (
        "import numba, uavintercept.jit; print(int(numba.config.OPT), numba.config.LOOP_VECTORIZE)"
    )
    env = {k: v for k, v in os.environ.items() if k not in ("NUMBA_OPT", "NUMBA_LOOP_VECTORIZE")}
    run = [sys.executable, "-c", code]
    assert subprocess.run(run, env=env, capture_output=True, text=True).stdout.split() == ["1", "0"]
    env |= {"NUMBA_OPT": "3", "NUMBA_LOOP_VECTORIZE": "1"}
    assert subprocess.run(run, env=env, capture_output=True, text=True).stdout.split() == ["3", "1"]


def test_numba_threading_layer_is_tbb():
    assert _parallel_sum(np.ones(1000)) == 1000.0
    assert numba.threading_layer() == "tbb"


@pytest.mark.slow
@pytest.mark.skipif(platform.machine() != "x86_64", reason="the tbb wheel is for x86-64")
def test_tbb_loads_in_a_plain_virtual_environment(tmp_path):
    """In a venv the tbb wheel puts libtbb in <venv>/lib, where Numba does not look; importing
    uavintercept loads it from there."""
    venv = tmp_path / "venv"
    subprocess.run([sys.executable, "-m", "venv", "--system-site-packages", str(venv)],
                   check=True)  # fmt: skip
    py = venv / "bin" / "python"
    pip = [str(py), "-m", "pip", "install", "--quiet", "--disable-pip-version-check"]
    subprocess.run([*pip, "--no-deps", "--force-reinstall", "--ignore-installed", "tbb"],
                   check=True)  # fmt: skip
    assert (venv / "lib" / "libtbb.so.12").exists()
    code = (
        "import uavintercept.jit, numba, numpy as np\n"
        "@numba.njit(parallel=True)\n"
        "def f(x):\n    s = 0.0\n    for i in numba.prange(x.shape[0]):\n        s += x[i]\n"
        "    return s\n"
        "f(np.ones(10)); print(numba.threading_layer())"
    )
    env = {**os.environ, "PYTHONPATH": str(SRC)}
    out = subprocess.run([str(py), "-c", code], env=env, capture_output=True, text=True)
    assert out.returncode == 0, out.stderr
    assert out.stdout.split()[-1] == "tbb"


def test_quick_flags_answer_as_numbas():
    """``compile_settings.quick_flags``: Numba's compilation flags compare and hash as Numba's
    own methods say, for flags set, unset, set to their defaults and set to other values."""
    from numba.core.compiler import Flags
    from numba.core.targetconfig import TargetConfig

    eq, hash_ = TargetConfig.__eq__, TargetConfig.__hash__
    assert eq is not getattr(eq, "numba", eq), "the quick comparison is not installed"
    settings = [
        {},
        {"nrt": True},
        {"nrt": False},
        {"forceinline": True},
        {"nrt": True, "error_model": "numpy"},
        {"error_model": "python"},
        {"boundscheck": True},
    ]
    configs = []
    for values in settings:
        flags = Flags()
        for name, value in values.items():
            setattr(flags, name, value)
        configs.append(flags)
    for a in configs:
        for b in configs:
            assert eq(a, b) == eq.numba(a, b), (a, b)
        assert hash_(a) == hash_.numba(a)
    assert eq(configs[0], configs[2])  # nrt=False is the default: equal to unset
    assert not eq(configs[0], configs[1])


def test_functions_imported_first_are_cached_under_the_source_stamp():
    """A module of ``rules`` or ``game`` imported before anything else still has its
    functions cached by the package's locator (keyed by the hash of every kernel source), not
    by Numba's own (keyed by the file's time, in ``__pycache__`` beside it)."""
    code = (
        "from uavintercept.rules.voronoi.polygon import area_centroid\n"
        "from uavintercept.game.atomic import claim_front\n"
        "print(*(type(f._cache._impl.locator).__name__ for f in (area_centroid, claim_front)))"
    )
    run = [sys.executable, "-c", code]
    out = subprocess.run(run, capture_output=True, text=True, check=True).stdout.split()
    assert out == ["SourceTreeLocator", "SourceTreeLocator"]
