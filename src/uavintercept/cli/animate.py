"""``uavintercept animate``: one recorded episode as a GIF or MP4."""

from pathlib import Path
from typing import Annotated

import typer

from uavintercept.cli import app
from uavintercept.cli.errors import user_errors


@app.command()
@user_errors
def animate(
    results_dir: Annotated[Path, typer.Argument(help="a directory written by uavintercept run")],
    episode: Annotated[int, typer.Option(help="episode to render (one that was recorded)")] = 0,
    out: Annotated[Path, typer.Option(help="output .gif or .mp4")] = Path("episode.gif"),
    fps: Annotated[int, typer.Option(help="frames per second")] = 20,
    duration: Annotated[
        float | None, typer.Option(help="length of the clip, s (default: set by the stride)")
    ] = None,
    step_stride: Annotated[
        int | None,
        typer.Option(help="simulation steps per frame (default: the smallest giving <= 300)"),
    ] = None,
    dpi: Annotated[int, typer.Option(help="pixels per inch of the 10.4 x 8 in frame")] = 100,
    force: Annotated[
        bool, typer.Option(help="overwrite --out even if uavintercept animate did not write it")
    ] = False,
) -> None:
    """Render one recorded episode as a GIF or MP4.

    Reads RESULTS_DIR/trajectories/ (written by run for its recorded episodes; see run's
    --record) and draws every frame without a display. Needs imageio, and imageio-ffmpeg for
    MP4: pip install 'uavintercept[anim]'.
    """
    from uavintercept.cli.display import LazyProgress, console
    from uavintercept.viz.animation import animate as render

    progress = LazyProgress(f"rendering {out.name}", delay_s=0.0)
    try:
        path = render(
            results_dir,
            episode,
            out,
            fps=fps,
            duration_s=duration,
            step_stride=step_stride,
            dpi=dpi,
            on_frame=progress,
            force=force,
        )
    finally:
        progress.close()
    console.print(f"wrote {path}", markup=False, highlight=False)
