"""``uavintercept run``: simulate a scenario and write its run directory."""

import importlib
import threading
from pathlib import Path
from typing import Annotated

import typer

from uavintercept.cli import app
from uavintercept.cli.errors import user_errors
from uavintercept.config.limits import MAX_BATCH_SIZE, MAX_EPISODES, MAX_RECORD, SEED_BOUND
from uavintercept.defaults import (
    ATTACKER_STRATEGIES,
    DEFAULT_BATCH,
    DEFAULT_SCENARIO,
    DEFENDER_STRATEGIES,
    RECORD_ALL_UP_TO,
)

RECORD_HELP = (
    "episodes whose trajectories are kept: the first N (default: every episode of a run of "
    f"at most {RECORD_ALL_UP_TO}, else the first); 0 keeps none, and then no snapshot.png "
    "is drawn"
)


def compile_notice(sc) -> str | None:
    """What to say at once when the run's kernels have to be compiled first."""
    from uavintercept.compile.cache import cache_dir
    from uavintercept.config.params import GameParams
    from uavintercept.game.fused import needs_compiling
    from uavintercept.game.simulate import with_strategies

    _, d, a = with_strategies(sc)
    if not needs_compiling(d, a, GameParams.from_scenario(sc)):
        return None
    return (
        f"compiling the simulator for {sc.defenders.strategy} against {sc.attackers.strategy}: "
        f"once (under a minute on two cores); it is kept in {cache_dir()} for the next runs"
    )


@app.command()
@user_errors
def run(
    scenario: Annotated[str, typer.Argument(help="preset name or TOML file")] = DEFAULT_SCENARIO,
    episodes: Annotated[int, typer.Option(min=1, max=MAX_EPISODES, help="number of episodes")] = 1,
    seed: Annotated[
        int | None,
        typer.Option(min=0, max=SEED_BOUND - 1, help="run seed (default: the scenario's)"),
    ] = None,
    attacker: Annotated[
        str | None,
        typer.Option(help="attacker strategy, one of: " + ", ".join(ATTACKER_STRATEGIES)),
    ] = None,
    defenders: Annotated[
        str | None,
        typer.Option(help="defender strategy, one of: " + ", ".join(DEFENDER_STRATEGIES)),
    ] = None,
    record: Annotated[int | None, typer.Option(min=0, max=MAX_RECORD, help=RECORD_HELP)] = None,
    batch_size: Annotated[
        int,
        typer.Option(
            min=1, max=MAX_BATCH_SIZE, help="episodes simulated (and trajectories held) at once"
        ),
    ] = DEFAULT_BATCH,
    out: Annotated[
        Path | None, typer.Option(help="output directory (default: results/<scenario name>)")
    ] = None,
) -> None:
    """Simulate a scenario and write its run directory.

    Writes episodes.parquet, attackers.parquet, detections.parquet, summary.json and
    scenario.toml into OUT, and for the recorded episodes trajectories/ and snapshot.png (the
    first recorded episode). Trajectories are streamed to disk chunk by chunk, so memory holds
    one chunk's recording at most. Everything is written into a hidden sibling directory that
    replaces OUT only when the run has finished; an existing directory that uavintercept did
    not write is refused.
    """
    from uavintercept.cli.display import LazyProgress, console, summary_table
    from uavintercept.compile.cache import anything_compiled, cache_dir

    early = None
    if not anything_compiled():  # nothing compiled here yet: say so before the imports
        early = LazyProgress(
            str(scenario),
            notice=f"first run of this installation: compiling the simulator once (under a "
            f"minute on two cores); it is kept in {cache_dir()} for the next runs",
        )
        from uavintercept.compile.helper import start_early

        start_early()  # the helper's imports overlap the scenario's loading
        # the figure's imports overlap the compilation's LLVM work (which leaves the GIL)
        threading.Thread(target=importlib.import_module, args=("uavintercept.viz.snapshot",),
                         daemon=True).start()  # fmt: skip
    try:
        from uavintercept.cli.load import load_with_strategies
        from uavintercept.game.simulate import simulate
        from uavintercept.records.output import default_out, listing, staged
        from uavintercept.records.store import TRAJECTORY_DIR
        from uavintercept.run_files import write_files

        sc = load_with_strategies(scenario, attacker, defenders)
        out = out or default_out(sc.name)
    except BaseException:
        if early is not None:
            early.close()
        raise
    with staged(out) as tmp:
        progress = early or LazyProgress(f"{sc.name}", notice=compile_notice(sc))
        try:
            results = simulate(
                sc,
                episodes=episodes,
                seed=seed,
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
    names = ", ".join(p.name + "/" * p.is_dir() for p in files)
    console.print(f"wrote {out}: {names}", markup=False, highlight=False)
