"""``uavintercept sweep``, ``sweep-plot`` and ``sweep-schema``: studies over many cells, on
this machine's cores or a Dask cluster (docs/sweeps.md)."""

import json
import sys
from pathlib import Path
from typing import Annotated

import typer

from uavintercept.cli import app
from uavintercept.cli.errors import user_errors


@app.command()
@user_errors
def sweep(
    file: Annotated[Path, typer.Argument(help="sweep file (TOML; see docs/sweeps.md)")],
    out: Annotated[
        Path | None, typer.Option(help="sweep directory (default results/<file>)")
    ] = None,
    workers: Annotated[
        int | None,
        typer.Option(min=1, help="local worker processes (default: one per core; 1: in-process)"),
    ] = None,
    scheduler: Annotated[
        str | None, typer.Option(help="address of a running Dask scheduler, e.g. tcp://host:8786")
    ] = None,
    force: Annotated[
        bool, typer.Option(help="start afresh over another sweep; rerun damaged task files")
    ] = False,
    figures: Annotated[bool, typer.Option(help="draw figures/ at the end")] = True,
) -> None:
    """Run (or resume) a sweep: every cell of a grid or sample, in tasks on Dask."""
    from uavintercept.cli.display import console, err_console
    from uavintercept.experiments.sweep import run_sweep
    from uavintercept.experiments.sweep.engines import Engine
    from uavintercept.records.output import default_out

    out = out or default_out(file.stem)
    engine = Engine(workers=workers, scheduler=scheduler)
    bar = SweepBar(file.stem[:16], err_console, f"{file}: {engine.describe()}")
    try:
        res = run_sweep(
            file,
            out=out,
            workers=workers,
            scheduler=scheduler,
            force=force,
            figures=figures,
            on_progress=bar,
        )
    finally:
        bar.close()
    d = res.design
    console.print(
        f"{len(d.cells)} cells x {d.sweep.episodes} episodes"
        + (f" x {len(d.arms)} arms" if len(d.arms) > 1 else "")
        + f": {res.tasks_run} tasks run, {res.tasks_skipped} already done, {res.wall_s:.1f} s",
        highlight=False,
    )
    if len(res.cells) <= 24:
        console.print(cells_table(res.cells, [a.key for a in d.axes]))
    names = ", ".join(p.name for p in res.figures)
    console.print(
        f"wrote {out}: cells.parquet, episodes/, sweep.toml, scenario.toml"
        + (f", figures/ ({names})" if names else ""),
        highlight=False,
    )


@app.command("sweep-plot")
@user_errors
def sweep_plot(
    directory: Annotated[Path, typer.Argument(help="a finished sweep's directory")],
) -> None:
    """Redraw a sweep's figures from its tables."""
    from uavintercept.experiments.sweep.figures import draw_figures

    for path in draw_figures(directory):
        print(path)


@app.command("sweep-schema")
def sweep_schema() -> None:
    """Print the JSON schema of sweep files."""
    from uavintercept.experiments.sweep.model import SweepFile

    sys.stdout.write(json.dumps(SweepFile.model_json_schema(), indent=2) + "\n")


class SweepBar:
    """A rich progress bar of a sweep: tasks and episodes done, episodes per second, time left."""

    def __init__(self, label: str, console, heading: str) -> None:
        from rich.progress import (
            BarColumn,
            Progress,
            TextColumn,
            TimeElapsedColumn,
            TimeRemainingColumn,
        )

        self.bar = Progress(
            TextColumn("{task.description}"),
            BarColumn(bar_width=16),
            TextColumn(
                "{task.fields[tasks]} tasks, {task.completed:.0f}/{task.total:.0f} episodes"
            ),
            TextColumn("{task.fields[rate]}"),
            TimeElapsedColumn(),
            TextColumn("eta"),
            TimeRemainingColumn(),
            console=console,
            transient=False,
        )
        self.label, self.console, self.heading = label, console, heading
        self.task = None

    def __call__(self, p) -> None:
        tasks = f"{p.tasks_done}/{p.tasks_total}"
        if self.task is None:  # (once the file is valid and the engine has started)
            self.console.print(self.heading, highlight=False)
            self.bar.start()
            self.task = self.bar.add_task(
                self.label, total=p.episodes_total, completed=p.episodes_done, tasks=tasks, rate=""
            )
            return
        self.bar.update(self.task, completed=p.episodes_done, tasks=tasks)
        speed = self.bar.tasks[0].speed
        if speed:
            self.bar.update(self.task, rate=f"{speed:.3g}/s")

    def close(self) -> None:
        if self.task is not None:
            self.bar.stop()


def cells_table(cells, keys: list[str]):
    """The cells with their capture shares (and Delta T), as a rich table (small sweeps)."""
    from rich.table import Table

    suffixes = [c.removeprefix("episodes") for c in cells.columns if c.startswith("episodes")]
    t = Table(header_style="bold")
    for key in keys:
        t.add_column(key.rsplit(".", 1)[-1])
    for sfx in suffixes:
        t.add_column(f"captured{sfx.replace('_', ' ')} [95%]", justify="right")
    if len(suffixes) > 1:
        t.add_column("median dT (s)", justify="right")
    else:
        t.add_column("median T (s)", justify="right")
    for _, row in cells.iterrows():
        values = [_fmt(row[k]) for k in keys]
        for sfx in suffixes:
            share, lo, hi = (row[f"capture_share{s}{sfx}"] for s in ("", "_lo", "_hi"))
            values.append(f"{share:.2f} [{lo:.2f}, {hi:.2f}]")
        column = "delta_t_median_s" if len(suffixes) > 1 else "interception_time_median_s"
        values.append(_fmt(row[column]))
        t.add_row(*values)
    return t


def _fmt(v) -> str:
    return f"{v:.4g}" if isinstance(v, float) else str(v)
