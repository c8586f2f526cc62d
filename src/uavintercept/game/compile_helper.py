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
core is there to run it (``os.cpu_count() >= 2``), and not at all with
``UAVINTERCEPT_COMPILE_HELPER=0``.
"""

from __future__ import annotations

import contextlib
import importlib
import os
import pickle
import subprocess
import sys
from collections.abc import Iterator
from pathlib import Path

import numba

WAIT_S = 300.0  # longest wait for the helper, s (it takes some 12 s here)
ENV = "UAVINTERCEPT_COMPILE_HELPER"


def kernel_signature(game, side: tuple, heading) -> tuple:
    """Numba's argument types of a strategy kernel's call in a driver:
    ``decide(b, game, view, memory, options, scratch, heading)`` (docs/writing-a-strategy.md)."""
    types = [numba.typeof(x) for x in (game, *side, heading)]
    return (numba.int64, *types)


def _wanted() -> bool:
    return os.environ.get(ENV, "1") != "0" and (os.cpu_count() or 1) >= 2


def _in_cache(decide, sig: tuple) -> bool:
    """Whether ``decide`` is compiled for ``sig``, here or in the cache (True for a function
    without a cache: a helper could not give it its code)."""
    if tuple(sig) in decide.overloads:
        return True
    cache_file = getattr(decide._cache, "_cache_file", None)
    if cache_file is None:
        return True
    return any(key[0] == tuple(sig) for key in cache_file._load_index())


class _AwaitHelper:
    """Stands for a kernel's Numba cache while the helper compiles the kernel: the first
    lookup waits for the helper to finish."""

    def __init__(self, cache, proc: subprocess.Popen) -> None:
        self._cache, self._proc = cache, proc

    def load_overload(self, sig, target_context):
        with contextlib.suppress(subprocess.TimeoutExpired):
            self._proc.wait(timeout=WAIT_S)
        return self._cache.load_overload(sig, target_context)

    def __getattr__(self, name: str):
        return getattr(self._cache, name)


@contextlib.contextmanager
def helped(decide, sig: tuple) -> Iterator[None]:
    """Within this block, a compilation that reaches ``decide`` for ``sig`` finds it compiled
    by a helper process (see the module's docstring); a no-op where no helper is wanted,
    ``decide`` is not the package's, or it is already compiled."""
    func = decide.py_func
    if not (_wanted() and func.__module__.startswith("uavintercept.")) or _in_cache(decide, sig):
        yield
        return
    try:
        payload = pickle.dumps((func.__module__, func.__qualname__, tuple(sig)))
    except Exception:  # a type that does not pickle: compile here
        yield
        return
    # the helper imports this very package (and so compiles from the same sources)
    root = str(Path(__file__).resolve().parents[2])
    path = os.environ.get("PYTHONPATH", "")
    env = {**os.environ, "PYTHONPATH": os.pathsep.join(p for p in (root, path) if p)}
    try:
        proc = subprocess.Popen(
            [sys.executable, "-m", "uavintercept.game.compile_helper"],
            stdin=subprocess.PIPE,
            stdout=subprocess.DEVNULL,
            stderr=subprocess.DEVNULL,
            env=env,
        )
    except OSError:  # no interpreter to start: compile here
        yield
        return
    try:
        proc.stdin.write(payload)
        proc.stdin.close()
    except OSError:
        pass
    own = decide._cache
    decide._cache = _AwaitHelper(own, proc)
    try:
        yield
    finally:
        decide._cache = own
        if proc.poll() is None:
            proc.kill()
        proc.wait()


def main() -> None:
    """The helper: compile the kernel named on standard input into the cache."""
    module, qualname, sig = pickle.loads(sys.stdin.buffer.read())
    decide = getattr(importlib.import_module(module), qualname)
    decide.compile(sig)


if __name__ == "__main__":
    main()
