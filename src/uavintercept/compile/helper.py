"""A second process that shares a first compilation, through Numba's public cache.

Numba compiles a driver and every function it calls one after the other, on one core. On a
driver's first compilation, :func:`share` starts a second Python process (the helper) that
compiles some of the driver's callees (``dispatcher.compile(signature)``) into the same
cache (``cache=True``) while this process compiles the others; this process then waits for
the helper's jobs (:meth:`Helper.wait`) before it compiles the driver, whose compilation
loads them from the cache. The compiled code is the same (a cached function keeps its LLVM
bitcode for inlining): only where the work is done changes. Jobs handed on after the
driver's (for a run that records episodes, the snapshot's Voronoi cells) run while this
process does the driver's own work; :func:`finish` waits for them before they are used.

A command that knows at once that it will compile (``uavintercept run`` on an installation
with nothing compiled yet) starts the helper before it loads the scenario
(:func:`start_early`): the helper's imports (about a second here) then overlap this
process's, and its jobs follow on its input once the game's types are known.

Nothing depends on the helper: if it cannot start, fails or is slow (after :data:`WAIT_S`),
this process compiles what it needs itself. It is used only where a second core is there to
run it, and not at all with ``UAVINTERCEPT_COMPILE_HELPER=0`` or ``NUMBA_DISABLE_JIT=1``.
A helper still at work when this process exits is stopped; one whose input ends (this
process gone) exits by itself.

The helper is started with this process's import path (so that it imports the same
package, from the same sources), imports the driver's modules (:data:`WARM`), then reads
its jobs, a pickled list of ``(module, qualified name, signature)``, compiles each and writes
a line after each.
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
from collections.abc import Sequence

from uavintercept.compile.jit import is_the_packages
from uavintercept.machine import cores

ENV = "UAVINTERCEPT_COMPILE_HELPER"
WAIT_S = 300.0  # longest wait for the helper, s (it takes some 12 s here)
WARM = "uavintercept.game.fused"  # what the helper imports before its jobs come
BOOT = (
    "import pickle, sys; sys.path[:] = pickle.load(sys.stdin.buffer); "
    "from uavintercept.compile.helper import main; main()"
)
_LOCK = threading.Lock()
_EARLY: list[subprocess.Popen] = []  # a helper started ahead of its jobs (at most one)
_RUNNING: list[Helper] = []  # stopped at exit


def wanted() -> bool:
    """Whether a helper is wanted here (a second core, the helper not turned off, code that
    is compiled at all)."""
    if os.environ.get("NUMBA_DISABLE_JIT", "0") not in ("", "0"):
        return False
    return os.environ.get(ENV, "1") != "0" and cores() >= 2


class Helper:
    """A running helper and how far it has got: it writes one line per job done.

    Attributes:
        proc: the process.
        jobs: its jobs' qualified names, in order.
        given: each job's place among the jobs :func:`share` was given (it leaves out a
            user's functions): a wait for the first ``n`` of those waits for these.
        done: the jobs done (every one once the process has ended).
    """

    def __init__(
        self, proc: subprocess.Popen, jobs: list[str], given: Sequence[int] | None = None
    ) -> None:
        self.proc, self.jobs = proc, jobs
        self.given = list(range(len(jobs)) if given is None else given)
        self.done = 0
        self._progress = threading.Condition()
        threading.Thread(target=self._read, daemon=True).start()

    def _read(self) -> None:
        for _ in self.proc.stdout or ():
            with self._progress:
                self.done += 1
                self._progress.notify_all()
        with contextlib.suppress(OSError):
            self.proc.stdout.close()
        self.proc.wait()
        with _LOCK:
            if self in _RUNNING:
                _RUNNING.remove(self)
        with self._progress:
            self.done = len(self.jobs)  # nothing more to wait for
            self._progress.notify_all()

    def wait(self, jobs: int | None = None, timeout: float = WAIT_S) -> bool:
        """Return once those of the first ``jobs`` jobs given to :func:`share` (None: all)
        that it handed on are done or the helper ended, or after ``timeout`` s; whether they
        are done."""
        want = len(self.jobs) if jobs is None else sum(1 for g in self.given if g < jobs)
        with self._progress:
            return self._progress.wait_for(lambda: self.done >= want, timeout=timeout)

    def stop(self) -> None:
        """End the process (its unfinished jobs are left to this process)."""
        if self.proc.poll() is None:
            self.proc.kill()
        self.proc.wait()


def share(jobs: Sequence[tuple]) -> Helper | None:
    """Start a helper compiling ``jobs`` into the cache, in order.

    Args:
        jobs: ``(dispatcher, signature)`` pairs; those that are not the package's functions
            are left out (a user's function is compiled where its errors are reported best).

    Returns:
        The helper, or None where none is wanted, no job is left, or none can start.
    """
    todo, given = [], []
    for place, (func, sig) in enumerate(jobs):
        if is_the_packages(func) and getattr(func, "stats", None) is not None:
            py = func.py_func
            todo.append((py.__module__, py.__qualname__, tuple(sig)))
            given.append(place)
    if not todo or not wanted():
        return None
    try:
        payload = pickle.dumps(todo)
    except Exception:  # a type that does not pickle: compile here
        return None
    proc = _with_jobs(payload)
    if proc is None:
        return None
    helper = Helper(proc, [qualname for _, qualname, _ in todo], given)
    with _LOCK:
        _RUNNING.append(helper)
    return helper


def finish(timeout: float = WAIT_S) -> None:
    """Wait for every running helper's jobs (before this process uses what they compile)."""
    with _LOCK:
        running = list(_RUNNING)
    for helper in running:
        helper.wait(timeout=timeout)


def start_early() -> None:
    """Start a helper now, ahead of its jobs (the next :func:`share`): it imports the package
    while this process loads its scenario. A no-op where no helper is wanted or one is
    waiting already."""
    with _LOCK:
        if _EARLY or not wanted():
            return
        proc = _spawn()
        if proc is not None:
            _EARLY.append(proc)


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


def _with_jobs(payload: bytes) -> subprocess.Popen | None:
    """A helper given ``payload`` (the pickled jobs) and the end of its input: the one
    started early if it is alive, else a new one; None where none can start."""
    with _LOCK:
        proc = _EARLY.pop() if _EARLY else None
    if proc is not None and proc.poll() is not None:  # the early one died: a new one
        _close_pipes(proc)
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


def _close_pipes(proc: subprocess.Popen) -> None:
    for pipe in (proc.stdin, proc.stdout):
        with contextlib.suppress(OSError):
            pipe.close()


def _stop_all() -> None:
    while _EARLY:  # never given jobs
        proc = _EARLY.pop()
        proc.kill()
        proc.wait()
        _close_pipes(proc)
    for helper in list(_RUNNING):
        helper.stop()


def _forget_all() -> None:
    """In a forked child: the parent's helpers are not its own (no thread reads them), so
    nothing waits for them or stops them; the child closes its copies of an early helper's
    pipes (that helper must see its input end when the parent goes) and gets a lock of its
    own (another thread may have held it)."""
    global _LOCK
    _LOCK = threading.Lock()
    while _EARLY:
        _close_pipes(_EARLY.pop())
    _RUNNING.clear()


atexit.register(_stop_all)
os.register_at_fork(after_in_child=_forget_all)


def main() -> None:
    """The helper: compile the jobs named on standard input (after the import path that
    :data:`BOOT` took) into the cache, one after the other, writing a line after each. The
    driver's modules are imported before the jobs come; no jobs at all (end of input):
    nothing."""
    importlib.import_module(WARM)
    try:
        jobs = pickle.load(sys.stdin.buffer)
    except EOFError:
        return
    for module, qualname, sig in jobs:
        getattr(importlib.import_module(module), qualname).compile(sig)
        print(qualname, flush=True)
