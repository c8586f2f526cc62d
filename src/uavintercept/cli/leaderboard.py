"""``uavintercept leaderboard``: score strategies on a standard suite (docs/leaderboard.md)."""

from pathlib import Path
from typing import Annotated

import typer

from uavintercept.cli import app
from uavintercept.cli.errors import user_errors


def _names(text: str | None) -> list[str] | None:
    return None if text is None else [n.strip() for n in text.split(",")]


STANDARD = "standard-v2"  # experiments.leaderboard.STANDARD (here as text: --help stays light)


@app.command()
@user_errors
def leaderboard(
    out: Annotated[Path, typer.Option(help="the leaderboard's directory")],
    suite: Annotated[str, typer.Option(help="the suite (standard-v2, or standard-v1)")] = STANDARD,
    defenders: Annotated[
        str | None,
        typer.Option(help="defender entries, comma-separated: names, plug-ins, learned:PATH"),
    ] = None,
    attackers: Annotated[
        str | None,
        typer.Option(help="attacker entries (scored on the attackers' mirror of the suite)"),
    ] = None,
    tasks: Annotated[str | None, typer.Option(help="only these tasks, comma-separated")] = None,
    episodes: Annotated[
        int | None,
        typer.Option(min=1, max=1_000_000, help="episodes per task (default: the suite's)"),
    ] = None,
    workers: Annotated[
        int | None,
        typer.Option(min=1, help="local worker processes (default: one per core; 1: in-process)"),
    ] = None,
    scheduler: Annotated[
        str | None, typer.Option(help="address of a running Dask scheduler, e.g. tcp://host:8786")
    ] = None,
    force: Annotated[
        bool, typer.Option(help="start afresh over another leaderboard; rerun damaged blocks")
    ] = False,
) -> None:
    """Play every entry on every task of a suite and write leaderboard.json, .md and .html.

    With neither --defenders nor --attackers, the suite's built-in defences play. Rerunning
    the same command resumes: finished blocks are kept.
    """
    from uavintercept.cli.display import console, err_console
    from uavintercept.cli.sweep import SweepBar
    from uavintercept.experiments.leaderboard import load_suite, make_plan, play, write_board
    from uavintercept.experiments.sweep.engines import Engine

    if defenders is not None and attackers is not None:
        from uavintercept.experiments.leaderboard import SuiteError

        raise SuiteError("--defenders and --attackers: give one (each side is its own board)")
    side = "attackers" if attackers is not None else "defenders"
    loaded = load_suite(suite)
    plan = make_plan(loaded, side, _names(attackers if attackers is not None else defenders),
                     _names(tasks), episodes)  # fmt: skip
    engine = Engine(workers=workers, scheduler=scheduler)
    bar = SweepBar(suite[:16], err_console, f"{suite} ({side}): {engine.describe()}")
    try:
        done = play(plan, out=out, workers=workers, scheduler=scheduler, force=force,
                    on_progress=bar)  # fmt: skip
    finally:
        bar.close()
    board = write_board(plan, Path(out))
    console.print(
        f"{len(plan.cells)} cells: {done.blocks_run} blocks run, {done.blocks_skipped} already "
        f"done, {done.wall_s:.1f} s",
        highlight=False,
    )
    for r in board["ranking"]:
        console.print(
            f"{r['rank']:>3} {r['entry']:<28} {100 * r['mean_score']:5.1f} "
            f"[{100 * r['mean_score_lo']:.1f}, {100 * r['mean_score_hi']:.1f}] "
            f"({r['tasks_played']} tasks){'  overlaps next' if r['overlaps_next'] else ''}",
            highlight=False,
            markup=False,
        )
    console.print(f"wrote {out}: leaderboard.json, leaderboard.md, leaderboard.html, episodes/",
                  highlight=False, markup=False)  # fmt: skip
