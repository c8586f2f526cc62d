"""``uavintercept experiment`` and ``uavintercept reproduce``: paired Monte Carlo designs."""

import time
from pathlib import Path
from typing import Annotated

import typer

from uavintercept.cli import app
from uavintercept.cli.errors import user_errors
from uavintercept.config.limits import MAX_EPISODES, SEED_BOUND
from uavintercept.defaults import ATTACKER_STRATEGIES, DEFAULT_CHUNK, DEFENDER_STRATEGIES


@app.command()
@user_errors
def experiment(
    scenario: Annotated[str, typer.Argument(help="preset name or TOML file")],
    paired: Annotated[
        str, typer.Option(help="paired design: evasion (the attacker evades, or not)")
    ] = "evasion",
    episodes: Annotated[
        int | None,
        typer.Option(
            min=1, max=MAX_EPISODES, help="pairs (default: the scenario's experiment.pairs)"
        ),
    ] = None,
    seed: Annotated[
        int | None,
        typer.Option(
            min=0,
            max=SEED_BOUND - 1,
            help="design seed (default: the scenario's experiment.seed, not its seed)",
        ),
    ] = None,
    chunk_size: Annotated[
        int, typer.Option(min=1, max=MAX_EPISODES, help="episodes per chunk file")
    ] = DEFAULT_CHUNK,
    out: Annotated[
        Path | None,
        typer.Option(help="experiment directory (default: results/<scenario name>-<design>)"),
    ] = None,
    force: Annotated[
        bool, typer.Option(help="start afresh over another experiment; recompute damaged chunks")
    ] = False,
    attacker: Annotated[
        str | None,
        typer.Option(help="attacker strategy, one of: " + ", ".join(ATTACKER_STRATEGIES)),
    ] = None,
    defenders: Annotated[
        str | None,
        typer.Option(help="defender strategy, one of: " + ", ".join(DEFENDER_STRATEGIES)),
    ] = None,
) -> None:
    """Run or resume a paired Monte Carlo experiment.

    The evasion design plays every episode twice, with and without the attacker's evasion,
    from the same start; finished chunks are kept, so an interrupted experiment resumes. It
    prints the paired statistics (SPEC 6(c)-4) and writes episodes.parquet, pairs.parquet,
    statistics.json and chunks/ into OUT.
    """
    from uavintercept.cli.display import LazyProgress, console, err_console, paired_table
    from uavintercept.cli.load import load_with_strategies
    from uavintercept.experiments.paired import run_experiment
    from uavintercept.records.output import default_out

    sc = load_with_strategies(scenario, attacker, defenders)
    out = out or default_out(sc.name, paired)
    if seed is not None:
        said = f"design seed {seed} (--seed)"
    else:  # (the scenario's own seed is that of run: say which one is used)
        said = f"design seed {sc.experiment.seed} (the scenario's experiment.seed"
        said += f"; its seed = {sc.seed} is for `run`)" if sc.seed != sc.experiment.seed else ")"
    err_console.print(said, highlight=False, markup=False, soft_wrap=True)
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
        f"wrote {out}: episodes.parquet, pairs.parquet, statistics.json, chunks/",
        markup=False,
        highlight=False,
    )


@app.command()
@user_errors
def reproduce(
    episodes: Annotated[
        int, typer.Option(min=1, max=MAX_EPISODES, help="pairs of the Monte Carlo")
    ] = 330,
    out: Annotated[
        Path, typer.Option(help="report directory: reproduction.md, .json, figures/")
    ] = Path("docs"),
    work: Annotated[
        Path, typer.Option(help="directory of the experiments' tables (kept to resume)")
    ] = Path("results/reproduce"),
    variants: Annotated[
        str | None,
        typer.Option(help="comma-separated calibration variant names (default: all of them)"),
    ] = None,
    calibration_episodes: Annotated[
        int | None,
        typer.Option(
            min=1, max=MAX_EPISODES, help="pairs per calibration variant (default: --episodes)"
        ),
    ] = None,
    calibration: Annotated[
        Path | None,
        typer.Option(help="joint calibration data [default: OUT/calibration.json, if there]"),
    ] = None,
    force: Annotated[
        bool,
        typer.Option(
            help="redo experiments run with other settings; overwrite report files that "
            "uavintercept reproduce did not write"
        ),
    ] = False,
) -> None:
    """Reproduce the study's Section 4 into a report.

    Runs the Fig. 8 case, the paired Monte Carlo with and without evasion and the calibration
    variants, and writes OUT/reproduction.md (each figure beside the study's), its facts and
    settings as OUT/reproduction.json, and OUT/figures/. tests/test_report_is_current.py checks
    that the committed report is what this command produces.
    """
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
        on_progress=lambda msg: err_console.print(msg, style="dim", markup=False),
    )
    wall = time.perf_counter() - started
    console.print(f"wrote {report} and its figures in {wall:.1f} s", markup=False, highlight=False)
