"""``uavintercept replay``: recorded episodes as one self-contained HTML page."""

from pathlib import Path
from typing import Annotated

import typer

from uavintercept.cli import app
from uavintercept.cli.errors import user_errors


@app.command()
@user_errors
def replay(
    results_dir: Annotated[Path, typer.Argument(help="a directory written by uavintercept run")],
    episode: Annotated[
        list[int] | None,
        typer.Option(
            help="recorded episode to include; repeat for several (default: all, up to 10)"
        ),
    ] = None,
    out: Annotated[Path, typer.Option(help="the page, .html")] = Path("replay.html"),
    force: Annotated[
        bool, typer.Option(help="overwrite --out even if uavintercept replay did not write it")
    ] = False,
) -> None:
    """Write recorded episodes as one HTML page that plays offline in a browser.

    The page holds its data, script and style: open it from the disk, or send it. It plays,
    pauses and steps through each episode, with every agent's role, fan and track, the
    attacker's Voronoi cell, its velocity-obstacle cones while it evades, the search division
    and a timeline of the events.
    """
    from uavintercept.cli.display import console
    from uavintercept.viz.replay import write_replay

    path = write_replay(results_dir, out, episodes=episode, force=force)
    size_kb = path.stat().st_size / 1024
    console.print(f"wrote [bold]{path}[/] ({size_kb:.0f} KB)", highlight=False)
