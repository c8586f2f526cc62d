"""A sweep's size, checked from its file before any cell is built (docs/model.md#limits).

The cells are the grid's points (the product of its dimensions, zipped axes counting once)
times the sample's points; the tasks are cells x arms x blocks; the episodes cells x arms x
``sweep.episodes``. Each has a limit (``config.limits``), and a sweep beyond one is refused in
one line that names the counts and what to change, before anything is expanded or started.
Once the cells are built, the work they ask for is estimated (agent-steps) and a large sweep
warns with the estimate, as ``run`` does.
"""

from __future__ import annotations

import math

from uavintercept.config import limits
from uavintercept.experiments.sweep.model import Sweep, SweepError


def axis_size(axis) -> int:
    """The number of values of a grid axis (without making them)."""
    if axis.values is not None:
        return len(axis.values)
    return int((axis.linspace or axis.logspace)[2])


def dimension_sizes(sweep: Sweep) -> list[int]:
    """The sizes of the grid's dimensions (a zipped group once), then the sample's count."""
    sizes, seen = [], set()
    for axis in sweep.axis:
        if axis.zip is not None and axis.zip in seen:
            continue
        if axis.zip is not None:
            seen.add(axis.zip)
        sizes.append(axis_size(axis))
    if sweep.sample is not None:
        sizes.append(sweep.sample.count)
    return sizes


def arm_count(sweep: Sweep) -> int:
    """Arms of each cell: those of its paired design, else one."""
    from uavintercept.experiments.paired import DESIGNS

    return len(DESIGNS[sweep.paired]) if sweep.paired else 1


def check_size(sweep: Sweep, source: str) -> int:
    """Refuse a sweep beyond the limits on cells, tasks or episodes; returns its cells.

    Raises:
        SweepError: ``<file>: sweep: <count> <what> (<how they multiply>); at most <limit>
            ...``, naming what to make smaller.
    """
    sizes = dimension_sizes(sweep)
    cells = math.prod(sizes)
    how = " x ".join(f"{n:,}" for n in sizes)
    if cells > limits.MAX_SWEEP_CELLS:
        raise SweepError(
            f"{source}: sweep: {cells:,} cells ({how}); at most {limits.MAX_SWEEP_CELLS:,} "
            "cells a sweep: give the axes fewer values (or sweep.sample a smaller count)"
        )
    arms = arm_count(sweep)
    blocks = -(-sweep.episodes // sweep.block_size())
    tasks = cells * arms * blocks
    if tasks > limits.MAX_SWEEP_TASKS:
        raise SweepError(
            f"{source}: sweep: {tasks:,} tasks ({cells:,} cells x {arms} arms x {blocks:,} "
            f"blocks of sweep.block = {sweep.block_size():,} episodes); at most "
            f"{limits.MAX_SWEEP_TASKS:,} tasks a sweep: give a larger sweep.block"
        )
    episodes = cells * arms * sweep.episodes
    if episodes > limits.MAX_SWEEP_EPISODES:
        raise SweepError(
            f"{source}: sweep: {episodes:,} episodes ({cells:,} cells x {arms} arms x "
            f"sweep.episodes = {sweep.episodes:,}); at most {limits.MAX_SWEEP_EPISODES:,} "
            "episodes a sweep: fewer cells or fewer sweep.episodes"
        )
    return cells


def warn_if_large(design) -> float:
    """Warn when the cells' work (episodes x steps x agents, the largest cell's steps and
    agents) is large (``config.limits.warn_if_large``); returns the agent-steps."""
    scenarios = [sc for cell in design.cells for _, sc in cell.arms]
    steps = max(sc.steps for sc in scenarios)
    agents = max(sc.defenders.count + sc.attackers.count for sc in scenarios)
    return limits.warn_if_large(
        episodes=len(scenarios) * design.sweep.episodes,
        steps=steps,
        agents=agents,
        what="this sweep",
    )
