"""Render one recorded episode of a results directory to GIF or MP4, without a display.

Downstream, like ``snapshot``, whose functions draw every frame: region, protected area, search
division, tracks coloured by each defender's role at the time, each attacker in its own colour
and labelled (A1, A2, ...), every fan, each attacker's Voronoi cell while tracked and its threat
circles and velocity-obstacle cones while it evades. Frames are
recorded steps 0, s, 2s, ... and the last row, which states the outcome and is held ``HOLD_S``.
"""

from __future__ import annotations

import math
from collections.abc import Callable, Iterator
from contextlib import contextmanager
from importlib.util import find_spec
from pathlib import Path

import numpy as np

from uavintercept.records.output import OutputError
from uavintercept.records.run_reader import RecordedRun, open_run
from uavintercept.records.signed import check_replaceable, replacing, signature
from uavintercept.records.trajectory import Trajectories
from uavintercept.viz.frames import FIGSIZE_IN, frame_renderer
from uavintercept.viz.overlays import (
    evasion_moments,
    first_tracked_step,
)
from uavintercept.viz.style import ATTACKER_COLORS, CELL_EDGE, DEFENDER_COLOR, ROLE_COLORS, figure

MAX_FRAMES = 300  # default frame budget: the smallest stride that fits the episode in it
HOLD_S = 1.0  # the final frame (with the outcome) stays this long, s
GIF_MAX_FPS = 50  # GIF delays count in 1/100 s and viewers slow down shorter ones
MAX_FPS = 240  # (an MP4; H.264 levels refuse far more)
MAX_DURATION_S = 3600.0  # the longest clip, s
MAX_DPI = 400  # 4160 x 3200 pixels a frame
FORMATS = (".gif", ".mp4")
COMMAND = "animate"  # the command whose signature the files carry (``records.output``)


def animate(
    results_dir: Path,
    episode: int,
    out: Path,
    *,
    fps: int = 20,
    duration_s: float | None = None,
    step_stride: int | None = None,
    dpi: int = 100,
    on_frame: Callable[[int, int], None] | None = None,
    force: bool = False,
) -> Path:
    """Render recorded episode ``episode`` of ``results_dir`` to ``out`` (.gif or .mp4).

    Args:
        results_dir: a directory written by ``uavintercept run`` (``run_files.write_run``).
        episode: the episode number (one of those recorded in ``trajectories/``, or in
            ``trajectories.npz`` in a directory written before trajectories were streamed);
            only the chunk file holding it is read.
        out: the file; its suffix picks the format. Written to a hidden temporary file beside
            it and renamed at the end: an interrupted render leaves nothing that looks done.
        fps: frames per second (a GIF: at most 50).
        duration_s: playing time, s, before the final frame's ``HOLD_S``; sets the stride
            (shorter if stride 1 gives too few frames). Excludes ``step_stride``.
        step_stride: draw every ``step_stride``-th recorded step. Default: the smallest
            stride giving at most ``MAX_FRAMES`` frames.
        dpi: pixels per inch of the 10.4 x 8 in frame (1040 x 800 pixels at 100 dpi).
        on_frame: called as ``on_frame(done, total)`` after each rendered frame.
        force: overwrite ``out`` even if it is not a file ``uavintercept animate`` wrote (the
            file carries the words ``written by uavintercept animate`` in its metadata).

    Raises:
        OutputError: no trajectories, an episode not recorded, an unknown suffix, an option
            out of range, or ``out`` a file of someone else; one line naming the option, the
            value and what is allowed.
        DamagedFileError: damaged or foreign trajectories.
    """
    out, results_dir = Path(out), Path(results_dir)
    _check_options(out, fps, duration_s, step_stride, dpi)
    check_replaceable(out, COMMAND, force)
    gif = out.suffix.lower() == ".gif"
    run = open_run(results_dir)
    traj, scenario = run.episode(episode), run.scenario
    if find_spec("imageio") is None or (not gif and find_spec("imageio_ffmpeg") is None):
        raise OutputError(f"--out {out}: needs imageio and, for MP4, imageio-ffmpeg: "
                          "pip install 'uavintercept[anim]'")  # fmt: skip
    last = traj.steps(episode) - 1
    steps = frame_steps(last, fps=fps, duration_s=duration_s, step_stride=step_stride)
    caption = _outcome_caption(run, episode, traj)
    fig = figure(figsize=FIGSIZE_IN, dpi=dpi)
    render = frame_renderer(fig, traj, scenario, episode)
    palette = _gif_palette(traj, episode, render, caption) if gif else None
    with replacing(out, COMMAND, force) as tmp, _writer(tmp, fps, palette) as write:
        for n, k in enumerate(steps):
            frame = render(k, caption if k == last else "")
            for _ in range(max(1, round(HOLD_S * fps)) if k == last else 1):
                write(frame)  # a GIF merges the repeats into one long frame
            if on_frame is not None:
                on_frame(n + 1, len(steps))
    return out


def frame_steps(
    last: int, *, fps: float, duration_s: float | None = None, step_stride: int | None = None
) -> list[int]:
    """The recorded steps drawn: 0, s, 2s, ... below ``last``, then ``last``.

    The stride s is ``step_stride``; else ceil(last / (n - 1)) for n = max(2, round(fps *
    duration_s)) frames; else the same with n = ``MAX_FRAMES``. So there are at most n frames.
    """
    if step_stride is None:
        n = MAX_FRAMES if duration_s is None else max(2, round(fps * duration_s))
        step_stride = max(1, math.ceil(last / (n - 1)))
    return [*range(0, last, step_stride), last]


def _check_options(
    out: Path, fps: float, duration_s: float | None, step_stride: int | None, dpi: int
) -> None:
    """Raise OutputError with one line for the first option out of range."""
    bad_stride = step_stride is not None and not (isinstance(step_stride, int) and step_stride > 0)
    problems = (
        (out.suffix.lower() not in FORMATS, f"--out {out}: unknown format '{out.suffix}'; "
         "use .gif or .mp4"),
        (out.is_dir(), f"--out {out}: is a directory; give a file name ending in .gif or .mp4"),
        (not 0 < fps <= MAX_FPS, f"--fps: must be a number of frames per second in (0, "
         f"{MAX_FPS}] (got {fps})"),
        (out.suffix.lower() == ".gif" and fps > GIF_MAX_FPS, f"--fps: at most {GIF_MAX_FPS} "
         f"for a GIF, whose delays count in 1/100 s (got {fps}); write an .mp4 for more"),
        (duration_s is not None and not 0 < duration_s <= MAX_DURATION_S,
         f"--duration: must be a number of seconds in (0, {MAX_DURATION_S}] (got {duration_s})"),
        (bad_stride, f"--step-stride: must be a positive integer (got {step_stride})"),
        (duration_s is not None and step_stride is not None, f"--duration {duration_s} and "
         f"--step-stride {step_stride}: give one, not both"),
        (not (isinstance(dpi, int) and 10 <= dpi <= MAX_DPI),
         f"--dpi: must be an integer from 10 to {MAX_DPI} (got {dpi})"),
    )  # fmt: skip
    for bad, message in problems:
        if bad:
            raise OutputError(message)


def _outcome_caption(run: RecordedRun, episode: int, traj: Trajectories) -> str:
    """'captured by d1 at 532.0 s', from episodes.parquet when it has the episode."""
    e, last = traj.column(episode), traj.steps(episode) - 1
    row = run.episode_row(episode)
    if row:
        who = int(row.get("capturing_defender", -1))
        by = f" by d{who + 1}" if row["outcome"] == "captured" and who >= 0 else ""
        return f"{row['outcome']}{by} at {row['end_time_s']:.1f} s"
    return f"ended at {traj['time_s'][last, e]:.1f} s"


def _gif_palette(traj: Trajectories, episode: int, render: Callable, caption: str):
    """One 256-colour palette (a PIL "P" image) for every frame of a GIF.

    The role and team colours are kept exactly; the rest come from a median cut over sample
    frames (start, first track, evasions, end). Per-frame palettes drop rare colours (a short
    green track turns grey) and flicker.
    """
    from PIL import Image, ImageColor

    last = traj.steps(episode) - 1
    ks = sorted({0, first_tracked_step(traj, episode) or 0, *evasion_moments(traj, episode)})
    samples = [render(k, "") for k in ks] + [render(last, caption)]
    attackers = ATTACKER_COLORS[: traj["att_pos"].shape[2]]  # the colours of those drawn
    names = {*ROLE_COLORS.values(), *attackers, "#ffffff", DEFENDER_COLOR, CELL_EDGE}
    exact = [v for c in sorted(names) for v in ImageColor.getrgb(c)]
    cut = Image.fromarray(np.concatenate(samples)).quantize(256 - len(names))
    flat = exact + cut.getpalette()[: 768 - len(exact)]
    palette = Image.new("P", (1, 1))
    palette.putpalette(flat + [0] * (768 - len(flat)))
    return palette


@contextmanager
def _writer(path: Path, fps: float, palette=None) -> Iterator[Callable[[np.ndarray], None]]:
    """A frame sink: GIF through imageio's pillow plugin (frames mapped to ``palette``, a
    PIL "P" image), MP4 (H.264) through imageio-ffmpeg."""
    import imageio.v2 as iio2
    import imageio.v3 as iio
    from PIL import Image

    suffix = path.suffix.lower()
    if suffix == ".gif":
        colours = bytes(palette.getpalette()[:768])

        def write_gif(frame: np.ndarray) -> None:
            index = Image.fromarray(frame).quantize(palette=palette, dither=Image.Dither.NONE)
            # palette indices (1 byte a pixel) and one global palette (pillow's GIF option)
            f.write(
                np.asarray(index),
                duration=1000.0 / fps,
                loop=0,
                palette=colours,
                comment=signature(COMMAND),
            )

        with iio.imopen(path, "w", plugin="pillow", extension=".gif") as f:
            yield write_gif
    elif suffix == ".mp4":
        w = iio2.get_writer(
            path, format="FFMPEG", mode="I", fps=fps, codec="libx264",
            pixelformat="yuv420p", macro_block_size=1, quality=7,
            output_params=["-metadata", f"comment={signature(COMMAND)}"],
        )  # fmt: skip
        try:
            yield w.append_data
        finally:
            w.close()
    else:
        raise OutputError(f"--out {path}: unknown format '{path.suffix}'; use .gif or .mp4")
