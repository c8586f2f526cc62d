"""Animation: a real short run rendered to GIF and MP4, the frame rule, and every bad input."""

from __future__ import annotations

import numpy as np
import pytest

from uavintercept.config.loading import load_scenario
from uavintercept.game.simulate import simulate
from uavintercept.records.output import OutputError
from uavintercept.records.store import open_trajectories
from uavintercept.run_files import write_run
from uavintercept.viz.animation import HOLD_S, MAX_FRAMES, animate, frame_steps

SEARCH_BLUE = np.array([0x1F, 0x77, 0xB4])


@pytest.fixture(scope="module")
def run_dir(tmp_path_factory):
    """seed-fig8 cut at 260 s: search, first detection at 168 s, tracking and evasion."""
    scenario = load_scenario("seed-fig8").replace(t_max_s=260.0)
    out = tmp_path_factory.mktemp("anim") / "run"
    write_run(simulate(scenario), out, snapshot=False)
    return out


def last_step(run_dir) -> int:
    return open_trajectories(run_dir).steps(0) - 1


def test_gif_frames_follow_the_stride(run_dir, tmp_path):
    iio = pytest.importorskip("imageio.v3")
    calls = []
    out = animate(run_dir, 0, tmp_path / "ep0.gif", fps=10, step_stride=60, dpi=50,
                  on_frame=lambda done, total: calls.append((done, total)))  # fmt: skip
    steps = frame_steps(last_step(run_dir), fps=10, step_stride=60)
    assert steps == [0, 60, 120, 180, 240, last_step(run_dir)]
    frames = iio.imread(out, index=None)
    assert frames.shape == (len(steps), 400, 520, 3)  # the held last frame is merged
    assert calls[-1] == (len(steps), len(steps)) and len(calls) == len(steps)
    delays = [iio.immeta(out, index=i)["duration"] for i in (0, len(steps) - 1)]
    assert delays == [100, 1000 * HOLD_S]
    mid = frames[2].reshape(-1, 3).astype(int)
    assert len(np.unique(mid, axis=0)) > 20  # not blank
    searching = frames[1:4].reshape(-1, 3).astype(int)  # (t = 60-180 s: the search, thin lines)
    assert (np.abs(searching - SEARCH_BLUE).sum(axis=1) < 30).sum() > 20  # search tracks drawn
    assert sorted(p.name for p in tmp_path.iterdir()) == ["ep0.gif"]  # no temporary left


def test_mp4_frames_fit_the_duration(run_dir, tmp_path):
    iio = pytest.importorskip("imageio.v3")
    ffmpeg = pytest.importorskip("imageio_ffmpeg")
    out = animate(run_dir, 0, tmp_path / "sub" / "ep0.mp4", fps=10, duration_s=1.0, dpi=50)
    steps = frame_steps(last_step(run_dir), fps=10, duration_s=1.0)
    assert len(steps) <= 10
    count, _ = ffmpeg.count_frames_and_secs(str(out))
    assert count == len(steps) - 1 + round(HOLD_S * 10)
    final = iio.imread(out, index=count - 1, plugin="FFMPEG")
    assert final.shape == (400, 520, 3) and final.std() > 10  # the outcome frame, not blank


def test_frame_rule():
    assert frame_steps(533, fps=20) == [*range(0, 533, 2), 533]  # default: at most 300
    assert len(frame_steps(10_000, fps=20)) <= MAX_FRAMES
    assert frame_steps(5, fps=20) == [0, 1, 2, 3, 4, 5]
    assert len(frame_steps(533, fps=20, duration_s=5.0)) <= 100
    assert frame_steps(10, fps=1, step_stride=4) == [0, 4, 8, 10]


def test_interrupted_render_leaves_no_file(run_dir, tmp_path):
    pytest.importorskip("imageio")

    def stop(done, total):
        if done == 2:
            raise KeyboardInterrupt

    with pytest.raises(KeyboardInterrupt):
        animate(run_dir, 0, tmp_path / "x.gif", step_stride=50, dpi=30, on_frame=stop)
    assert list(tmp_path.iterdir()) == []


@pytest.mark.parametrize(
    ("kwargs", "expected"),
    [
        (dict(episode=7), "--episode: episode 7 was not recorded"),
        (dict(out="clip.png"), "unknown format '.png'; use .gif or .mp4"),
        (dict(out="clip"), "unknown format ''"),
        (dict(fps=0), "--fps: must be a number of frames per second in (0, 240] (got 0)"),
        (dict(fps=-5), "(got -5)"),
        (dict(fps=60), "--fps: at most 50 for a GIF"),
        (dict(duration_s=0.0), "--duration: must be a number of seconds in (0, 3600.0] (got 0.0)"),
        (dict(duration_s=-2.0), "(got -2.0)"),
        (dict(step_stride=0), "--step-stride: must be a positive integer (got 0)"),
        (dict(duration_s=3.0, step_stride=2), "give one, not both"),
        (dict(dpi=0), "--dpi"),
    ],
)
def test_bad_input(run_dir, tmp_path, kwargs, expected):
    args = dict(episode=0, out="clip.gif") | kwargs
    out = tmp_path / args.pop("out")
    with pytest.raises(OutputError) as err:
        animate(run_dir, args.pop("episode"), out, **args)
    assert expected in str(err.value) and "\n" not in str(err.value)
    assert not out.exists()


def test_episode_error_lists_recorded(run_dir, tmp_path):
    with pytest.raises(OutputError, match=r"recorded: \[0\]"):
        animate(run_dir, 3, tmp_path / "a.gif")


def test_directory_without_trajectories(tmp_path):
    with pytest.raises(OutputError, match="no trajectories/index.json nor trajectories.npz") as err:
        animate(tmp_path, 0, tmp_path / "a.gif")
    assert "uavintercept run --record" in str(err.value)
