"""The second process of a shared first compilation (``game.compile_helper``): how it is
started, given its jobs and stopped, and what it runs.

It is started with this process's import path (so that it imports the same package, from
the same sources), imports the driver's modules, then reads its jobs, a pickled list of
``(module, qualified name, signature)``, from its input, compiles each into the cache and
writes a line after each. :func:`start_early` starts it before its jobs are known (its
imports then overlap this process's); :func:`with_jobs` hands the jobs to that one, or to a
new one. One never given jobs is stopped at exit, and one whose input ends (this process
gone) ends by itself. A helper is wanted only where a second core is there to run it, and
not at all with ``UAVINTERCEPT_COMPILE_HELPER=0`` or ``NUMBA_DISABLE_JIT=1``.
"""

from __future__ import annotations

import atexit
import contextlib
import importlib
import os
import pickle
import subprocess
import sys
import threading

import numba

from uavintercept.machine import cores

ENV = "UAVINTERCEPT_COMPILE_HELPER"
# its first line: take this process's import path, then run :func:`main`
BOOT = (
    "import pickle, sys; sys.path[:] = pickle.load(sys.stdin.buffer); "
    "from uavintercept.game.helper_process import main; main()"
)
_LOCK = threading.Lock()
_EARLY: list[subprocess.Popen] = []  # a helper started ahead of its jobs (at most one)


def wanted() -> bool:
    """Whether a helper is wanted here (a second core, the helper not turned off)."""
    if numba.config.DISABLE_JIT:  # nothing is compiled
        return False
    return os.environ.get(ENV, "1") != "0" and cores() >= 2


def _spawn() -> subprocess.Popen | None:
    """A new helper process, given this process's import path; None where none can start."""
    try:
        proc = subprocess.Popen(
            [sys.executable, "-c", BOOT],
            stdin=subprocess.PIPE,
            stdout=subprocess.PIPE,
            stderr=subprocess.DEVNULL,
        )
    except OSError:  # no interpreter to start: compile here
        return None
    with contextlib.suppress(OSError):  # (it died at once: its jobs find it ended)
        proc.stdin.write(pickle.dumps(list(sys.path)))
        proc.stdin.flush()
    return proc


def start_early() -> None:
    """Start a helper now, ahead of its jobs (the next :func:`with_jobs`): it imports the
    package while this process loads its scenario. A no-op where no helper is wanted or one
    is waiting already."""
    with _LOCK:
        if _EARLY or not wanted():
            return
        proc = _spawn()
        if proc is not None:
            _EARLY.append(proc)


def with_jobs(payload: bytes) -> subprocess.Popen | None:
    """A helper given ``payload`` (the pickled jobs) and the end of its input: the one
    started early if it is alive, else a new one; None where none can start."""
    with _LOCK:
        proc = _EARLY.pop() if _EARLY else None
    if proc is not None and proc.poll() is not None:  # the early one died: a new one
        close_pipes(proc)
        proc = None
    if proc is None:
        proc = _spawn()
        if proc is None:
            return None
    with contextlib.suppress(OSError):  # (it died: its reader finds it ended)
        proc.stdin.write(payload)
    with contextlib.suppress(OSError):
        proc.stdin.close()
    return proc


def close_pipes(proc: subprocess.Popen) -> None:
    """Close this process's ends of a helper's pipes."""
    for pipe in (proc.stdin, proc.stdout):
        with contextlib.suppress(OSError):
            pipe.close()


def _stop_early() -> None:
    while _EARLY:  # never given jobs
        proc = _EARLY.pop()
        proc.kill()
        proc.wait()
        close_pipes(proc)


def _forget_early() -> None:
    """In a forked child: close its copies of an early helper's pipes (that helper must see
    its input end when the parent goes), with a lock of its own (another thread may have
    held it)."""
    global _LOCK
    _LOCK = threading.Lock()
    while _EARLY:
        close_pipes(_EARLY.pop())


atexit.register(_stop_early)
os.register_at_fork(after_in_child=_forget_early)


def main() -> None:
    """The helper: compile the jobs named on standard input (after the import path that
    :data:`BOOT` took) into the cache, one after the other, writing a line after each.
    The driver's modules, which every kernel's calls use, are imported before the jobs
    come (:func:`start_early` sends them later); no jobs at all (end of input): nothing."""
    importlib.import_module("uavintercept.game.fused")
    try:
        jobs = pickle.load(sys.stdin.buffer)
    except EOFError:
        return
    for module, qualname, sig in jobs:
        getattr(importlib.import_module(module), qualname).compile(sig)
        print(qualname, flush=True)
