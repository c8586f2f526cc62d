"""The command line: every command is a thin call into the library.

A user's mistake (a bad scenario, an unknown name, an unusable output directory) prints one
line ``error: ...`` and exits with status 2, never a traceback.
"""

from __future__ import annotations

import json
import sys
import time
import warnings
from functools import wraps
from pathlib import Path
from typing import Annotated

import typer
from rich.console import Console
from rich.table import Table

from uavintercept import __version__
from uavintercept.cli.display import LazyProgress, err_console, paired_table, summary_table
from uavintercept.config.scenario import Scenario, ScenarioError, load_scenario, preset_names
from uavintercept.experiments.paired import DEFAULT_CHUNK
from uavintercept.game.simulate import DEFAULT_BATCH, simulate
from uavintercept.records.output import OutputError, listing, staged, write_files
from uavintercept.records.store import TRAJECTORY_DIR

app = typer.Typer(
    add_completion=False,
    no_args_is_help=False,
    help="UAV swarm active interception: simulate, sweep, reproduce.",
)
scenario_app = typer.Typer(help="Inspect, validate and describe scenarios.")
app.add_typer(scenario_app, name="scenario")
console = Console()
DEFAULT_SCENARIO = "seed-fig8"


@app.callback()
def _setup() -> None:
    """UAV swarm active interception: simulate, sweep, reproduce."""
    warnings.formatwarning = lambda message, *args, **kwargs: f"warning: {message}\n"


def user_errors(func):
    """Turn a user's mistake into one clear line and exit status 2."""

    @wraps(func)
    def wrapper(*args, **kwargs):
        try:
            return func(*args, **kwargs)
        except (ScenarioError, OutputError) as err:
            err_console.print(f"[bold red]error:[/] {err}", highlight=False, soft_wrap=True)
            raise typer.Exit(2) from None

    return wrapper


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
    force: Annotated[bool, typer.Option(help="redo experiments run with other settings")] = False,
) -> None:
    """Reproduce the study: Fig. 8, the paired Monte Carlo, the calibration grid."""
    from uavintercept.experiments.reproduce import reproduce as run_reproduction

    names = [v.strip() for v in variants.split(",")] if variants else None
    started = time.perf_counter()
    report = run_reproduction(
        episodes=episodes,
        out=out,
        work=work,
        variants=names,
        calibration_episodes=calibration_episodes,
        force=force,
        on_progress=lambda msg: err_console.print(f"[dim]{msg}[/]"),
    )
    wall = time.perf_counter() - started
    console.print(f"wrote [bold]{report}[/] and its figures in {wall:.1f} s", highlight=False)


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


@app.command()
def strategies() -> None:
    """List the registered strategies, one line each."""
    from uavintercept.strategies import REGISTRY

    t = Table(show_header=True, header_style="bold")
    for col in ("name", "team", "what it does"):
        t.add_column(col)
    for name, info in sorted(REGISTRY.items(), key=lambda kv: (kv[1].team, kv[0])):
        t.add_row(name, info.team, info.summary)
    console.print(t)


@app.command()
def version() -> None:
    """Print the package version."""
    console.print(f"uavintercept {__version__}")


@scenario_app.command("show")
@user_errors
def scenario_show(name: Annotated[str, typer.Argument(help="preset name or TOML file")]) -> None:
    """Print a scenario as TOML, every default filled in."""
    sys.stdout.write(load_scenario(name).to_toml())


@scenario_app.command("validate")
@user_errors
def scenario_validate(name: Annotated[str, typer.Argument(help="preset or TOML file")]) -> None:
    """Check a scenario; print 'ok' or the first problem."""
    sc = load_scenario(name)
    from uavintercept.strategies import build_strategy

    build_strategy(sc.defenders.strategy, "defenders", sc)
    build_strategy(sc.attackers.strategy, "attackers", sc)
    console.print(f"ok: {sc.name} ({name})", highlight=False)


@scenario_app.command("schema")
def scenario_schema(
    name: Annotated[str | None, typer.Argument(help="ignored; the schema is the same")] = None,
) -> None:
    """Print the JSON schema of scenario files."""
    sys.stdout.write(json.dumps(Scenario.model_json_schema(), indent=2) + "\n")


@scenario_app.command("list")
def scenario_list() -> None:
    """List the built-in presets."""
    for name in preset_names():
        console.print(name)
