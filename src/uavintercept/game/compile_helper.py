"""The first compilation of a fused driver, shared with a second process.

Numba compiles a driver and every function it calls one after the other, under one lock, on
one core. On its first compilation (nothing in the cache), :func:`helped` starts a second
Python process that compiles one strategy kernel of the pairing, the attackers' when it is
one of the package's (the largest part of the study's driver: the velocity-obstacle
evasion), into the same cache, while this process compiles the rest (``game.fused`` first
compiles the driver's other callees, then the driver). When this process's compilation
reaches that kernel, it waits for the helper and loads the kernel from the cache instead of
compiling it. The compiled code is the same (the kernel's optimised LLVM bitcode, inlined
into the driver as when it is compiled here): only where the work happens changes.

After the kernel the helper compiles the functions handed to it to do next (``then``): a
callee of the driver that balances the two shares (``game.fused.HELPER_CALLEES``), then the
ones this process calls from Python once the episodes are played, such as the snapshot's
Voronoi cells (:func:`for_recorded_runs`), while this process does the driver's own LLVM
work. A lookup of one of them here waits for the helper's word that it is done.

A command that knows at once that it will compile (``uavintercept run`` on an installation
with nothing compiled yet) starts the helper before it loads the scenario
(``game.helper_process.start_early``, where the process itself is started and stopped): the
helper's imports (about a second here) then overlap this process's, and it waits for its
jobs, which come once the game's types are known.

Nothing depends on the helper: if it cannot start, fails or is slow (after
:data:`WAIT_S`), this process compiles what it needs itself. It is used only where a second
core is there to run it (this process may run on two cores or more), and not at all with
``UAVINTERCEPT_COMPILE_HELPER=0`` (``helper_process.wanted``); one helper at a time works on
a function (concurrent drivers on threads, as on a threaded Dask worker, share it). A
helper still at work when this process exits is stopped.
"""

from __future__ import annotations

import atexit
import contextlib
import os
import pickle
import subprocess
import sys
import threading
from collections.abc import Iterator, Sequence

import numba
from numba.core import sigutils

from uavintercept.game import helper_process

WAIT_S = 300.0  # longest wait for the helper, s (it takes some 12 s here)


def kernel_signature(game, side: tuple, heading) -> tuple:
    """Numba's argument types of a strategy kernel's call in a driver:
    ``decide(b, game, view, memory, options, scratch, heading)`` (docs/writing-a-strategy.md)."""
    types = [numba.typeof(x) for x in (game, *side, heading)]
    return (numba.int64, *types)


def for_recorded_runs() -> list[tuple]:
    """What a run that records episodes calls from Python after it has played them, as
    ``(dispatcher, signature)`` pairs: ``site_cell`` as ``rules.geometry.voronoi_cell``
    calls it for the snapshot's Voronoi cells (``viz.overlays``)."""
    from numba import types

    from uavintercept.rules.voronoi.cell import site_cell

    f1, f2 = types.float64[::1], types.float64[:, ::1]
    return [(site_cell, (f1, f2, types.bool_[::1], f2, types.float64))]


def compiled_or_cached(func, sig: tuple | None = None) -> bool:
    """Whether a Numba function is compiled for ``sig`` (None: for any argument types, as a
    driver is only ever compiled for one), in this process or in its cache."""
    if bool(func.overloads) if sig is None else sig in func.overloads:
        return True
    cache_file = getattr(func._cache, "_cache_file", None)
    if cache_file is None:
        return False
    return any(sig is None or key[0] == sig for key in cache_file._load_index())


class _Helper:
    """A running helper process and how far it has got: it writes one line per job done."""

    def __init__(self, proc: subprocess.Popen) -> None:
        self.proc = proc
        self.done = 0  # jobs done
        self.stand_ins: list[_AwaitHelper] = []
        self._progress = threading.Condition()

    def start_reading(self) -> None:
        threading.Thread(target=self._read, daemon=True).start()

    def _read(self) -> None:
        for _ in self.proc.stdout or ():
            with self._progress:
                self.done += 1
                self._progress.notify_all()
        self.proc.stdout.close()
        self.proc.wait()
        for stand_in in self.stand_ins:  # it ended: every function has its own cache again
            stand_in.uninstall()
        with _LOCK:
            if self in _RUNNING:
                _RUNNING.remove(self)
        with self._progress:
            self.done = sys.maxsize  # nothing more to wait for
            self._progress.notify_all()

    def wait_for(self, job: int, timeout: float = WAIT_S) -> None:
        """Return once job ``job`` (0-based) is done, the helper ended, or after ``timeout``."""
        with self._progress:
            self._progress.wait_for(lambda: self.done > job, timeout=timeout)

    def stop(self) -> None:
        if self.proc.poll() is None:
            self.proc.kill()
        self.proc.wait()


class _AwaitHelper:
    """Stands for a function's Numba cache while the helper compiles it for ``sig`` (its job
    ``job``): a lookup of ``sig`` waits for the helper to be done with it, then puts the
    function's own cache back; anything else is the cache's own."""

    def __init__(self, func, sig: tuple, helper: _Helper, job: int = 0) -> None:
        self._func, self._cache = func, func._cache
        self._sig, self._helper, self._job = sig, helper, job

    def load_overload(self, sig, target_context):
        if sigutils.normalize_signature(sig)[0] == self._sig:
            self._helper.wait_for(self._job)
            self.uninstall()
        return self._cache.load_overload(sig, target_context)

    def uninstall(self) -> None:
        with _LOCK:
            if self._func._cache is self:
                self._func._cache = self._cache

    def __getattr__(self, name: str):
        return getattr(self._cache, name)


_LOCK = threading.Lock()
_RUNNING: list[_Helper] = []  # stopped at exit


def is_the_packages(func) -> bool:
    """Whether a Numba dispatcher compiles a function of this package (not a user's)."""
    py = getattr(func, "py_func", None)
    return py is not None and py.__module__.startswith("uavintercept.")


def _job(func, sig: tuple) -> tuple | None:
    """``func``'s job for the helper, or None where the helper cannot or need not do it."""
    if not is_the_packages(func):
        return None
    py = func.py_func
    if isinstance(func._cache, _AwaitHelper) or getattr(func._cache, "_cache_file", None) is None:
        return None  # a helper at work on it already, or no cache to give it its code through
    if compiled_or_cached(func, sig):
        return None
    return (py.__module__, py.__qualname__, sig)


def _start(decide, sig: tuple, then: Sequence[tuple]) -> list[_AwaitHelper]:
    """Start the helper for ``decide`` (then ``then``) and install its stand-in caches; none
    where no helper is wanted, one is already at work on ``decide`` (another thread's
    driver), ``decide`` is not the package's, or it is already compiled."""
    first = _job(decide, sig) if helper_process.wanted() else None
    if first is None:
        return []
    todo = [(decide, first)]  # (dispatcher, job)
    for func, func_sig in then:
        job = _job(func, tuple(func_sig))
        if job is not None and all(func is not f for f, _ in todo):
            todo.append((func, job))
    try:
        payload = pickle.dumps([job for _, job in todo])
    except Exception:  # a type that does not pickle: compile here
        return []
    proc = helper_process.with_jobs(payload)
    if proc is None:
        return []
    helper = _Helper(proc)
    for i, (func, job) in enumerate(todo):
        helper.stand_ins.append(_AwaitHelper(func, job[2], helper, i))
        func._cache = helper.stand_ins[-1]
    _RUNNING.append(helper)
    helper.start_reading()
    return helper.stand_ins


@contextlib.contextmanager
def helped(decide, sig: tuple, then: Sequence[tuple] = ()) -> Iterator[bool]:
    """Within this block, a compilation that reaches ``decide`` for ``sig`` finds it compiled
    by a helper process (see the module's docstring); a no-op where none is wanted.

    Args:
        decide: the kernel's Numba dispatcher.
        sig: its argument types (:func:`kernel_signature`).
        then: ``(dispatcher, signature)`` pairs for the helper to compile after ``decide``
            (the package's functions only; others are left out); lookups of them wait for
            the helper after the block too.

    Yields:
        Whether a helper was started.
    """
    with _LOCK:
        stand_ins = _start(decide, tuple(sig), then)
    try:
        yield bool(stand_ins)
    finally:
        if stand_ins:
            stand_ins[0].uninstall()  # (the driver has been compiled, or it failed)


def _stop_helpers() -> None:
    for helper in list(_RUNNING):
        helper.stop()


def _forget_helpers() -> None:
    """In a forked child: the parent's helpers are not its own (no thread reads them), so
    every function gets its own cache back and nothing waits for them or stops them; the
    child gets a lock of its own (another thread may have held it)."""
    global _LOCK
    _LOCK = threading.Lock()
    for helper in _RUNNING:
        for stand_in in helper.stand_ins:
            stand_in._func._cache = stand_in._cache
    _RUNNING.clear()


atexit.register(_stop_helpers)
os.register_at_fork(after_in_child=_forget_helpers)
