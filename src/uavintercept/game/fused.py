"""The fused path of ``game.loop.rollout``: whole episodes in one compiled driver, for any
pairing of strategies that both provide a per-episode kernel (``Strategy.kernel``).

The driver is the template ``game/fused_template.py`` composed for the pairing
(``compile.compose``); the numbers are the loop's, bit for bit (``tests/test_fused.py``).
A pairing where either strategy has no kernel plays the Python loop; ``simulate(...,
fuse=False)`` forces the loop.

A recorder needs the state of every step, so with one the driver is called one step at a
time; with a progress callback it is called for windows of ``PROGRESS_WINDOW`` steps;
otherwise once for the whole batch. The driver is serial and releases the GIL; each window
is played by ``numba.get_num_threads()`` Python threads calling it, each on its own
contiguous segment of the batch first, one episode at a time from the front, then on what
is left of the others, from their backs (so long and short episodes balance). A single
step, where each episode is a sliver of work, is played on the calling thread.

A driver's first compilation is shared with a second process (``compile.helper``): it
compiles the attackers' kernel and the step's second stage while this process compiles the
defenders' kernel and the first stage; then this process compiles the driver, which finds
them all in the cache.
"""

from __future__ import annotations

import functools
import os
import threading
from collections.abc import Callable
from concurrent.futures import ThreadPoolExecutor
from pathlib import Path

import numba
import numpy as np

from uavintercept.compile import cache, helper
from uavintercept.compile.compose import compiled, compose, module_key
from uavintercept.compile.jit import is_the_packages
from uavintercept.config.params import GameParams
from uavintercept.game.atomic import pack_ranges
from uavintercept.game.step import StepScratch, after_decisions, before_decisions
from uavintercept.records.recorder import Recorder
from uavintercept.rules.checked_geometry import SITE_CELL_CALL
from uavintercept.state import (
    GameState,
    HeadingMemos,
    TeamState,
    World,
    attacker_view,
    defender_view,
)
from uavintercept.strategies.base import Memory, Strategy, StrategyKernel

PROGRESS_WINDOW = 64  # steps per driver call when progress is reported
CACHE_LINE = 64  # bytes
TEMPLATE = Path(__file__).resolve().parent / "fused_template.py"


def kernels(defenders: Strategy, attackers: Strategy, game: GameParams):
    """Both strategies' kernels, or None when either has none (the pairing plays the loop)."""
    k_d, k_a = (s.kernel(game) if callable(getattr(s, "kernel", None)) else None
                for s in (defenders, attackers))  # fmt: skip
    return (k_d, k_a) if k_d is not None and k_a is not None else None


def fused_driver(decide_defenders, decide_attackers):
    """The fused driver's ``run_steps`` for one pairing of strategy kernels."""
    slots = {"decide_defenders": decide_defenders, "decide_attackers": decide_attackers}
    return compose(TEMPLATE, slots).run_steps


def needs_compiling(defenders: Strategy, attackers: Strategy, game: GameParams) -> bool:
    """Whether this pairing's fused driver has yet to be compiled here (it is neither in this
    process nor marked compiled in the cache, ``compile.cache.mark_compiled``)."""
    pair = kernels(defenders, attackers, game)
    return pair is not None and not _compiled(fused_driver(pair[0].decide, pair[1].decide))


def run_driver(
    pair: tuple[StrategyKernel, StrategyKernel],
    world: World,
    mem_d: Memory,
    mem_a: Memory,
    recorder: Recorder | None,
    on_step: Callable[[int, GameState], None] | None,
) -> int:
    """Play the episodes of ``world`` to the end, updating every array in place.

    Returns:
        The number of steps played (the longest episode).
    """
    k_d, k_a = pair
    game, state = world.game, world.state
    driver = fused_driver(k_d.decide, k_a.decide)
    B = state.done.shape[0]
    window = 1 if recorder is not None else PROGRESS_WINDOW if on_step else game.steps
    threads = min(numba.get_num_threads(), B) if window > 1 else 1
    # each thread's own memos and scratch: rows that threads write at every step must not
    # share cache lines (one shared set of outputs cost some 10% on 2 threads)
    calls = []
    for t in range(threads):
        memos = world.memos if t == 0 else HeadingMemos(*(m.copy() for m in world.memos))
        own_world = world._replace(memos=memos)
        d_side = (mem_d, k_d.options, on_own_lines(k_d.make_scratch(game, B)))
        a_side = (mem_a, k_a.options, on_own_lines(k_a.make_scratch(game, B)))
        calls.append((own_world, on_own_lines(StepScratch.empty(state)), d_side, a_side))
    what = (
        f"the pairing {k_d.decide.py_func.__qualname__} (defenders) and "
        f"{k_a.decide.py_func.__qualname__} (attackers)"
    )
    if not _compiled(driver):
        _first_compilation(driver, pair, calls[0], recorder is not None, what)
    step = 0
    steps_played = np.zeros(B, np.int64)
    pool = _pool(threads)
    while step < game.steps and not state.done.all():
        stop = min(step + window, game.steps)
        before = _copy(state) if recorder is not None else None
        ranges = pack_ranges(np.linspace(0, B, threads + 1).astype(np.int64))
        if threads == 1:
            compiled(functools.partial(driver, step, stop, 0, ranges, steps_played, *calls[0]),
                     what)  # fmt: skip
        else:
            futures = [
                pool.submit(driver, step, stop, t, ranges, steps_played, *calls[t])
                for t in range(threads)
            ]
            for f in futures:
                compiled(f.result, what)
        if recorder is not None:  # the state at t, with what both sides sensed and decided
            recorder.record(
                before, world.seen, world.tracks, world.know, world.pictures, mem_d, mem_a
            )
        step = stop
        if on_step is not None:
            on_step(step, state)
    return int(steps_played.max())


def _first_compilation(driver, pair, call: tuple, recording: bool, what: str) -> None:
    """Compile ``driver`` (nothing of it is compiled yet), sharing the work with a helper.

    The helper compiles the attackers' kernel and the step's second stage (and then, for a
    run that records, the snapshot's Voronoi cells); this process the defenders' kernel and
    the first stage, waits for the helper's share, and compiles the driver, which then finds
    every callee in this process or in the cache. Each signature is the one of the
    template's call (``fused_template.run_steps``).
    """
    k_d, k_a = pair
    world, scratch, d_side, a_side = call
    t, b = numba.typeof, numba.int64
    game = world.game
    theirs = [
        (k_a.decide, (b, t(game), t(attacker_view(world)), *map(t, a_side), t(scratch.wish_a))),
        (after_decisions, (b, t(world), t(scratch), numba.boolean)),
    ]
    mine = [(before_decisions, (b, t(world)))]
    if is_the_packages(k_d.decide):  # (a user's kernel: the driver reports its errors best)
        d_sig = (b, t(game), t(defender_view(world)), *map(t, d_side), t(scratch.wish_d))
        mine.insert(0, (k_d.decide, d_sig))
    second = helper.share(theirs + ([SITE_CELL_CALL] if recording else []))
    if second is not None:
        for func, sig in mine:
            compiled(functools.partial(func.compile, sig), what)
        second.wait(len(theirs))
    args = (0, 0, 0, pack_ranges(np.array([0, 0], np.int64)), np.zeros(0, np.int64), *call)
    compiled(lambda: driver.compile(tuple(t(x) for x in args)), what)
    cache.mark_compiled(module_key(driver))


def _compiled(driver) -> bool:
    """Whether ``driver`` is compiled in this process or marked compiled in the cache."""
    return bool(driver.signatures) or cache.was_compiled(module_key(driver))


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
