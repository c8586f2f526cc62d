"""Limits on what a run may ask for, checked before any work starts (docs/model.md, "Limits").

Each limit keeps a run bounded in time and memory and every number inside the range the
kernels compute in (int64 seeds and episode numbers, float64 coordinates). A value outside
raises ``ScenarioError`` (a ``UserError``) with one line: ``<name>: <what is allowed> (got
<value>)``. This module imports nothing heavy, so the command line can use its constants for
its options' ranges.
"""

from __future__ import annotations

import math
import numbers
import warnings

from uavintercept.errors import ScenarioError, shown

SEED_BOUND = 2**63  # seeds are integers in [0, 2**63) (NumPy's SeedSequence takes int64 words)
MAX_EPISODES = 10_000_000  # episodes of one run, pairs of one experiment
MAX_BATCH_SIZE = 100_000  # episodes simulated at once
MAX_RECORD = 10_000  # episodes whose trajectories one run records
MAX_STEPS = 10_000_000  # t_max_s / dt_s: time steps of one episode
MAX_AGENTS = 4_096  # agents of one team (SPEC 11.5)
MAX_DELAY_STEPS = 1_000  # comms.delay_s / dt_s: steps a message may travel (SPEC 12.3)
MAX_MAGNITUDE = 1e9  # every number of a scenario: |x| <= 1e9 (km, s, deg, ...)
MAX_CONFIG_BYTES = 1 << 20  # a scenario (or any TOML the project reads): at most 1 MiB
MAX_CONFIG_DEPTH = 16  # tables and arrays nested at most this deep
MAX_CONFIG_VALUES = 100_000  # numbers, strings and booleans in one file
LARGE_WORK_AGENT_STEPS = 1e10  # above this, a run warns with its estimate of the work
# the other commands' sizes (docs/model.md#limits), each checked before any work starts
MAX_SWEEP_CELLS = 100_000  # cells of a sweep: grid points times sample points
MAX_CELL_EPISODES = 1_000_000  # sweep.episodes (per cell and arm), sweep.block, linspace n
MAX_SWEEP_TASKS = 1_000_000  # tasks (files) of a sweep: cells x arms x blocks
MAX_SWEEP_EPISODES = 100_000_000  # episodes of a whole sweep: cells x arms x episodes
WORKERS_PER_CORE = 4  # --workers: at most this many local worker processes per core
MAX_TRIALS = 100_000  # calibrate --trials, budget.trials, budget.startup_trials
MAX_FINAL = 1_000  # calibrate budget.final_top, and the number of budget.final_seeds
MAX_RUNGS = 16  # calibrate budget.rungs: at most this many rungs (each at most MAX_EPISODES)
MAX_PARAMS = 1_000  # calibrate: [[param]] and [[target]] tables of one file
MAX_CALIBRATION_EPISODES = 100_000_000  # a calibration's episodes at most (its estimate)
MAX_HJ_BYTES = 8 << 30  # memory an HJ solve may need (estimated from --grid and --horizon)
MAX_HJ_SOLVES = 8  # tables one `hj plot` (rows) or `hj crosscheck` (--grid) may solve
MAX_HJ_SLICES = 36  # columns (--psi headings) of `hj plot`
MAX_HJ_STARTS = 100_000  # starts of `hj crosscheck` (x by y by psi), each one episode
MAX_PAIRINGS = 100  # defences x attackers of `hj compare`
MAX_REPLAY_EPISODES = 100  # episodes of one replay page
MAX_REPLAY_AGENT_STEPS = 2_000_000  # agents x steps of a replay page's episodes (~150 B each)
REFERENCE_AGENT_STEPS_PER_S = 1e7  # README's throughput benchmark (full stack, 2 cores)


class LimitError(ScenarioError):
    """A value outside the documented limits."""


def is_int(value: object) -> bool:
    """An integer proper: int or NumPy integer, never a bool, float or string."""
    return isinstance(value, numbers.Integral) and not isinstance(value, bool)


def check_int(value: object, name: str, low: int, high: int) -> int:
    """``value`` as an int if it is an integer in [low, high]; else LimitError naming ``name``."""
    if not is_int(value) or not low <= int(value) <= high:
        raise LimitError(
            f"{name}: must be an integer from {low:,} to {high:,} (got {shown(value)})"
        )
    return int(value)


def check_seed(value: object, name: str = "seed") -> int:
    """A seed: an integer in [0, 2**63)."""
    if not is_int(value) or not 0 <= int(value) < SEED_BOUND:
        raise LimitError(f"{name}: must be an integer in [0, 2**63) (got {shown(value)})")
    return int(value)


def check_steps(t_max_s: float, dt_s: float) -> None:
    """``t_max_s / dt_s`` at most ``MAX_STEPS`` (so no episode runs without end)."""
    steps = t_max_s / dt_s
    if not steps <= MAX_STEPS:  # (inf or nan: refused too)
        raise LimitError(
            f"t_max_s / dt_s: at most {MAX_STEPS:,} time steps an episode (got t_max_s = "
            f"{t_max_s:g} and dt_s = {dt_s:g}, {steps:.3g} steps); use a larger dt_s or a "
            "smaller t_max_s"
        )


def delay_steps(delay_s: float, dt_s: float) -> int:
    """A delay of ``delay_s`` (s) in whole steps of ``dt_s`` (s): ceil(delay_s / dt_s), with
    a margin of 1e-9 steps for rounding (2.0 s at 0.5 s steps is 4 steps, not 5)."""
    return int(math.ceil(delay_s / dt_s - 1e-9))


def check_delay(delay_s: float, dt_s: float) -> None:
    """``comms.delay_s / dt_s`` at most ``MAX_DELAY_STEPS`` (each step of delay keeps a copy
    of every picture in flight)."""
    steps = delay_steps(delay_s, dt_s)
    if steps > MAX_DELAY_STEPS:
        raise LimitError(
            f"comms.delay_s: at most {MAX_DELAY_STEPS:,} time steps of delay (got delay_s = "
            f"{delay_s:g} and dt_s = {dt_s:g}, {steps:,} steps)"
        )


def check_run(*, episodes: object, batch_size: object, first_episode: object = 0) -> None:
    """A run's counts: episodes in [1, MAX_EPISODES], batch size in [1, MAX_BATCH_SIZE], the
    first episode number such that every episode number is below 2**63."""
    check_int(episodes, "episodes", 1, MAX_EPISODES)
    check_int(batch_size, "batch_size", 1, MAX_BATCH_SIZE)
    check_int(first_episode, "first_episode", 0, SEED_BOUND - 1 - int(episodes))


def check_record(record: object, episodes: int, name: str = "record") -> None:
    """``record``: None, a count in [0, MAX_RECORD] (the first ones; all of the run's when it
    has fewer) or a list of at most MAX_RECORD distinct integers (which ``simulate`` checks
    against the run's episodes)."""
    if record is None:
        return
    if is_int(record):
        check_int(record, name, 0, MAX_RECORD)  # (more than the run's episodes: all of them)
        return
    if not isinstance(record, list | tuple) or not all(is_int(k) for k in record):
        raise LimitError(
            f"{name}: must be a count or a list of episode numbers (got {shown(record)})"
        )
    if len(record) > MAX_RECORD or len(set(record)) != len(record):
        raise LimitError(
            f"{name}: at most {MAX_RECORD:,} distinct episode numbers (got {len(record):,}"
            f"{', with repeats' if len(set(record)) != len(record) else ''})"
        )


def warn_if_large(*, episodes: int, steps: int, agents: int, what: str = "this run") -> float:
    """Warn (``UserWarning``) when episodes x steps x agents exceeds ``LARGE_WORK_AGENT_STEPS``,
    with an estimate of the time at ``REFERENCE_AGENT_STEPS_PER_S``; returns the agent-steps."""
    work = float(episodes) * steps * agents
    if work > LARGE_WORK_AGENT_STEPS:
        hours = work / REFERENCE_AGENT_STEPS_PER_S / 3600
        warnings.warn(
            f"{what} is large: up to {work:.2g} agent-steps ({episodes:,} episodes x {steps:,} "
            f"steps x {agents} agents), about {hours:.1f} h at {REFERENCE_AGENT_STEPS_PER_S:.0e} "
            "agent-steps/s (episodes that end early take less)",
            UserWarning,
            stacklevel=3,
        )
    return work
