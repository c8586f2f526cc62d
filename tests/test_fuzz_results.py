"""Damaged result directories (issue 14): an experiment resumed over a damaged, foreign or
altered file, and a run's trajectories or tables damaged under ``animate``, each give one
line naming the file and what to do (exit 2), never a traceback, and never count foreign
rows; ``--force`` computes a damaged chunk again and gives the undamaged tables."""

from __future__ import annotations

import json
import shutil
from pathlib import Path

import numpy as np
import pandas as pd
import pyarrow.parquet as pq
import pytest
from typer.testing import CliRunner

from uavintercept import load_scenario
from uavintercept.cli import app
from uavintercept.run_files import write_run

runner = CliRunner()
PAIRS, CHUNK = 4, 2


def some_quick(names, quick: set[str]) -> list:
    """``names`` as parameters, those not in ``quick`` marked slow (the default suite runs
    the examples of issue 14; ``-m slow`` the rest)."""
    return [pytest.param(n, marks=() if n in quick else pytest.mark.slow) for n in names]


def quick_file(directory: Path, **changes) -> Path:
    """seed-montecarlo cut to 200 s (the compiled kernels of the default suite)."""
    sc = load_scenario("seed-montecarlo").replace(t_max_s=200.0, **changes)
    path = directory / f"quick-{len(changes)}.toml"
    path.write_text(sc.to_toml())
    return path


def experiment_args(scenario: Path, out: Path, *extra: str) -> list[str]:
    return [
        "experiment", str(scenario), "--episodes", str(PAIRS), "--chunk-size", str(CHUNK),
        "--out", str(out), *extra,
    ]  # fmt: skip


@pytest.fixture(scope="module")
def made(tmp_path_factory):
    """A finished experiment, one of another seed and one of another scenario, and a run."""
    root = tmp_path_factory.mktemp("made")
    scen = quick_file(root)
    for name, extra in (("exp", ()), ("other_seed", ("--seed", "5"))):
        res = runner.invoke(app, experiment_args(scen, root / name, *extra))
        assert res.exit_code == 0, res.output
    other = quick_file(root, capture_radius_km=2.0)
    assert runner.invoke(app, experiment_args(other, root / "other_scenario")).exit_code == 0
    for name, sc in (("run", scen), ("run2", other)):
        res = runner.invoke(app, ["run", str(sc), "--episodes", "2", "--out", str(root / name)])
        assert res.exit_code == 0, res.output
    return root, scen


def _truncate(p: Path) -> None:
    p.write_bytes(p.read_bytes()[: p.stat().st_size // 2])


def _alter_rows(p: Path) -> None:
    """The same file with one value changed and its identity metadata kept."""
    table = pq.read_table(p)
    df = table.to_pandas()
    df.loc[0, "end_time_s"] += 1.0
    import pyarrow as pa

    new = pa.Table.from_pandas(df, preserve_index=False).replace_schema_metadata(
        table.schema.metadata
    )
    pq.write_table(new, p)


def _replace_dir(p: Path) -> None:
    p.unlink()
    p.mkdir()


def manifest_damage(name: str, kind: str, work: str, key: str, value) -> dict:
    """The damaged-manifest cases of a resumable directory (``records.resumable``): its
    manifest ``name`` garbled, emptied, a directory, a JSON list, not UTF-8, with ``key`` set
    to ``value``, or deleted beside a non-empty ``work`` folder; each with the words of its
    refusal."""
    article = "an" if kind[0] in "aeiou" else "a"

    def edit(d: Path) -> None:
        (d / name).write_text(json.dumps({**json.loads((d / name).read_text()), key: value}))

    return {
        "manifest garbage": (
            lambda d, r: (d / name).write_text("{garbage"),
            f"{name}: not valid JSON",
        ),
        "manifest empty": (lambda d, r: (d / name).write_text(""), f"{name}: not valid JSON"),
        "manifest a directory": (
            lambda d, r: _replace_dir(d / name),
            f"{name}: not a file, so not this {kind}'s manifest",
        ),
        "manifest a list": (
            lambda d, r: (d / name).write_text("[1, 2]"),
            f"{name}: not {article} {kind} manifest",
        ),
        "manifest not UTF-8": (
            lambda d, r: (d / name).write_bytes(b"\xff\xfe"),
            f"{name}: not valid JSON",
        ),
        "manifest edited": (lambda d, r: edit(d), f"holds another {kind} (differs in {key})"),
        "manifest deleted": (
            lambda d, r: (d / name).unlink(),
            f"holds results in {work}/ without their {name}",
        ),
    }


C0 = "chunks/evasion-000000.parquet"
C2 = "chunks/evasion-000002.parquet"
EXPERIMENT_DAMAGE = {  # name: (damage(directory, made root), expected words)
    **manifest_damage("experiment.json", "experiment", "chunks", "episodes", 9),
    "chunk truncated": (lambda d, r: _truncate(d / C0), f"{C0}: not a readable Parquet file"),
    "chunk empty": (lambda d, r: (d / C2).write_bytes(b""), "Parquet file size is 0 bytes"),
    "chunk garbage": (lambda d, r: (d / C2).write_bytes(b"PAR1 garbage"), "not a readable"),
    "chunk a directory": (lambda d, r: _replace_dir(d / C0), f"{C0}: a directory"),
    "chunks a file": (
        lambda d, r: (shutil.rmtree(d / "chunks"), (d / "chunks").write_text("x")),
        "chunks: not a directory",
    ),
    "chunk of another seed": (
        lambda d, r: shutil.copy(r / "other_seed" / C0, d / C0),
        "belongs to another result (seed is 5, here 2023)",
    ),
    "chunk of another scenario": (
        lambda d, r: shutil.copy(r / "other_scenario" / C2, d / C2),
        "belongs to another result (scenario_sha256",
    ),
    "chunk of other episodes": (
        lambda d, r: shutil.copy(d / C2, d / C0),
        "belongs to another result (first_episode is 2, here 0)",
    ),
    "chunk of the other arm": (
        lambda d, r: shutil.copy(d / "chunks/no_evasion-000000.parquet", d / C0),
        "belongs to another result (arm is 'no_evasion', here 'evasion')",
    ),
    "chunk without identity": (
        lambda d, r: pd.read_parquet(d / C0).to_parquet(d / C0, index=False),
        "not written by uavintercept (no identity)",
    ),
    "chunk altered": (lambda d, r: _alter_rows(d / C2), "differ from its checksum (altered)"),
    "chunk copied in": (
        lambda d, r: shutil.copy(r / "other_seed" / C0, d / "chunks/evasion-000004.parquet"),
        "chunks/evasion-000004.parquet: not a chunk of this experiment",
    ),
    "stray file in chunks": (
        lambda d, r: (d / "chunks/notes.txt").write_text("x"),
        "notes.txt: not a chunk of this experiment",
    ),
    "marker removed": (
        lambda d, r: (d / ".uavintercept-experiment").unlink(),
        "was not written by uavintercept",
    ),
    "marker garbage": (
        lambda d, r: (d / ".uavintercept-experiment").write_text("x"),
        "not a marker written by uavintercept",
    ),
    "foreign file": (
        lambda d, r: (d / "notes.txt").write_text("mine"),
        "holds 'notes.txt', which uavintercept experiment did not write",
    ),
    "a run's marker too": (
        lambda d, r: (d / ".uavintercept-run").write_text('{"kind": "run"}'),
        "several kinds",
    ),
}
REPAIRABLE = (
    "chunk truncated",
    "chunk empty",
    "chunk garbage",
    "chunk a directory",
    "chunk of another seed",
    "chunk of other episodes",
    "chunk without identity",
    "chunk altered",
    "chunk copied in",
    "manifest garbage",
)


def _damaged(made, tmp_path, name) -> Path:
    root, _ = made
    d = tmp_path / "exp"
    shutil.copytree(root / "exp", d)
    EXPERIMENT_DAMAGE[name][0](d, root)
    return d


def _snapshot(d: Path) -> dict:
    return {
        p.relative_to(d): (p.read_bytes() if p.is_file() else None) for p in sorted(d.rglob("*"))
    }


QUICK_EXPERIMENT = {
    "manifest garbage",
    "manifest a directory",
    "chunk truncated",
    "chunk empty",
    "chunks a file",
    "chunk of another seed",
    "chunk altered",
    "chunk copied in",
}


@pytest.mark.parametrize("name", some_quick(EXPERIMENT_DAMAGE, QUICK_EXPERIMENT))
def test_damaged_experiment_is_refused_by_name(made, tmp_path, name):
    d = _damaged(made, tmp_path, name)
    before = _snapshot(d)
    res = runner.invoke(app, experiment_args(made[1], d))
    out = res.output
    assert res.exit_code == 2, out
    assert "Traceback" not in out
    lines = [line for line in out.splitlines() if line.strip()]
    assert len(lines) <= 3 and lines[-1].startswith("error: "), lines
    assert EXPERIMENT_DAMAGE[name][1] in out, out
    assert _snapshot(d) == before  # nothing counted, nothing changed


@pytest.mark.parametrize("name", some_quick(REPAIRABLE, {"chunk truncated"}))
def test_force_computes_a_damaged_chunk_again(made, tmp_path, name):
    d = _damaged(made, tmp_path, name)
    res = runner.invoke(app, experiment_args(made[1], d, "--force"))
    assert res.exit_code == 0, res.output
    for table in ("episodes.parquet", "pairs.parquet"):
        pd.testing.assert_frame_equal(
            pd.read_parquet(d / table), pd.read_parquet(made[0] / "exp" / table)
        )
    assert not (d / "chunks/evasion-000004.parquet").exists()


def _npz(path: Path, **arrays) -> None:
    np.savez(path, **arrays)


def _legacy(d: Path, write) -> None:
    shutil.rmtree(d / "trajectories")
    write(d / "trajectories.npz")


def _index(d: Path, change) -> None:
    p = d / "trajectories/index.json"
    index = json.loads(p.read_text())
    change(index)
    p.write_text(json.dumps(index))


T0 = "trajectories/chunk-00000.npz"
RUN_DAMAGE = {
    "chunk missing": (lambda d, r: (d / T0).unlink(), "listed in index.json but missing"),
    "chunk truncated": (lambda d, r: _truncate(d / T0), "SHA-256 is not the one in index.json"),
    "chunk of another run": (lambda d, r: shutil.copy(r / "run2" / T0, d / T0), "SHA-256"),
    "chunk a directory": (lambda d, r: _replace_dir(d / T0), "listed in index.json but missing"),
    "index garbage": (
        lambda d, r: (d / "trajectories/index.json").write_text("garbage"),
        "index.json: not valid JSON",
    ),
    "index empty": (lambda d, r: (d / "trajectories/index.json").write_text(""), "not valid JSON"),
    "index a list": (
        lambda d, r: (d / "trajectories/index.json").write_text("[]"),
        "not a trajectory index",
    ),
    "index of a new version": (
        lambda d, r: _index(d, lambda i: i.update(version=99)),
        "version 99",
    ),
    "index escapes the directory": (
        lambda d, r: _index(d, lambda i: i["chunks"][0].update(file="../../x.npz")),
        "chunk entry 0 is not of the format",
    ),
    "index episodes not numbers": (
        lambda d, r: _index(d, lambda i: i["chunks"][0].update(episodes=["a", "b"])),
        "chunk entry 0",
    ),
    "legacy npz holding objects": (
        lambda d, r: _legacy(
            d, lambda p: _npz(p, episodes=np.array([0]), time_s=np.array([{}], dtype=object))
        ),
        "holds Python objects (pickles)",
    ),
    "legacy npz garbage": (lambda d, r: _legacy(d, lambda p: p.write_text("junk")), "not an .npz"),
    "legacy npz empty": (lambda d, r: _legacy(d, lambda p: p.write_bytes(b"")), "not an .npz"),
    "legacy npz truncated": (
        lambda d, r: _legacy(d, lambda p: p.write_bytes((r / "run" / T0).read_bytes()[:3000])),
        "truncated or damaged",
    ),
    "legacy npz without time": (
        lambda d, r: _legacy(d, lambda p: _npz(p, episodes=np.array([0]))),
        "no 'time_s' array",
    ),
    "scenario missing": (lambda d, r: (d / "scenario.toml").unlink(), "no scenario.toml"),
    "scenario garbage": (lambda d, r: (d / "scenario.toml").write_text("[[["), "not valid TOML"),
    "scenario of another run": (
        lambda d, r: shutil.copy(r / "run2" / "scenario.toml", d / "scenario.toml"),
        "recorded for another scenario",
    ),
    "episode table garbage": (
        lambda d, r: (d / "episodes.parquet").write_text("x"),
        "not a readable episode table",
    ),
}


QUICK_RUN = {"chunk missing", "chunk truncated", "index garbage", "legacy npz holding objects"}


@pytest.mark.parametrize("name", some_quick(RUN_DAMAGE, QUICK_RUN))
def test_damaged_run_is_refused_by_animate(made, tmp_path, name):
    root, _ = made
    d = tmp_path / "run"
    shutil.copytree(root / "run", d)
    RUN_DAMAGE[name][0](d, root)
    gif = tmp_path / "a.gif"
    res = runner.invoke(app, ["animate", str(d), "--out", str(gif), "--step-stride", "50"])
    out = res.output
    assert res.exit_code == 2, out
    assert "Traceback" not in out
    lines = [line for line in out.splitlines() if line.strip()]
    assert len(lines) <= 2 and lines[-1].startswith("error: "), lines
    assert RUN_DAMAGE[name][1] in out, out
    assert not gif.exists()


def test_an_undamaged_run_animates(made, tmp_path):
    res = runner.invoke(
        app,
        ["animate", str(made[0] / "run"), "--out", str(tmp_path / "a.gif"), "--step-stride", "50"],
    )
    assert res.exit_code == 0, res.output


def test_run_refuses_an_experiment_and_experiment_a_run(made, tmp_path):
    """The data loss of issue 14: `run --out <experiment>` replaced the experiment's files."""
    root, scen = made
    d = tmp_path / "exp"
    shutil.copytree(root / "exp", d)
    before = _snapshot(d)
    res = runner.invoke(app, ["run", str(scen), "--out", str(d)])
    assert res.exit_code == 2 and "holds a uavintercept experiment, not a run" in res.output
    assert _snapshot(d) == before
    r = tmp_path / "run"
    shutil.copytree(root / "run", r)
    before = _snapshot(r)
    res = runner.invoke(app, experiment_args(scen, r))
    assert res.exit_code == 2 and "holds a uavintercept run, not an experiment" in res.output
    assert _snapshot(r) == before


def test_legacy_directories_keep_their_kind(made, tmp_path):
    """Directories of 0.1.0 hold `.uavintercept` for both kinds: the kind comes from the files."""
    root, scen = made
    d = tmp_path / "exp"
    shutil.copytree(root / "exp", d)
    (d / ".uavintercept-experiment").rename(d / ".uavintercept")
    res = runner.invoke(app, ["run", str(scen), "--out", str(d)])
    assert res.exit_code == 2 and "holds a uavintercept experiment" in res.output
    res = runner.invoke(app, experiment_args(scen, d))  # resumes it, and renames the marker
    assert res.exit_code == 0, res.output
    assert (d / ".uavintercept-experiment").is_file() and not (d / ".uavintercept").exists()


def test_write_run_replaces_only_its_own_kind(tmp_path):
    from uavintercept import simulate
    from uavintercept.records.output import OutputError

    res = simulate(load_scenario("seed-montecarlo").replace(t_max_s=50.0), episodes=1)
    out = tmp_path / "r"
    write_run(res, out)
    write_run(res, out)  # its own: replaced
    (out / "mine.txt").write_text("x")
    with pytest.raises(OutputError, match="mine.txt"):
        write_run(res, out)
    assert (out / "mine.txt").read_text() == "x"


SWEEP = """
[sweep]
scenario = "seed-montecarlo"
episodes = 4
seed = {seed}
block = 2
set = {{ t_max_s = 200.0 }}

[[sweep.axis]]
key = "capture_radius_km"
values = [1.0, 2.0]
"""  # 2 cells x 2 blocks = 4 tasks
TASK = "episodes/cell=0/run-000000.parquet"
SWEEP_DAMAGE = {
    **manifest_damage("sweep.json", "sweep", "episodes", "tasks", 9),
    "task truncated": (lambda d, r: _truncate(d / TASK), f"{TASK}: not a readable Parquet file"),
    "task empty": (lambda d, r: (d / TASK).write_bytes(b""), "Parquet file size is 0 bytes"),
    "task of another sweep": (
        lambda d, r: shutil.copy(r / "sweep_other" / TASK, d / TASK),
        "belongs to another result (sweep is",
    ),
    "task of another block": (
        lambda d, r: shutil.copy(d / "episodes/cell=0/run-000002.parquet", d / TASK),
        "belongs to another result (first_episode is 2, here 0)",
    ),
    "task altered": (lambda d, r: _alter_rows(d / TASK), "differ from its checksum (altered)"),
    "task without identity": (
        lambda d, r: pd.read_parquet(d / TASK).to_parquet(d / TASK, index=False),
        "not written by uavintercept (no identity)",
    ),
    "task copied in": (
        lambda d, r: shutil.copy(d / TASK, d / "episodes/cell=0/run-000004.parquet"),
        "run-000004.parquet: not a task of this sweep",
    ),
    "stray file": (
        lambda d, r: (d / "episodes/cell=1/notes.txt").write_text("x"),
        "notes.txt: not a task of this sweep",
    ),
    "episodes a file": (
        lambda d, r: (shutil.rmtree(d / "episodes"), (d / "episodes").write_text("x")),
        "episodes: not a directory",
    ),
    "foreign file": (lambda d, r: (d / "mine.txt").write_text("x"), "'mine.txt', which"),
}


@pytest.fixture(scope="module")
def sweeps(tmp_path_factory):
    root = tmp_path_factory.mktemp("sweeps")
    for name, seed in (("sweep", 3), ("sweep_other", 4)):
        f = root / f"{name}.toml"
        f.write_text(SWEEP.format(seed=seed))
        res = runner.invoke(
            app, ["sweep", str(f), "--out", str(root / name), "--workers", "1", "--no-figures"]
        )
        assert res.exit_code == 0, res.output
    return root


@pytest.mark.parametrize(
    "name", some_quick(SWEEP_DAMAGE, {"task truncated", "task of another sweep", "stray file"})
)
def test_damaged_sweep_is_refused_by_name(sweeps, tmp_path, name):
    d = tmp_path / "sweep"
    shutil.copytree(sweeps / "sweep", d)
    SWEEP_DAMAGE[name][0](d, sweeps)
    before = _snapshot(d)
    args = ["sweep", str(sweeps / "sweep.toml"), "--out", str(d), "--workers", "1", "--no-figures"]
    res = runner.invoke(app, args)
    out = res.output
    assert res.exit_code == 2, out
    assert "Traceback" not in out
    lines = [line for line in out.splitlines() if line.strip()]
    assert len(lines) <= 3 and lines[-1].startswith("error: "), lines
    assert SWEEP_DAMAGE[name][1] in out, out
    assert _snapshot(d) == before
    if name in ("task truncated", "task of another sweep", "stray file"):
        res = runner.invoke(app, [*args, "--force"])
        assert res.exit_code == 0, res.output
        pd.testing.assert_frame_equal(
            pd.read_parquet(d / "cells.parquet"),
            pd.read_parquet(sweeps / "sweep" / "cells.parquet"),
        )


def test_run_refuses_a_sweep(sweeps, tmp_path):
    d = tmp_path / "sweep"
    shutil.copytree(sweeps / "sweep", d)
    before = _snapshot(d)
    res = runner.invoke(app, ["run", "--out", str(d)])
    assert res.exit_code == 2 and "holds a uavintercept sweep, not a run" in res.output
    assert _snapshot(d) == before
