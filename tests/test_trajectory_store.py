"""Trajectories streamed by chunk: the same arrays as in memory, one chunk file per episode
read, the command line's streamed directory (all or nothing), animate and snapshot on it."""

from __future__ import annotations

import json
import shutil

import numpy as np
import pandas as pd
import pytest
from matplotlib.image import imread
from typer.testing import CliRunner

from uavintercept.cli import app
from uavintercept.game.simulate import simulate
from uavintercept.records.chunk_writer import ChunkWriter
from uavintercept.records.output import OutputError
from uavintercept.records.store import TrajectoryStore, open_trajectories
from uavintercept.records.trajectory import Trajectories, describe_episodes
from uavintercept.run_files import write_run
from uavintercept.viz.animation import animate

FAST = dict(defenders="pure-pursuit", attacker="direct", seed=11)
RECORD = [0, 1, 3, 5, 6]  # chunks of 3: [0, 1 | 3, 5 | 6], every chunk recorded


@pytest.fixture(scope="module")
def runs(tmp_path_factory):
    """The same 7 episodes (3 chunks of 3), recorded in memory and streamed."""
    from uavintercept.config.loading import load_scenario

    sc = load_scenario("seed-montecarlo")
    where = tmp_path_factory.mktemp("stream") / "traj"
    mem = simulate(sc, episodes=7, batch_size=3, record=RECORD, **FAST)
    streamed = simulate(sc, episodes=7, batch_size=3, record=RECORD, trajectories_to=where, **FAST)
    return sc, mem, streamed, where


def test_streamed_equals_in_memory_bit_for_bit(runs):
    _, mem, streamed, where = runs
    store = streamed.trajectories
    assert isinstance(mem.trajectories, Trajectories) and isinstance(store, TrajectoryStore)
    pd.testing.assert_frame_equal(mem.episodes, streamed.episodes)
    assert store.episodes.tolist() == mem.trajectories.episodes.tolist() == RECORD
    assert sorted(p.name for p in where.iterdir()) == [
        "chunk-00000.npz",
        "chunk-00001.npz",
        "chunk-00002.npz",
        "index.json",
    ]
    assert store.complete and set(store.keys) == set(mem.trajectories.data)
    for k in RECORD:
        one, ref = store.episode(k), mem.trajectories.episode(k)
        n = mem.trajectories.steps(k)
        assert store.steps(k) == n and one.steps(k) == n and one.episodes.tolist() == [k]
        assert set(one.data) == set(mem.trajectories.data)
        e = mem.trajectories.column(k)
        for key, value in mem.trajectories.data.items():
            assert one[key].dtype == value.dtype and one[key].shape == (n, 1, *value.shape[2:])
            np.testing.assert_array_equal(one[key], ref[key], strict=True)
            np.testing.assert_array_equal(one[key][:, 0], value[:n, e], strict=True)
    whole = store.to_memory()  # the chunks joined as in memory: padding included
    for key, value in mem.trajectories.data.items():
        np.testing.assert_array_equal(whole[key], value, strict=True)


def test_each_chunk_file_holds_its_own_rows(runs):
    _, mem, _, where = runs
    index = json.loads((where / "index.json").read_text())
    assert [c["episodes"] for c in index["chunks"]] == [[0, 1], [3, 5], [6]]
    for chunk in index["chunks"]:
        part = Trajectories.load(where / chunk["file"])
        assert len(part["time_s"]) == chunk["rows"]
        assert part.all_steps().tolist() == chunk["steps"]
        assert part["done"][-1].all()  # every episode ended within its chunk's rows
        for e, k in enumerate(chunk["episodes"]):
            ref = mem.trajectories["att_pos"][:, mem.trajectories.column(k)]
            np.testing.assert_array_equal(part["att_pos"][:, e], ref[: chunk["rows"]])


def test_episode_access_opens_one_chunk_file(runs, monkeypatch):
    _, _, _, where = runs
    opened = []
    real_load = np.load

    def counting_load(path, *args, **kwargs):
        opened.append(str(path))
        return real_load(path, *args, **kwargs)

    monkeypatch.setattr(np, "load", counting_load)
    store = TrajectoryStore.open(where)
    assert store.steps(5) > 0 and store.column(6) == 4 and len(store) == 5
    assert opened == []  # the index alone answers these
    for k, chunk in ((0, 0), (5, 1), (6, 2), (3, 1)):
        opened.clear()
        one = store.episode(k)
        assert opened == [str(where / f"chunk-{chunk:05d}.npz")]
        assert one.episodes.tolist() == [k] and one["def_pos"].shape[1] == 1


def test_unrecorded_episode_names_it_and_the_recorded(runs):
    _, mem, streamed, _ = runs
    for traj in (streamed.trajectories, mem.trajectories):
        for call in (traj.episode, traj.steps, traj.column):
            with pytest.raises(KeyError, match=r"episode 4 was not recorded; recorded: "
                               r"\[0, 1, 3, 5, 6\]"):  # fmt: skip
                call(4)
    assert describe_episodes(np.arange(3000)) == "[0..2999] (3000 episodes)"
    many = np.concatenate([np.arange(0, 50, 2), [60, 61, 62]])
    text = describe_episodes(many)
    assert text.startswith("[0, 2, 4, 6, 8, 10, ..., ") and "60..62] (28 episodes)" in text


def test_stream_target_must_be_new_or_empty(montecarlo, tmp_path):
    (tmp_path / "old.txt").write_text("mine")
    with pytest.raises(FileExistsError, match="not an empty directory"):
        simulate(montecarlo, episodes=2, trajectories_to=tmp_path, **FAST)
    assert [p.name for p in tmp_path.iterdir()] == ["old.txt"]
    res = simulate(montecarlo, episodes=2, record=0, trajectories_to=tmp_path / "t", **FAST)
    assert res.trajectories is None and not (tmp_path / "t").exists()


def _interrupt_after_first_chunk(monkeypatch) -> None:
    """Ctrl-C while the second chunk's recording is being written."""
    real_write = ChunkWriter.write

    def stop_after_one(self, traj):
        if self.chunks:
            raise KeyboardInterrupt
        return real_write(self, traj)

    monkeypatch.setattr(ChunkWriter, "write", stop_after_one)


def test_interrupted_stream_leaves_an_incomplete_index(montecarlo, tmp_path, monkeypatch):
    _interrupt_after_first_chunk(monkeypatch)
    with pytest.raises(KeyboardInterrupt):
        simulate(montecarlo, episodes=5, batch_size=2, record=5, trajectories_to=tmp_path / "t",
                 **FAST)  # fmt: skip
    store = TrajectoryStore.open(tmp_path / "t")
    assert not store.complete and store.episodes.tolist() == [0, 1]


def test_snapshot_and_animation_on_a_streamed_directory(runs, tmp_path):
    sc, mem, streamed, _ = runs
    a, b = write_run(mem, tmp_path / "mem"), write_run(streamed, tmp_path / "streamed")
    assert [p.name for p in a] == [p.name for p in b]
    assert (tmp_path / "streamed" / "trajectories" / "chunk-00002.npz").is_file()
    assert len(list((tmp_path / "mem" / "trajectories").glob("chunk-*.npz"))) == 1
    # the snapshot of episode 0 is the same picture from either source
    np.testing.assert_array_equal(
        imread(tmp_path / "mem" / "snapshot.png"), imread(tmp_path / "streamed" / "snapshot.png")
    )
    pytest.importorskip("imageio")
    gifs = [
        animate(tmp_path / name, 6, tmp_path / f"{name}.gif", step_stride=100, dpi=30)
        for name in ("mem", "streamed")
    ]
    assert gifs[0].read_bytes() == gifs[1].read_bytes()
    with pytest.raises(OutputError, match=r"episode 2 was not recorded .*recorded: \[0, 1, 3"):
        animate(tmp_path / "streamed", 2, tmp_path / "x.gif")


def test_legacy_single_file_still_reads(runs, tmp_path):
    _, mem, _, _ = runs
    out = tmp_path / "old"
    write_run(mem, out, snapshot=False)
    shutil.rmtree(out / "trajectories")
    mem.trajectories.save(out / "trajectories.npz")  # the layout before streaming
    traj = open_trajectories(out)
    assert isinstance(traj, Trajectories) and traj.episodes.tolist() == RECORD
    pytest.importorskip("imageio")
    assert animate(out, 3, tmp_path / "old.gif", step_stride=100, dpi=30).is_file()


def test_cli_streams_into_the_output_directory(tmp_path, monkeypatch):
    runner = CliRunner()
    out = tmp_path / "run"
    args = ["run", "seed-montecarlo", "--episodes", "5", "--record", "5", "--batch-size", "2",
            "--defenders", "pure-pursuit", "--attacker", "direct", "--out", str(out)]  # fmt: skip
    res = runner.invoke(app, args)
    assert res.exit_code == 0, res.output
    index = json.loads((out / "trajectories" / "index.json").read_text())
    assert index["complete"] and [c["episodes"] for c in index["chunks"]] == [[0, 1], [2, 3], [4]]
    assert (out / "snapshot.png").is_file() and "trajectories/" in res.output
    before = {p.name: p.stat().st_mtime_ns for p in (out / "trajectories").iterdir()}

    _interrupt_after_first_chunk(monkeypatch)
    res = runner.invoke(app, args, catch_exceptions=False)
    assert res.exit_code == 130  # Ctrl-C: typer exits 128 + SIGINT
    # the interrupted rerun left the finished run as it was, and no hidden directory
    assert {p.name: p.stat().st_mtime_ns for p in (out / "trajectories").iterdir()} == before
    assert sorted(p.name for p in tmp_path.iterdir()) == ["run"]
    res = runner.invoke(app, [*args[:-1], str(tmp_path / "new" / "run")], catch_exceptions=False)
    assert res.exit_code == 130
    assert sorted(p.name for p in tmp_path.iterdir()) == ["run"]
    monkeypatch.undo()
    pytest.importorskip("imageio")
    gif = tmp_path / "ep4.gif"
    res = runner.invoke(app, ["animate", str(out), "--episode", "4", "--out", str(gif),
                              "--step-stride", "100", "--dpi", "30"])  # fmt: skip
    assert res.exit_code == 0, res.output
    assert gif.stat().st_size > 1000


def test_recorder_blocks_give_the_stacked_steps():
    from types import SimpleNamespace as Ns

    from uavintercept.records.recorder import BLOCK_STEPS, Recorder

    rng = np.random.default_rng(0)
    B, N, M, T = 300, 3, 2, 2 * BLOCK_STEPS + 5  # blocks large enough to be memory maps
    rows = np.arange(0, B, 2)
    rec = Recorder(rows, rows + 1000, defender_keys=("role",))

    def team(n):
        return Ns(pos=rng.random((B, n, 2)), heading=rng.random((B, n)),
                  active=rng.random((B, n)) < 0.5)  # fmt: skip

    steps = []
    for t in range(T + 1):
        state = Ns(time_s=np.full(B, float(t)), done=np.full(B, t == T), defenders=team(N),
                   attackers=team(M))  # fmt: skip
        steps.append(state)
        if t < T:
            det = Ns(by_defenders=rng.random((B, N, M)) < 0.5,
                     by_attackers=rng.random((B, M, N)) < 0.5)  # fmt: skip
            role = rng.integers(0, 4, (B, N)).astype(np.int8)
            pics = Ns(known=det.by_defenders, est=rng.random((B, N, M, 4)),
                      cov=rng.random((B, N, M, 4, 4)))  # fmt: skip
            rec.record(state, det, Ns(tracked=det.by_defenders[:, 0]),
                       Ns(known=det.by_attackers), pics, {"role": role}, {})  # fmt: skip
            state.pics = pics
            state.det, state.role = det, role
        else:
            rec.finish(state)
    out = rec.result()
    assert rec.blocks == {} and out.episodes.tolist() == (rows + 1000).tolist()
    want_pos = np.stack([s.defenders.pos[rows].astype(np.float32) for s in steps])
    np.testing.assert_array_equal(out["def_pos"], want_pos, strict=True)
    np.testing.assert_array_equal(out["time_s"], np.stack([s.time_s[rows] for s in steps]))
    track_pos = [s.pics.est[rows][..., :2].astype(np.float32) for s in steps[:-1]]
    np.testing.assert_array_equal(out["track_pos"], np.stack([*track_pos, track_pos[-1]]))
    cov = [s.pics.cov[rows][..., [0, 0, 1], [0, 1, 1]].astype(np.float32) for s in steps[:-1]]
    np.testing.assert_array_equal(out["track_cov"], np.stack([*cov, cov[-1]]))
    known = [s.pics.known[rows] for s in steps[:-1]]
    np.testing.assert_array_equal(out["track_known"], np.stack([*known, known[-1]]))
    roles = [s.role[rows] for s in steps[:-1]]
    np.testing.assert_array_equal(out["defenders.role"], np.stack([*roles, roles[-1]]))
    assert out["defenders.role"].dtype == np.int8 and len(out["seen_by_attackers"]) == T + 1
