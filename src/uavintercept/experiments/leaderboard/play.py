"""Playing a suite: every entry on every task, on the sweep's engines, resumable like a sweep.

A **cell** is one (task, entry): the task's scenario with the entry on its side and the
task's opponent on the other, the task's episodes and seed. Every entry on a task plays the
same episodes (the task's seed: common random numbers, so entries differ only by how they
play). Cells are cut into blocks and run as the sweep's tasks (``experiments.sweep.tasks``:
``run_job`` on a worker, one Parquet file per block under ``episodes/``, each with its
identity and checksum), on the sweep's engines (``experiments.sweep.engines``: in-process,
a ``LocalCluster``, or a scheduler address). A rerun into the same directory verifies the
finished blocks and plays only the others.
"""

from __future__ import annotations

import hashlib
import json
import time
import warnings
from collections.abc import Callable
from dataclasses import dataclass
from pathlib import Path

from uavintercept.config.scenario import Scenario, ScenarioError
from uavintercept.experiments.leaderboard.suite import OTHER, SIDES, Suite, SuiteError, Task
from uavintercept.experiments.sweep.engines import Engine, started
from uavintercept.experiments.sweep.run import SweepProgress, Tally
from uavintercept.experiments.sweep.tasks import (
    EPISODES_DIR,
    Job,
    finished,
    remove_stale,
)
from uavintercept.experiments.sweep.tasks import Task as Block
from uavintercept.files import write_atomically
from uavintercept.records import resumable
from uavintercept.records.output import check_output_dir
from uavintercept.strategies.registry import LEARNED_PREFIX, build_strategy, strategy_info
from uavintercept.version import __version__

KIND = "leaderboard"
MANIFEST = "leaderboard-manifest.json"
ARM = "run"
FILES = frozenset(
    {MANIFEST, "suite.toml", EPISODES_DIR, "leaderboard.json", "leaderboard.md", "leaderboard.html"}
)


@dataclass(frozen=True)
class Cell:
    """One entry on one task."""

    index: int
    task: Task
    entry: str  # as given
    strategy: str  # as played (a policy file's path made absolute)
    scenario: Scenario
    episodes: int
    block: int

    @property
    def seed(self) -> int:
        """The task's seed (the same episodes for every entry)."""
        return self.task.spec.seed


@dataclass(frozen=True)
class Plan:
    """What a leaderboard plays: the cells, and the (task, entry) pairs that cannot be played."""

    suite: Suite
    side: str
    entries: tuple[str, ...]
    tasks: tuple[Task, ...]
    cells: tuple[Cell, ...]
    skipped: tuple[tuple[str, str, str], ...]  # (task, entry, why)
    episodes: int | None  # the --episodes override, or None

    def blocks(self) -> list[Block]:
        """Every block of every cell, in order."""
        return [
            Block(c.index, ARM, first, min(c.block, c.episodes - first))
            for c in self.cells
            for first in range(0, c.episodes, c.block)
        ]


def resolved(entry: str) -> tuple[str, str | None]:
    """The strategy name an entry plays under (``learned:`` paths made absolute), and the
    SHA-256 of its policy file (None for other entries)."""
    if not entry.startswith(LEARNED_PREFIX):
        return entry, None
    path = Path(entry[len(LEARNED_PREFIX) :]).expanduser().resolve()
    digest = hashlib.sha256(path.read_bytes()).hexdigest() if path.is_file() else None
    return f"{LEARNED_PREFIX}{path}", digest


def entry_record(entry: str, side: str) -> dict:
    """What an entry was: the strategy it played under, where that comes from (``built-in``,
    ``plug-in <distribution> <version>``, ``policy file``), its factory, and the SHA-256 of
    its policy file (None for other entries)."""
    strategy, digest = resolved(entry)
    info = strategy_info(strategy, side)
    made = info.factory
    module = getattr(made, "__module__", None) or type(made).__module__
    name = getattr(made, "__qualname__", None) or type(made).__qualname__
    return {
        "entry": entry,
        "strategy": strategy,
        "origin": info.origin,
        "factory": f"{module}:{name}",
        "policy_sha256": digest,
    }


def make_plan(
    suite: Suite,
    side: str,
    entries: list[str] | None = None,
    tasks: list[str] | None = None,
    episodes: int | None = None,
) -> Plan:
    """Check every entry on every task and lay out the cells.

    An entry that cannot play a task's layout (a policy trained for other numbers of agents)
    skips that task (said in the results); one that can play none, an unknown name, or a
    strategy of the other side is refused.

    Raises:
        SuiteError: one line naming the option, the entry (and task) and what is allowed.
    """
    if side not in SIDES:
        raise SuiteError(f"side: expected 'defenders' or 'attackers' (got {side!r})")
    option = "--defenders" if side == "defenders" else "--attackers"
    names = list(getattr(suite.head, side) if entries is None else entries)
    if not names or any(not n for n in names):
        raise SuiteError(f"{option}: give strategy names separated by commas (got {names!r})")
    if len(set(names)) != len(names):
        raise SuiteError(f"{option}: an entry is given twice ({', '.join(names)})")
    chosen = suite.select(tasks)
    cells, skipped = [], []
    for entry in names:
        strategy, _ = resolved(entry)
        played = 0
        for task in chosen:
            try:
                with warnings.catch_warnings():  # (each task's warnings: said in its docs)
                    warnings.simplefilter("ignore", UserWarning)
                    sc = task.scenario_for(side, strategy)
                    build_strategy(strategy, side, sc, getattr(sc, side).strategy_options)
                    build_strategy(getattr(task.spec, OTHER[side]), OTHER[side], sc)
            except ScenarioError as err:
                message = str(err)
                if "another observation layout" in message:
                    skipped.append((task.name, entry, message.split(": ", 1)[-1]))
                    continue
                raise SuiteError(
                    f"{option}: entry {entry!r} on task {task.name}: {err}"
                    + _other_side(strategy, side)
                ) from None
            n = episodes or task.spec.episodes
            block = min(n, task.spec.block or n)
            cells.append(Cell(len(cells), task, entry, strategy, sc, n, block))
            played += 1
        if played == 0:
            why = skipped[-1][2] if skipped else "no task selected"
            raise SuiteError(f"{option}: entry {entry!r} can play no task of {suite.name} ({why})")
    return Plan(suite, side, tuple(names), chosen, tuple(cells), tuple(skipped), episodes)


def _other_side(strategy: str, side: str) -> str:
    """A hint for an entry of the other side (each side is its own board), else ''."""
    try:
        strategy_info(strategy, OTHER[side])
    except ScenarioError:
        return ""
    return f" (rank it with --{OTHER[side]}: each side is its own board)"


def manifest(plan: Plan) -> dict:
    """What identifies the leaderboard in its directory (a rerun resumes only the same)."""
    return {
        "kind": "uavintercept leaderboard",
        "version": __version__,
        "suite": plan.suite.name,
        "suite_sha256": hashlib.sha256(plan.suite.text.encode()).hexdigest(),
        "side": plan.side,
        "entries": [[e, *resolved(e)] for e in plan.entries],
        "tasks": [t.name for t in plan.tasks],
        "episodes": plan.episodes,
        "cells": len(plan.cells),
    }


@dataclass
class Played:
    """A finished play: the plan, where it was written, and this call's work."""

    plan: Plan
    out: Path
    blocks_run: int
    blocks_skipped: int
    wall_s: float


def play(
    plan: Plan,
    *,
    out: str | Path,
    workers: int | None = None,
    scheduler: str | None = None,
    force: bool = False,
    on_progress: Callable[[SweepProgress], None] | None = None,
) -> Played:
    """Play (or resume) every cell of ``plan`` and keep each block's episodes in ``out``.

    Raises:
        OutputError: ``out`` cannot be used (another kind of directory, foreign files).
        DamagedFileError: a block file that is truncated, altered or foreign (without
            ``force``).
        SweepError: a bad ``--workers`` or ``--scheduler``.
    """
    began = time.perf_counter()
    engine = Engine(workers=workers, scheduler=scheduler)
    out = Path(out)
    man = manifest(plan)
    blocks = plan.blocks()
    check_output_dir(out, KIND, FILES)
    key = (
        "uavintercept-leaderboard-"
        + hashlib.sha256(json.dumps(man, sort_keys=True).encode()).hexdigest()[:12]
    )
    with started(engine) as execute:
        resumable.prepare(
            out, kind=KIND, names=FILES, manifest_name=MANIFEST, manifest=man,
            work=EPISODES_DIR, force=force,
        )  # fmt: skip
        write_atomically(out / "suite.toml", plan.suite.text)
        tally = Tally(out, blocks, finished(out, blocks, key, force), on_progress, key)
        threads = None if engine.in_process else 1
        cells = plan.cells
        jobs = (
            Job(b, cells[b.cell].scenario, cells[b.cell].seed, cells[b.cell].episodes, threads)
            for b in blocks
            if b not in tally.skipped
        )
        execute(jobs, key_prefix=key, on_result=tally.record)
    remove_stale(out)
    run = tally.tasks_done - len(tally.skipped)
    return Played(plan, out, run, len(tally.skipped), time.perf_counter() - began)
