"""``uavintercept calibrate``: a joint calibration against the study's figures (Optuna)."""

from __future__ import annotations

import json
import time
import warnings
from pathlib import Path
from typing import Annotated

import typer

from uavintercept.cli import app
from uavintercept.cli.errors import out as write_out
from uavintercept.cli.errors import user_errors
from uavintercept.config.limits import MAX_TRIALS


@app.command()
@user_errors
def calibrate(
    file: Annotated[Path | None, typer.Argument(help="calibration TOML file")] = None,
    trials: Annotated[
        int | None,
        typer.Option(min=1, max=MAX_TRIALS, help="finished trials the study should hold"),
    ] = None,
    out: Annotated[
        Path | None, typer.Option(help="calibration directory [default: results/calibrate-NAME]")
    ] = None,
    search_only: Annotated[
        bool, typer.Option(help="only add trials (an extra worker on the same --out)")
    ] = False,
    force: Annotated[bool, typer.Option(help="start afresh over another file's study")] = False,
    check: Annotated[bool, typer.Option(help="only validate the file")] = False,
    schema: Annotated[bool, typer.Option(help="print the calibration file's JSON schema")] = False,
) -> None:
    """Search scenario settings jointly for the study's figures (resumable; docs/calibration.md)."""
    from uavintercept.experiments.calibrate.model import CalibrationError, load_calibration

    if schema:
        from uavintercept.experiments.calibrate.model import schema as file_schema

        write_out(json.dumps(file_schema(), indent=2) + "\n")
        return
    if file is None:
        raise CalibrationError(
            "calibrate: give a calibration file (e.g. examples/calibrate-study.toml)"
        )
    with warnings.catch_warnings():
        if not check:  # (the run loads it again, and warns then: once)
            warnings.simplefilter("ignore", UserWarning)
        cal, mc, _ = load_calibration(file)
    n = trials or cal.budget.trials
    if check:
        from uavintercept.experiments.calibrate.size import check_size

        bound = check_size(cal, n, mc, str(file))
        write_out(
            f"ok: {file} ({cal.name}: {len(cal.target)} targets, {len(cal.param)} parameters; "
            f"{n:,} trials, up to {bound:,} episodes)\n"
        )
        return
    from uavintercept.cli.display import console, err_console
    from uavintercept.experiments.calibrate.runner import calibrate as run_calibration

    out = out or Path("results") / f"calibrate-{cal.name}"
    command = f"uavintercept calibrate {file} --trials {n} --out {out}"

    def on_trial(trial, done: int) -> None:
        state = trial.state.name.lower()
        steps = max(trial.intermediate_values, default=None)
        value = trial.value if trial.value is not None else trial.intermediate_values.get(steps)
        shown = "invalid" if "invalid" in trial.user_attrs else f"{state} at {steps} pairs"
        dist = "" if value is None else f", distance {value:.3f}"
        err_console.print(f"[dim]trial {trial.number} ({done}/{n}): {shown}{dist}[/]")

    started = time.perf_counter()
    path = run_calibration(
        file,
        out=out,
        trials=n,
        search_only=search_only,
        force=force,
        command=command,
        on_trial=on_trial,
        on_progress=lambda msg: err_console.print(f"[dim]{msg}[/]"),
    )
    wall = time.perf_counter() - started
    if path is None:
        console.print(f"added trials to {out / 'study.db'} in {wall:.1f} s", highlight=False)
        return
    console.print(best_table(json.loads(path.read_text())))
    console.print(
        f"wrote {path} and {out / 'seed-calibrated.toml'} in {wall:.1f} s", highlight=False
    )


def best_table(data: dict):
    """The re-evaluated best trials: mean distance and each target's mean statistic."""
    from rich.table import Table

    targets = data["targets"]
    t = Table(title=f"{data['name']}: best trials, {data['budget']['final_pairs']} pairs x "
              f"seeds {data['budget']['final_seeds']}", header_style="bold")  # fmt: skip
    t.add_column("trial", justify="right")
    t.add_column("distance", justify="right")
    for target in targets:
        t.add_column(f"{target['name']} (study {target['study']:.4g})", justify="right")
    for row in data["best"]:
        cells = [f"{row['spread'][x['statistic']]['mean']:.4g}" for x in targets]
        t.add_row(str(row["trial"]), f"{row['mean_distance']:.3f}", *cells)
    return t
