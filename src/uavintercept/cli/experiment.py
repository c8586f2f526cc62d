"""``uavintercept experiment`` and ``uavintercept reproduce``: paired Monte Carlo designs."""

from __future__ import annotations

import time
from pathlib import Path
from typing import Annotated

import typer

from uavintercept.cli import app
from uavintercept.cli.errors import user_errors
from uavintercept.defaults import DEFAULT_CHUNK


@app.command()
@user_errors
def experiment(
    scenario: Annotated[str, typer.Argument(help="preset name or TOML file")],
    paired: Annotated[str, typer.Option(help="paired design")] = "evasion",
    episodes: Annotated[int | None, typer.Option(min=1, help="pairs (default: scenario)")] = None,
    seed: Annotated[int | None, typer.Option(help="design seed (default: scenario)")] = None,
    chunk_size: Annotated[int, typer.Option(min=1, help="episodes per chunk file")] = DEFAULT_CHUNK,
    out: Annotated[Path | None, typer.Option(help="experiment directory")] = None,
    force: Annotated[bool, typer.Option(help="start afresh over another experiment")] = False,
    attacker: Annotated[str | None, typer.Option(help="attacker strategy name")] = None,
    defenders: Annotated[str | None, typer.Option(help="defender strategy name")] = None,
) -> None:
    """Run (or resume) a paired Monte Carlo experiment, e.g. evasion on versus off."""
    from uavintercept.cli.display import LazyProgress, console, paired_table
    from uavintercept.config.scenario import load_scenario
    from uavintercept.experiments.paired import run_experiment
    from uavintercept.game.simulate import with_strategies

    sc = with_strategies(load_scenario(scenario), attacker, defenders)
    out = out or Path("results") / f"{sc.name}-{paired}"
    progress = LazyProgress(f"{sc.name} {paired}", delay_s=0.0)
    try:
        res = run_experiment(
            sc,
            out=out,
            paired=paired,
            episodes=episodes,
            seed=seed,
            chunk_size=chunk_size,
            force=force,
            on_chunk=progress,
        )
    finally:
        progress.close()
    console.print(paired_table(res.statistics))
    console.print(
        f"wrote {out}: episodes.parquet, pairs.parquet, statistics.json, chunks/", highlight=False
    )


@app.command()
@user_errors
def reproduce(
    episodes: Annotated[int, typer.Option(min=1, help="pairs of the Monte Carlo")] = 330,
    out: Annotated[Path, typer.Option(help="report directory")] = Path("docs"),
    work: Annotated[Path, typer.Option(help="experiment tables")] = Path("results/reproduce"),
    variants: Annotated[str | None, typer.Option(help="comma-separated variant names")] = None,
    calibration_episodes: Annotated[int | None, typer.Option(min=1)] = None,
    calibration: Annotated[
        Path | None,
        typer.Option(help="joint calibration data [default: OUT/calibration.json, if there]"),
    ] = None,
    force: Annotated[bool, typer.Option(help="redo experiments run with other settings")] = False,
) -> None:
    """Reproduce the study: Fig. 8, the paired Monte Carlo, the calibration grid."""
    from uavintercept.cli.display import console, err_console
    from uavintercept.experiments.reproduce import reproduce as run_reproduction

    names = [v.strip() for v in variants.split(",")] if variants else None
    started = time.perf_counter()
    report = run_reproduction(
        episodes=episodes,
        out=out,
        work=work,
        variants=names,
        calibration_episodes=calibration_episodes,
        calibration=calibration,
        force=force,
        on_progress=lambda msg: err_console.print(f"[dim]{msg}[/]"),
    )
    wall = time.perf_counter() - started
    console.print(f"wrote [bold]{report}[/] and its figures in {wall:.1f} s", highlight=False)
