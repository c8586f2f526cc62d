"""``uavintercept animate``: one recorded episode as a GIF or MP4."""

from pathlib import Path
from typing import Annotated

import typer

from uavintercept.cli import app
from uavintercept.cli.errors import user_errors


@app.command()
@user_errors
def animate(
    results_dir: Annotated[Path, typer.Argument(help="a directory written by `run`")],
    episode: Annotated[int, typer.Option(help="recorded episode to render")] = 0,
    out: Annotated[Path, typer.Option(help="output .gif or .mp4")] = Path("episode.gif"),
    fps: Annotated[int, typer.Option(help="frames per second")] = 20,
    duration: Annotated[float | None, typer.Option(help="length of the clip, s")] = None,
    step_stride: Annotated[int | None, typer.Option(help="simulation steps per frame")] = None,
    dpi: Annotated[int, typer.Option(help="resolution")] = 100,
) -> None:
    """Render one recorded episode to a GIF or MP4, without a display."""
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
        )
    finally:
        progress.close()
    console.print(f"wrote [bold]{path}[/]", highlight=False)
