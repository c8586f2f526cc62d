"""The fused path of ``sim.rollout``: the Voronoi defence against the VO attacker in one kernel.

For the study's strategies (``voronoi-defense``, ``pierson``, ``area-reduction`` against
``vo-evasion`` with evasion on or off) the step loop runs inside
``kernels.rollout.play_batch`` (whole episodes per thread) instead of in Python; the numbers
are the loop's, bit for bit (``tests/test_fused.py``). Every other pairing plays the Python
loop; ``simulate(..., fuse=False)`` forces the loop (for tests and benchmarks).

A recorder needs the state of every step, so with one the kernel is called one step at a
time; with a progress callback it is called for windows of ``PROGRESS_WINDOW`` steps;
otherwise once for the whole batch. The kernel is serial and releases the GIL; each window
is played by ``numba.get_num_threads()`` Python threads calling it, each on its own
contiguous segment of the batch first, one episode at a time from the front, then on what
is left of the others, from their backs (so long and short episodes balance). A single
step, where each episode is a sliver of work, is played on the calling thread.
"""

from __future__ import annotations

import os
import threading
from collections.abc import Callable
from concurrent.futures import ThreadPoolExecutor

import numba
import numpy as np

from uavintercept.config.options import Boundary
from uavintercept.config.params import GameParams
from uavintercept.game.atomic import pack_ranges
from uavintercept.game.fused_kernel import episode_scratch, play_batch, step_outputs
from uavintercept.game.state import GameState
from uavintercept.records.trajectory import Recorder
from uavintercept.rules.capture.events import TIME_TOL_S, EventLog
from uavintercept.rules.motion import BOUNDARY_CLAMP, BOUNDARY_FORBID
from uavintercept.rules.sensing import views as sensing
from uavintercept.rules.sensing.fan import cos_half_angles
from uavintercept.strategies import vo_evasion, voronoi_defense
from uavintercept.strategies.base import Memory, Strategy

PROGRESS_WINDOW = 64  # steps per kernel call when progress is reported
BOUNDARY_CODE = {Boundary.CLAMP: BOUNDARY_CLAMP, Boundary.FORBID: BOUNDARY_FORBID}


def supports(defenders: Strategy, attackers: Strategy) -> bool:
    """Whether this pairing of strategies has the fused path."""
    return (
        type(defenders).act is voronoi_defense.VoronoiDefense.act
        and type(attackers).act is vo_evasion.VOEvasionAttacker.act
    )


def play(
    params: GameParams,
    defenders: voronoi_defense.VoronoiDefense,
    attackers: vo_evasion.VOEvasionAttacker,
    state: GameState,
    tracks: sensing.TrackState,
    knowledge: sensing.AttackerKnowledge,
    log: EventLog,
    mem_d: Memory,
    mem_a: Memory,
    recorder: Recorder | None,
    on_step: Callable[[int, GameState], None] | None,
) -> int:
    """Play ``state``'s episodes to the end, updating every array in place.

    Returns:
        The number of steps played (the longest episode).
    """
    s = params.scenario
    pd, pa = params.defenders, params.attackers
    game = (
        params.dt, params.t_max, TIME_TOL_S, params.steps, params.region, params.center,
        params.radius, params.capture_radius, s.protected_area.breach_code,
        BOUNDARY_CODE[s.motion.boundary], sensing.DEFENDER_MODES[s.tracking.defenders],
        s.tracking.coast_s, sensing.ATTACKER_MODES[s.tracking.attacker_memory],
        sensing.VELOCITY_MODES[s.tracking.velocity], s.attackers.share_knowledge,
    )  # fmt: skip
    teams = (
        pd.speed, pd.turn_step, pd.sensor_range, pd.sensor_half_angle,
        pa.speed, pa.turn_step, pa.sensor_range, pa.sensor_half_angle,
        cos_half_angles(pd.sensor_half_angle), cos_half_angles(pa.sensor_half_angle),
    )  # fmt: skip
    d, a = state.defenders, state.attackers
    arrays = (d.pos, d.heading, d.active, a.pos, a.heading, a.active)
    arrays += (state.time_s, state.done, state.outcome)
    dmem = tuple(mem_d[k] for k in voronoi_defense.MEMORY_KEYS)
    amem = tuple(mem_a[k] for k in vo_evasion.MEMORY_KEYS)
    dopt = tuple(defenders.kernel_options(params))
    aopt = tuple(attackers.kernel_options(params))
    B, N = d.active.shape
    M = a.active.shape[1]
    det = sensing.Detections(np.zeros((B, N, M), np.bool_), np.zeros((B, M, N), np.bool_))
    groups = (game, teams, arrays, tuple(tracks), tuple(knowledge), tuple(log), tuple(det))
    groups += (dmem, amem, dopt, aopt)
    window = 1 if recorder is not None else PROGRESS_WINDOW if on_step else params.steps
    threads = min(numba.get_num_threads(), B) if window > 1 else 1
    K = params.region.shape[0]
    # each thread's own outputs and scratch: rows that threads write at every step must not
    # share cache lines (one shared set of outputs cost some 10% on two threads)
    buffers = [(step_outputs(B, N, M, K), episode_scratch(N, M, K)) for _ in range(threads)]
    step = 0
    played = np.zeros(B, np.int64)
    pool = _pool(threads)
    while step < params.steps and not state.done.all():
        stop = min(step + window, params.steps)
        before = _copy(state) if recorder is not None else None
        _window(pool, threads, step, stop, played, groups, buffers)
        if recorder is not None:  # the state at t, with what both sides sensed and decided
            recorder.record(before, det, tracks, knowledge, mem_d, mem_a)
        step = stop
        if on_step is not None:
            on_step(step, state)
    return int(played.max())


_POOLS: dict[int, ThreadPoolExecutor] = {}
_POOLS_LOCK = threading.Lock()
os.register_at_fork(after_in_child=_POOLS.clear)  # a forked child has none of the threads


def _pool(threads: int) -> ThreadPoolExecutor:
    """The process's pool of ``threads`` worker threads, started on first use and kept
    (starting threads for every batch measured as some 2 ms). Calls from several threads at
    once may share it: every task plays its own episodes to the end of its window."""
    with _POOLS_LOCK:
        if threads not in _POOLS:
            _POOLS[threads] = ThreadPoolExecutor(threads, thread_name_prefix="uavintercept")
        return _POOLS[threads]


def _window(pool: ThreadPoolExecutor, threads, step, stop, played, groups, buffers) -> None:
    """Play steps ``step`` .. ``stop - 1`` of every running episode on ``threads`` threads.

    ``buffers``: for each thread, the kernel's per-step outputs and scratch.
    """
    ranges = pack_ranges(np.linspace(0, played.shape[0], threads + 1).astype(np.int64))
    args = (step, stop)
    if threads == 1:
        play_batch(*args, 0, ranges, played, *groups, *buffers[0])
        return
    # (a first call compiles under Numba's compiler lock; the others then find it compiled)
    calls = [
        pool.submit(play_batch, *args, t, ranges, played, *groups, *buffers[t])
        for t in range(threads)
    ]
    for call in calls:
        call.result()


def _copy(state: GameState) -> GameState:
    d, a = state.defenders, state.attackers
    return GameState(
        d._replace(pos=d.pos.copy(), heading=d.heading.copy(), active=d.active.copy()),
        a._replace(pos=a.pos.copy(), heading=a.heading.copy(), active=a.active.copy()),
        state.time_s.copy(),
        state.done.copy(),
        state.outcome.copy(),
    )
