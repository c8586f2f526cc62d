"""The first compilation of a fused driver, shared with a second process.

Numba compiles a driver and every function it calls one after the other, under one lock, on
one core. On its first compilation (nothing in the cache), :func:`helped` starts a second
Python process that compiles one strategy kernel of the pairing, the attackers' when it is
one of the package's (the largest part of the study's driver: the velocity-obstacle
evasion), into the same cache, while this process compiles the rest; when this process's
compilation reaches that kernel, it waits for the helper and loads the kernel from the
cache instead of compiling it. The compiled code is the same (the kernel's optimised LLVM
bitcode, inlined into the driver as when it is compiled here): only where the work happens
changes.

Nothing depends on the helper: if it cannot start, fails or is slow (after
:data:`WAIT_S`), this process compiles the kernel itself. It is used only where a second
core is there to run it (this process may run on two cores or more), and not at all with
``UAVINTERCEPT_COMPILE_HELPER=0``; one helper at a time works on a kernel (concurrent
drivers on threads, as on a threaded Dask worker, share it).
"""

from __future__ import annotations

import contextlib
import importlib
import os
import pickle
import subprocess
import sys
import threading
from collections.abc import Iterator

import numba

WAIT_S = 300.0  # longest wait for the helper, s (it takes some 12 s here)
ENV = "UAVINTERCEPT_COMPILE_HELPER"


def kernel_signature(game, side: tuple, heading) -> tuple:
    """Numba's argument types of a strategy kernel's call in a driver:
    ``decide(b, game, view, memory, options, scratch, heading)`` (docs/writing-a-strategy.md)."""
    types = [numba.typeof(x) for x in (game, *side, heading)]
    return (numba.int64, *types)


def _cores() -> int:
    """The cores this process may run on."""
    if hasattr(os, "sched_getaffinity"):
        return len(os.sched_getaffinity(0))
    return os.cpu_count() or 1


def _wanted() -> bool:
    return os.environ.get(ENV, "1") != "0" and _cores() >= 2


def _in_cache(decide, sig: tuple) -> bool:
    """Whether ``decide`` is compiled for ``sig``, here or in the cache (True for a function
    without a cache: a helper could not give it its code)."""
    if sig in decide.overloads:
        return True
    cache_file = getattr(decide._cache, "_cache_file", None)
    if cache_file is None:
        return True
    return any(key[0] == sig for key in cache_file._load_index())


class _AwaitHelper:
    """Stands for a kernel's Numba cache while the helper compiles the kernel for ``sig``: a
    lookup of ``sig`` waits for the helper to finish; anything else is the cache's own."""

    def __init__(self, cache, sig: tuple, proc: subprocess.Popen) -> None:
        self._cache, self._sig, self._proc = cache, sig, proc

    def load_overload(self, sig, target_context):
        if tuple(sig) == self._sig:
            with contextlib.suppress(subprocess.TimeoutExpired):
                self._proc.wait(timeout=WAIT_S)
        return self._cache.load_overload(sig, target_context)

    def __getattr__(self, name: str):
        return getattr(self._cache, name)


# The helper's first line: take this process's import path (so that it imports the same
# package, from the same sources), then run :func:`main`.
BOOT = (
    "import pickle, sys; sys.path[:] = pickle.load(sys.stdin.buffer); "
    "from uavintercept.game.compile_helper import main; main()"
)
_LOCK = threading.Lock()


def _start(decide, sig: tuple) -> _AwaitHelper | None:
    """Start the helper for ``decide`` and install its stand-in cache, or None where none is
    wanted, one is already at work on ``decide`` (another thread's driver), ``decide`` is not
    the package's, or it is already compiled."""
    func = decide.py_func
    if not (_wanted() and func.__module__.startswith("uavintercept.")):
        return None
    if isinstance(decide._cache, _AwaitHelper) or _in_cache(decide, sig):
        return None
    try:
        job = pickle.dumps((func.__module__, func.__qualname__, sig))
    except Exception:  # a type that does not pickle: compile here
        return None
    try:
        proc = subprocess.Popen(
            [sys.executable, "-c", BOOT],
            stdin=subprocess.PIPE,
            stdout=subprocess.DEVNULL,
            stderr=subprocess.DEVNULL,
        )
    except OSError:  # no interpreter to start: compile here
        return None
    try:
        proc.stdin.write(pickle.dumps(list(sys.path)) + job)
        proc.stdin.close()
    except OSError:  # (it died at once: the stand-in finds it ended)
        pass
    stand_in = _AwaitHelper(decide._cache, sig, proc)
    decide._cache = stand_in
    return stand_in


@contextlib.contextmanager
def helped(decide, sig: tuple) -> Iterator[None]:
    """Within this block, a compilation that reaches ``decide`` for ``sig`` finds it compiled
    by a helper process (see the module's docstring); a no-op where none is wanted."""
    sig = tuple(sig)
    with _LOCK:
        stand_in = _start(decide, sig)
    try:
        yield
    finally:
        if stand_in is not None:
            with _LOCK:
                if decide._cache is stand_in:
                    decide._cache = stand_in._cache
            if stand_in._proc.poll() is None:
                stand_in._proc.kill()
            stand_in._proc.wait()


def main() -> None:
    """The helper: compile the kernel named on standard input (after the import path that
    :data:`BOOT` took) into the cache."""
    module, qualname, sig = pickle.load(sys.stdin.buffer)
    decide = getattr(importlib.import_module(module), qualname)
    decide.compile(sig)
