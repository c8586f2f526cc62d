"""Issue 27's last "Done when": a plug-in installed in a fresh virtual environment and a
freshly trained policy are ranked beside a built-in by one command (slow).

As a new user would, under ``tmp_path``: ``python -m venv`` (no system site-packages), pip
installs the package with the extras the two commands need (``sweep`` for the leaderboard,
``rl`` for ``examples/train_cem.py``) and ``examples/plugin`` with the pins of
``constraints.txt``, ``train_cem.py --save`` trains a policy, and one ``uavintercept
leaderboard`` ranks ``voronoi-defense``, the plug-in's ``lead-pursuit`` and the policy.

Not offline-safe: pip runs with this environment's own configuration (``pip config list``:
PyPI, plus the local indexes under /opt and ``--find-links /opt/wheels`` here), and several
pins (numba, pandas, pyarrow, pydantic, dask, ...) are on none of the local indexes, so they
come from PyPI at every run (pip keeps no HTTP cache here); without a reachable index the
install fails, and the test with it. Nothing else is reused: the sources are copied first
(pip's in-tree build leaves nothing in the checkout), the subprocesses get no PYTHONPATH,
and uavintercept's and Numba's caches start empty (``UAVINTERCEPT_CACHE_DIR`` under
``tmp_path``, ``NUMBA_CACHE_DIR`` unset: the venv's own ``__pycache__``), so everything
compiles from scratch. Sizes are the smallest that play every entry: one generation of two
candidates for one step, one evaluation episode, one task (``literal``, the policy's 4v1
layout), one episode per entry.
"""

from __future__ import annotations

import hashlib
import json
import os
import shutil
import subprocess
import sys
import time
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]
ENTRIES = ["voronoi-defense", "lead-pursuit"]  # a built-in and the plug-in's defence
NOT_COPIED = shutil.ignore_patterns("__pycache__", "*.egg-info", "build", "*.nbi", "*.nbc")


def copy_sources(to: Path) -> Path:
    """What pip needs of the checkout (pyproject.toml, README.md, src/, examples/plugin)."""
    for name in ("pyproject.toml", "README.md"):
        shutil.copy2(ROOT / name, to / name)
    shutil.copytree(ROOT / "src", to / "src", ignore=NOT_COPIED)
    shutil.copytree(ROOT / "examples" / "plugin", to / "plugin", ignore=NOT_COPIED)
    return to


def clean_env(tmp: Path, venv: Path) -> dict[str, str]:
    """This environment's, with the venv first on PATH and nothing that reaches the
    checkout or a warm cache."""
    env = {
        k: v
        for k, v in os.environ.items()
        if k not in ("PYTHONPATH", "PYTHONHOME", "VIRTUAL_ENV")
        and not k.startswith(("NUMBA_", "UAVINTERCEPT_"))
    }
    env["PATH"] = f"{venv / 'bin'}{os.pathsep}{env.get('PATH', '')}"
    env["UAVINTERCEPT_CACHE_DIR"] = str(tmp / "cache")
    return env


def step(words: list, env: dict, cwd: Path, timeout: int) -> tuple[str, float]:
    """Run one command; its output and wall time (a failure shows its output's end)."""
    t0 = time.perf_counter()
    done = subprocess.run([str(w) for w in words], cwd=cwd, env=env, capture_output=True,
                          text=True, timeout=timeout)  # fmt: skip
    out = done.stdout + done.stderr
    assert done.returncode == 0, f"{' '.join(map(str, words[:3]))} ...: {out[-3000:]}"
    return out, time.perf_counter() - t0


@pytest.mark.slow
def test_a_plugin_in_a_fresh_venv_and_a_new_policy_are_ranked_by_one_command(tmp_path):
    (tmp_path / "checkout-copy").mkdir()
    src = copy_sources(tmp_path / "checkout-copy")
    venv = tmp_path / "venv"
    env = clean_env(tmp_path, venv)
    walls = {}
    _, walls["venv"] = step([sys.executable, "-m", "venv", venv], env, tmp_path, 300)
    cfg = (venv / "pyvenv.cfg").read_text()
    assert "include-system-site-packages = false" in cfg
    pip = [venv / "bin" / "python", "-m", "pip", "install", "-q", "-c", ROOT / "constraints.txt"]
    _, walls["install"] = step([*pip, f"{src}[sweep,rl]", src / "plugin"], env, tmp_path, 1200)
    python = venv / "bin" / "python"
    code = "import uavintercept, uavintercept_weave as w; print(uavintercept.__file__, w.__file__)"
    where, _ = step([python, "-c", code], env, tmp_path, 120)
    assert all(line.startswith(str(venv)) for line in where.split()), where

    policy = tmp_path / "p.npz"
    smallest = "--generations 1 --population 2 --episodes 1 --max-steps 1 --eval-episodes 1"
    train = [python, ROOT / "examples" / "train_cem.py", *smallest.split(), "--save", policy]
    _, walls["train"] = step(train, env, tmp_path, 900)
    learned = f"learned:{policy}"
    entries = [*ENTRIES, learned]
    board = tmp_path / "lb"
    command = [venv / "bin" / "uavintercept", "leaderboard", "--defenders", ",".join(entries)]
    command += ["--tasks", "literal", "--episodes", "1", "--workers", "2", "--out", board]
    printed, walls["leaderboard"] = step(command, env, tmp_path, 900)
    print("fresh venv, wall s:", {k: round(v, 1) for k, v in walls.items()})

    data = json.loads((board / "leaderboard.json").read_text())
    ranked = data["ranking"]
    assert sorted(r["entry"] for r in ranked) == sorted(entries)
    assert [r["rank"] for r in ranked] == [1, 2, 3] and data["skipped"] == []
    scores = {r["entry"]: r for r in data["results"]}
    assert sorted(scores) == sorted(entries)
    for r in ranked:
        row = scores[r["entry"]]
        assert r["tasks_played"] == 1 and row["task"] == "literal" and row["episodes"] == 1
        assert 0.0 <= r["mean_score_lo"] <= r["mean_score"] == row["score"] <= 1.0
        assert r["mean_score"] <= r["mean_score_hi"] <= 1.0
        if r["entry"] in ENTRIES:  # (the policy's long path: the console may wrap its line)
            assert f"{r['rank']:>3} {r['entry']:<28} {100 * r['mean_score']:5.1f}" in printed
    assert [r["mean_score"] for r in ranked] == sorted((r["mean_score"] for r in ranked),
                                                        reverse=True)  # fmt: skip
    origin = {e["entry"]: e for e in data["entries"]}
    assert origin["lead-pursuit"]["origin"] == "plug-in uavintercept-weave 0.1.0"
    assert origin["lead-pursuit"]["factory"] == "uavintercept_weave.lead:LeadPursuit"
    assert origin["voronoi-defense"]["origin"] == "built-in"
    assert origin[learned]["origin"] == "policy file"
    assert origin[learned]["policy_sha256"] == hashlib.sha256(policy.read_bytes()).hexdigest()
    page = (board / "leaderboard.md").read_text()
    assert all(f"`{e}`" in page for e in entries)
