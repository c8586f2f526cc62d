"""Tasks: (cell, arm, block of episodes), what a worker runs for one, and where it is kept.

Episode k of a cell keeps its own generator, ``SeedSequence([cell_seed, k])``, whatever the
cutting: a task runs ``simulate(scenario, episodes=count, first_episode=first,
total_episodes=cell_episodes, seed=cell_seed, record=0)``, so its rows are those of the whole
cell run at once (``total_episodes`` keeps the bearing stratification of SPEC 6(c)-1 over
the cell). A finished task is one Parquet file of the episode dataset,
``episodes/cell=<index>/<arm>-<first episode, 6 digits>.parquet``, written under a hidden
name and renamed into place (atomic on POSIX), so a file that exists is complete. Each carries
its identity (the sweep's key, cell, arm, episode range, version) and a checksum of its rows
(``records.integrity``); a resume verifies every task file before running anything, and
refuses by name a file that is truncated, altered or of another sweep, and any other file in
``episodes/`` (``force``: deleted, and the task run again).
"""

from __future__ import annotations

import os
import warnings
from dataclasses import dataclass
from pathlib import Path

import pandas as pd

from uavintercept.config.scenario import Scenario
from uavintercept.errors import DamagedFileError
from uavintercept.experiments.sweep.design import Design
from uavintercept.files import is_temporary
from uavintercept.records.integrity import identity_of, read_table, write_table
from uavintercept.records.output import remove_path

EPISODES_DIR = "episodes"


@dataclass(frozen=True)
class Task:
    """One block of one cell in one arm."""

    cell: int
    arm: str
    first: int  # the block's first episode (of the cell)
    count: int  # episodes in the block

    @property
    def relpath(self) -> str:
        """The task's file inside the sweep directory."""
        return f"{EPISODES_DIR}/cell={self.cell}/{self.arm}-{self.first:06d}.parquet"

    @property
    def key(self) -> str:
        """A name for the task, unique within its sweep (Dask's task key)."""
        return f"cell{self.cell}-{self.arm}-{self.first}"


@dataclass(frozen=True)
class Job:
    """What a worker needs to run a task: the task, the arm's scenario and the cell's seed."""

    task: Task
    scenario: Scenario
    seed: int
    cell_episodes: int
    numba_threads: int | None  # None: the process's default (in-process runs)


def plan(design: Design) -> list[Task]:
    """Every task of the design, cell by cell; within a cell block by block, both arms of a
    block next to each other."""
    n, block = design.sweep.episodes, design.sweep.block_size()
    return [
        Task(cell.index, arm, first, min(block, n - first))
        for cell in design.cells
        for first in range(0, n, block)
        for arm in design.arms
    ]


def job_for(design: Design, task: Task, numba_threads: int | None) -> Job:
    """The job of ``task``."""
    cell = design.cells[task.cell]
    scenario = dict(cell.arms)[task.arm]
    return Job(task, scenario, cell.seed, design.sweep.episodes, numba_threads)


def run_job(job: Job) -> tuple[pd.DataFrame, int]:
    """Run one task (on a worker): the episodes table of its block, with the arm's name, and
    the agent-steps it played.

    The kernel plays on ``job.numba_threads`` threads of this worker thread (one, under
    Dask: each worker thread is one core's worth of work); the count changes no number.
    Validation warnings were reported when the design was expanded, so they are not
    repeated from every task.
    """
    import numba

    from uavintercept.game.simulate import simulate

    previous = numba.get_num_threads()
    if job.numba_threads is not None:
        numba.set_num_threads(min(job.numba_threads, numba.config.NUMBA_NUM_THREADS))
    try:
        with warnings.catch_warnings():
            warnings.simplefilter("ignore", UserWarning)
            res = simulate(
                job.scenario,
                episodes=job.task.count,
                first_episode=job.task.first,
                total_episodes=job.cell_episodes,
                seed=job.seed,
                record=0,
            )
    finally:
        numba.set_num_threads(previous)
    return res.episodes.assign(arm=job.task.arm), int(res.agent_steps)


TASK_FORMAT = "uavintercept-sweep-task"


def task_identity(sweep_key: str, task: Task) -> dict:
    """What identifies a task's file: the sweep (``outputs.key_prefix`` of its manifest), the
    cell, the arm and the episode range."""
    return identity_of(
        format=TASK_FORMAT,
        sweep=sweep_key,
        cell=task.cell,
        arm=task.arm,
        first_episode=task.first,
        episodes=task.count,
    )


def write_task(out: Path, task: Task, table: pd.DataFrame, sweep_key: str) -> None:
    """Write a finished task's table atomically (a hidden file, then a rename), with its
    identity and checksum."""
    path = Path(out) / task.relpath
    path.parent.mkdir(parents=True, exist_ok=True)
    write_table(table, path, task_identity(sweep_key, task))


def finished(out: Path, tasks: list[Task], sweep_key: str, force: bool = False) -> set[Task]:
    """The tasks whose files are already in ``out``, each verified (a rerun skips them).

    Raises:
        DamagedFileError: a task file that is truncated, altered, of another sweep or of other
            episodes, or a file in ``episodes/`` that is no task of this sweep (with
            ``force``: deleted instead, and its task run again).
    """
    root = Path(out) / EPISODES_DIR
    expected = {t.relpath: t for t in tasks}
    if root.exists() and not root.is_dir():
        if not force:
            raise DamagedFileError(f"{root}: not a directory; delete it or rerun with --force")
        remove_path(root)
    for path in sorted(root.glob("*/*")) + sorted(p for p in root.glob("*") if p.is_file()):
        rel = path.relative_to(out).as_posix()
        if rel in expected or is_temporary(path.name):
            continue
        if not force:
            raise DamagedFileError(
                f"{path}: not a task of this sweep (its tasks are "
                "episodes/cell=<k>/<arm>-<first episode>.parquet); delete it or rerun with --force"
            )
        remove_path(path)
    done = set()
    for rel, task in expected.items():
        path = Path(out) / rel
        if not os.path.lexists(path):
            continue
        try:
            table = read_table(path, task_identity(sweep_key, task))
            if table["episode"].tolist() != list(range(task.first, task.first + task.count)):
                raise DamagedFileError(f"{path}: does not hold the episodes of its name; "
                                       "delete it or rerun with --force")  # fmt: skip
        except DamagedFileError:
            if not force:
                raise
            remove_path(path)
            continue
        done.add(task)
    return done


def read_cell(out: Path, cell: int) -> pd.DataFrame:
    """Every finished episode of one cell, sorted by arm and episode."""
    files = sorted((Path(out) / EPISODES_DIR / f"cell={cell}").glob("[!.]*.parquet"))
    table = pd.concat([pd.read_parquet(f) for f in files], ignore_index=True)
    return table.sort_values(["arm", "episode"], kind="stable").reset_index(drop=True)


def remove_stale(out: Path) -> None:
    """Delete the hidden half-written files a killed client left (once every task is done)."""
    for tmp in (Path(out) / EPISODES_DIR).glob("*/.*"):
        if is_temporary(tmp.name):
            tmp.unlink(missing_ok=True)
