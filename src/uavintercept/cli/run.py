"""``uavintercept run``: simulate a scenario and write its run directory."""

from pathlib import Path
from typing import Annotated

import typer

from uavintercept.cli import app
from uavintercept.cli.errors import user_errors
from uavintercept.defaults import DEFAULT_BATCH, DEFAULT_SCENARIO


@app.command()
@user_errors
def run(
    scenario: Annotated[str, typer.Argument(help="preset name or TOML file")] = DEFAULT_SCENARIO,
    episodes: Annotated[int, typer.Option(min=1, help="number of episodes")] = 1,
    seed: Annotated[int | None, typer.Option(help="run seed (default: the scenario's)")] = None,
    attacker: Annotated[str | None, typer.Option(help="attacker strategy name")] = None,
    defenders: Annotated[str | None, typer.Option(help="defender strategy name")] = None,
    record: Annotated[
        int | None, typer.Option(help="episodes whose trajectories are kept (streamed to disk)")
    ] = None,
    batch_size: Annotated[
        int, typer.Option(min=1, help="episodes simulated (and trajectories held) at once")
    ] = DEFAULT_BATCH,
    out: Annotated[Path | None, typer.Option(help="output directory")] = None,
) -> None:
    """Simulate a scenario and write its tables, summary, trajectories and snapshot.

    The recorded trajectories are streamed into the output directory chunk by chunk
    (``trajectories/``), so memory holds one chunk's recording at most. Everything is written
    into a hidden sibling directory that replaces ``out`` only when the run has finished.
    """
    from uavintercept.cli.display import LazyProgress, console, summary_table
    from uavintercept.config.scenario import load_scenario
    from uavintercept.game.simulate import simulate
    from uavintercept.records.output import listing, staged, write_files
    from uavintercept.records.store import TRAJECTORY_DIR

    sc = load_scenario(scenario)
    out = out or Path("results") / sc.name
    with staged(out) as tmp:
        progress = LazyProgress(f"{sc.name}")
        try:
            results = simulate(
                sc,
                episodes=episodes,
                seed=seed,
                attacker=attacker,
                defenders=defenders,
                record=record,
                batch_size=batch_size,
                on_step=progress,
                trajectories_to=tmp / TRAJECTORY_DIR,
            )
        finally:
            progress.close()
        write_files(results, tmp)
    files = listing(out)
    console.print(summary_table(results.summary()))
    console.print(
        f"wrote [bold]{out}[/]: " + ", ".join(p.name + "/" * p.is_dir() for p in files),
        highlight=False,
    )
