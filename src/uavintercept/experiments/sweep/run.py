"""``run_sweep``: expand a sweep file, run (or resume) its tasks on an engine, write the tables.

Every task that finishes is written at once (``tasks.write_task``); a rerun into the same
directory runs only the tasks whose files are missing, and the final tables do not depend on
which tasks ran when, nor where. ``cells.parquet`` and the figures are written once every
task has finished.
"""

from __future__ import annotations

import time
from collections.abc import Callable
from dataclasses import dataclass
from pathlib import Path

import pandas as pd
import tomli_w

from uavintercept.experiments.sweep import size
from uavintercept.experiments.sweep.design import Design, expand, resolve_base
from uavintercept.experiments.sweep.engines import Engine, started
from uavintercept.experiments.sweep.model import SweepFile, read_sweep
from uavintercept.experiments.sweep.outputs import (
    KIND,
    SWEEP_FILES,
    key_prefix,
    manifest,
    prepare,
    write_cells,
)
from uavintercept.experiments.sweep.tasks import (
    EPISODES_DIR,
    Job,
    Task,
    finished,
    job_for,
    plan,
    remove_stale,
    write_task,
)
from uavintercept.records.output import check_output_dir


@dataclass(frozen=True)
class SweepProgress:
    """Where a sweep stands (handed to ``on_progress`` after each task)."""

    tasks_done: int
    tasks_total: int
    episodes_done: int
    episodes_total: int
    tasks_skipped: int  # finished by an earlier run of the same sweep
    last_cell: int | None  # the cell of the task that just finished (None: the start)


@dataclass
class SweepResults:
    """A finished sweep: the cells table and where everything was written."""

    cells: pd.DataFrame
    out: Path
    design: Design
    tasks_run: int
    tasks_skipped: int
    agent_steps: int  # agent-steps played by this call's tasks
    wall_s: float  # this call's time, from expansion to the last file
    figures: list[Path]

    def episodes(self) -> pd.DataFrame:
        """Every episode of the sweep (``cell`` from the dataset's partitioning)."""
        table = pd.read_parquet(self.out / EPISODES_DIR)
        table["cell"] = table["cell"].astype("int64")
        return table.sort_values(["cell", "arm", "episode"], kind="stable").reset_index(drop=True)


class Tally:
    """Writes each finished task and counts what is done (``on_progress`` after each)."""

    def __init__(
        self, out: Path, tasks: list[Task], skipped: set[Task], on_progress, sweep_key: str
    ) -> None:
        self.out, self.skipped, self.on_progress = out, skipped, on_progress
        self.sweep_key = sweep_key
        self.tasks_total, self.episodes_total = len(tasks), sum(t.count for t in tasks)
        self.tasks_done, self.episodes_done = len(skipped), sum(t.count for t in skipped)
        self.agent_steps = 0
        self.report(None)

    def record(self, job: Job, table: pd.DataFrame, agent_steps: int) -> None:
        """A task's result: its file first, then the counts."""
        write_task(self.out, job.task, table, self.sweep_key)
        self.tasks_done += 1
        self.episodes_done += job.task.count
        self.agent_steps += agent_steps
        self.report(job.task.cell)

    def report(self, cell: int | None) -> None:
        if self.on_progress is not None:
            self.on_progress(
                SweepProgress(
                    self.tasks_done,
                    self.tasks_total,
                    self.episodes_done,
                    self.episodes_total,
                    len(self.skipped),
                    cell,
                )
            )


def load_design(sweep: str | Path | SweepFile) -> tuple[Design, str]:
    """The expanded, validated design of a sweep file (or model), and the file's text."""
    if isinstance(sweep, SweepFile):
        text, source, where = (
            tomli_w.dumps(sweep.model_dump(mode="json", exclude_none=True)),
            "<sweep>",
            None,
        )
        model = sweep
    else:
        model, text = read_sweep(sweep)
        source, where = str(sweep), Path(sweep)
    base = resolve_base(model.sweep.scenario, where)
    return expand(model.sweep, base, source), text


def run_sweep(
    sweep: str | Path | SweepFile,
    *,
    out: str | Path,
    workers: int | None = None,
    scheduler: str | None = None,
    force: bool = False,
    figures: bool = True,
    on_progress: Callable[[SweepProgress], None] | None = None,
) -> SweepResults:
    """Run (or resume) a sweep and write its directory.

    Args:
        sweep: a sweep file's path, or a ``SweepFile`` (its scenario path taken from the
            current directory).
        out: the sweep directory (new, empty, or holding this same sweep to resume).
        workers: local worker processes (default one per core); 1 runs in this process.
        scheduler: the address of a running Dask scheduler to use instead.
        force: start afresh in a directory that holds another sweep, and run again a task
            whose file is damaged or foreign (without it, both are refused by name).
        figures: draw ``figures/`` at the end.
        on_progress: called after each task (and once at the start); changes no number.

    Returns:
        SweepResults; ``out`` then holds ``cells.parquet``, ``episodes/``, ``sweep.toml``,
        ``scenario.toml``, ``sweep.json`` and ``figures/``.

    Raises:
        SweepError: a bad sweep file or an invalid cell (before anything runs).
        OutputError: ``out`` cannot be used.
    """
    began = time.perf_counter()
    engine = Engine(workers=workers, scheduler=scheduler)
    design, text = load_design(sweep)
    size.warn_if_large(design)
    out = Path(out)
    tasks = plan(design)
    man = manifest(design, len(tasks))
    check_output_dir(out, KIND, SWEEP_FILES)  # refused before a cluster is started for nothing
    with started(engine) as execute:
        prepare(out, man, text, design, force)
        key = key_prefix(man)
        tally = Tally(out, tasks, finished(out, tasks, key, force), on_progress, key)
        threads = None if engine.in_process else 1
        jobs = (job_for(design, t, threads) for t in tasks if t not in tally.skipped)
        execute(jobs, key_prefix=key_prefix(man), on_result=tally.record)
    remove_stale(out)
    cells = write_cells(out, design, man)
    drawn = []
    if figures:
        from uavintercept.experiments.sweep.figures import draw_figures

        drawn = draw_figures(out)
    return SweepResults(
        cells,
        out,
        design,
        tally.tasks_done - len(tally.skipped),
        len(tally.skipped),
        tally.agent_steps,
        time.perf_counter() - began,
        drawn,
    )
