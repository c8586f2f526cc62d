"""The fused path of ``game.loop.rollout``: the whole step in one kernel, for any pairing of
strategies that both provide a per-episode kernel (``Strategy.kernel``).

The driver is composed for the pairing (``game.compose.fused_driver``, the template
``game/fused_template.py``); the numbers are the loop's, bit for bit (``tests/test_fused.py``).
A pairing where either strategy has no kernel plays the Python loop; ``simulate(...,
fuse=False)`` forces the loop.

A recorder needs the state of every step, so with one the kernel is called one step at a
time; with a progress callback it is called for windows of ``PROGRESS_WINDOW`` steps;
otherwise once for the whole batch. The kernel is serial and releases the GIL; each window
is played by ``numba.get_num_threads()`` Python threads calling it, each on its own
contiguous segment of the batch first, one episode at a time from the front, then on what
is left of the others, from their backs (so long and short episodes balance). A single
step, where each episode is a sliver of work, is played on the calling thread.
"""

from __future__ import annotations

import contextlib
import functools
import os
import threading
from collections.abc import Callable
from concurrent.futures import ThreadPoolExecutor

import numba
import numpy as np

from uavintercept.config.params import GameParams
from uavintercept.game.atomic import pack_ranges
from uavintercept.game.compile_helper import (
    compiled_or_cached,
    for_recorded_runs,
    helped,
    is_the_packages,
    kernel_signature,
)
from uavintercept.game.compose import compiled, fused_driver
from uavintercept.game.state import GameState, HeadingMemos, TeamState
from uavintercept.records.recorder import Recorder
from uavintercept.rules.capture.log import EventLog, ResolveScratch
from uavintercept.rules.capture.resolve import resolve_episode
from uavintercept.rules.motion import move_episode
from uavintercept.rules.sensing.knowledge import AttackerKnowledge, Detections, TrackState
from uavintercept.rules.sensing.tracks import sense_episode
from uavintercept.rules.sensing.views import attacker_view, defender_view
from uavintercept.strategies.base import Memory, Strategy, StrategyKernel

PROGRESS_WINDOW = 64  # steps per kernel call when progress is reported
# the driver's callees that a helper compiles after the attackers' kernel (driver_callees)
HELPER_CALLEES = (move_episode,)
CACHE_LINE = 64  # bytes


def kernels(defenders: Strategy, attackers: Strategy, game: GameParams):
    """Both strategies' kernels, or None when either has none (the pairing plays the loop)."""
    k_d, k_a = (s.kernel(game) if callable(getattr(s, "kernel", None)) else None
                for s in (defenders, attackers))  # fmt: skip
    return (k_d, k_a) if k_d is not None and k_a is not None else None


def needs_compiling(defenders: Strategy, attackers: Strategy, game: GameParams) -> bool:
    """Whether this pairing's fused driver has yet to be compiled (it is not in the cache)."""
    pair = kernels(defenders, attackers, game)
    if pair is None:
        return False
    driver = fused_driver(pair[0].decide, pair[1].decide)
    return not compiled_or_cached(driver)


def play(
    game: GameParams,
    pair: tuple[StrategyKernel, StrategyKernel],
    state: GameState,
    memos: HeadingMemos,
    tracks: TrackState,
    know: AttackerKnowledge,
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
    k_d, k_a = pair
    play_batch = fused_driver(k_d.decide, k_a.decide)
    B, N = state.defenders.active.shape
    M = state.attackers.active.shape[1]
    seen = Detections.empty(B, N, M)
    window = 1 if recorder is not None else PROGRESS_WINDOW if on_step else game.steps
    threads = min(numba.get_num_threads(), B) if window > 1 else 1
    # each thread's own wishes, moves, memos and scratch: rows that threads write at every
    # step must not share cache lines (one shared set of outputs cost some 10% on 2 threads)
    calls = []
    for t in range(threads):
        own = memos if t == 0 else HeadingMemos(memos.defenders.copy(), memos.attackers.copy())
        d_side = (defender_view(state, own, tracks, seen), mem_d, k_d.options,
                  on_own_lines(k_d.make_scratch(game, B)))  # fmt: skip
        a_side = (attacker_view(state, own, know, seen), mem_a, k_a.options,
                  on_own_lines(k_a.make_scratch(game, B)))  # fmt: skip
        bufs = (
            np.empty((B, N)),
            np.empty((B, M)),
            TeamState(np.empty((B, N, 2)), np.empty((B, N)), state.defenders.active),
            TeamState(np.empty((B, M, 2)), np.empty((B, M)), state.attackers.active),
            own,
            on_own_lines(ResolveScratch.empty(M)),
        )
        calls.append((game, state, tracks, know, log, seen, d_side, a_side, bufs))
    what = (
        f"the pairing {k_d.decide.py_func.__qualname__} (defenders) and "
        f"{k_a.decide.py_func.__qualname__} (attackers)"
    )
    step = 0
    played = np.zeros(B, np.int64)
    pool = _pool(threads)
    helper = contextlib.nullcontext()
    if not compiled_or_cached(play_batch):  # a first compilation: shared with a second process
        *_, a_side, bufs = calls[0]
        callees = driver_callees(k_d, calls[0])
        theirs = [c for c in callees if c[0] in HELPER_CALLEES]
        then = theirs + (for_recorded_runs() if recorder is not None else [])
        helper = helped(k_a.decide, kernel_signature(game, a_side, bufs[1]), then)
    with helper as helping:
        if helping:  # this process's share, while the helper compiles the attackers' kernel
            for func, sig in callees:
                if func not in HELPER_CALLEES:
                    compiled(functools.partial(func.compile, sig), what)
        while step < game.steps and not state.done.all():
            stop = min(step + window, game.steps)
            before = _copy(state) if recorder is not None else None
            ranges = pack_ranges(np.linspace(0, B, threads + 1).astype(np.int64))
            args = (step, stop, 0, ranges, played)
            if threads == 1:
                compiled(functools.partial(play_batch, *args, *calls[0]), what)
            else:
                # (a first call compiles under Numba's compiler lock; the others then find it)
                futures = [
                    pool.submit(play_batch, step, stop, t, ranges, played, *calls[t])
                    for t in range(threads)
                ]
                for f in futures:
                    compiled(f.result, what)
            if recorder is not None:  # the state at t, with what both sides sensed and decided
                recorder.record(before, seen, tracks, know, mem_d, mem_a)
            step = stop
            if on_step is not None:
                on_step(step, state)
    return int(played.max())


def driver_callees(k_d: StrategyKernel, call: tuple) -> list[tuple]:
    """The package's functions that a driver calls besides the attackers' kernel, with the
    argument types of its calls (``fused_template.play_batch``, whose calls this mirrors), as
    ``(dispatcher, signature)`` pairs, the largest first: what this process compiles ahead of
    the driver while a helper compiles the attackers' kernel (``game.compile_helper``), so
    that the driver's own compilation finds every callee compiled and need not wait for the
    helper halfway through. On two cores the shares balance for the study's pairing
    (``benchmarks/compile_profile.py``): the defenders' kernel, the sensing and the events
    here, the attackers' kernel and then the moves (:data:`HELPER_CALLEES`, which ``play``
    hands to the helper) there. The defenders' kernel is left out where it is not the
    package's (the driver's own compilation reports its errors best).

    Args:
        k_d: the defenders' kernel.
        call: one thread's driver arguments after the step range
            (game, state, tracks, know, log, seen, d_side, a_side, bufs).
    """
    game, state, tracks, know, log, seen, d_side, _, bufs = call
    wish_d, _, moved_d, moved_a, memos, resolve_scratch = bufs
    t, b = numba.typeof, numba.int64
    move = (t(game), t(state.defenders), t(game.defenders), t(wish_d), t(moved_d))
    out = [
        (sense_episode, (b, t(game), t(state), t(memos), t(seen), t(tracks), t(know))),
        (move_episode, (b, *move, t(memos.defenders))),
        (resolve_episode, (b, t(game), t(state), t(moved_d), t(moved_a), t(seen.by_defenders),
                           t(log), t(state), numba.boolean, t(resolve_scratch))),
    ]  # fmt: skip
    if is_the_packages(k_d.decide):
        out.insert(0, (k_d.decide, kernel_signature(game, d_side, wish_d)))
    return out


def on_own_lines(value):
    """``value`` (an array, or a tuple or NamedTuple of them, nested) with every array copied
    into memory of its own, starting on a cache line and followed by a free one: scratch
    that one thread writes at every step must not share a line with another thread's data,
    or both threads stall."""
    if isinstance(value, np.ndarray):
        size = value.nbytes
        span = -(-max(size, 1) // CACHE_LINE) * CACHE_LINE
        buffer = np.zeros(span + 3 * CACHE_LINE, np.uint8)
        start = CACHE_LINE + (-buffer.ctypes.data) % CACHE_LINE
        out = buffer[start : start + size].view(value.dtype).reshape(value.shape)
        out[...] = value
        return out
    if isinstance(value, tuple):
        items = [on_own_lines(v) for v in value]
        return type(value)(*items) if hasattr(value, "_fields") else tuple(items)
    return value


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


def _copy(state: GameState) -> GameState:
    d, a = state.defenders, state.attackers
    return GameState(
        TeamState(d.pos.copy(), d.heading.copy(), d.active.copy()),
        TeamState(a.pos.copy(), a.heading.copy(), a.active.copy()),
        state.time_s.copy(),
        state.done.copy(),
        state.outcome.copy(),
    )
