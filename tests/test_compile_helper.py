"""The first compilation of a fused driver shared with a helper process (game.compile_helper):
the helper compiles the attackers' kernel into the cache, this process loads it, and the
numbers are the same."""

from __future__ import annotations

import json
import os
import subprocess
import sys
import time

import numba
import pytest

from uavintercept.game import compile_helper, helper_process
from uavintercept.machine import cores

FIRST_RUN = """
import json, sys
from numba.core import event
from uavintercept.config.loading import load_scenario
from uavintercept.game.simulate import simulate
from uavintercept.rules.capture.resolve import resolve_episode
from uavintercept.rules.geometry import voronoi_cell
from uavintercept.rules.motion import move_episode
from uavintercept.rules.sensing.tracks import sense_episode
from uavintercept.strategies import voronoi_defense

compiled = []
class Seen(event.Listener):
    def on_start(self, ev):
        f = ev.data["dispatcher"].py_func
        compiled.append(f.__module__ + "." + f.__qualname__)
    def on_end(self, ev):
        pass
event.register("numba:compile", Seen())
res = simulate(load_scenario("seed-fig8"), episodes=1, record=1)
cell = voronoi_cell([1.0, 1.0], [[3.0, 3.0]], [[0, 0], [10, 0], [10, 10], [0, 10]])
callees = (voronoi_defense.decide, sense_episode, move_episode, resolve_episode)
print(json.dumps({
    "compiled": compiled,
    "end_time_s": res.episodes["end_time_s"].tolist(),
    "overloads": {f.py_func.__module__ + "." + f.__name__: len(f.overloads) for f in callees},
    "cell": cell.tolist(),
}))
"""


def first_run(cache, helper: str) -> dict:
    env = {**os.environ, "UAVINTERCEPT_CACHE_DIR": str(cache), helper_process.ENV: helper}
    done = subprocess.run(
        [sys.executable, "-c", FIRST_RUN], env=env, capture_output=True, text=True, timeout=600
    )
    assert done.returncode == 0, done.stderr[-3000:]
    return json.loads(done.stdout.splitlines()[-1])


@pytest.mark.slow
@pytest.mark.skipif(cores() < 2, reason="the helper runs only beside a free core")
def test_the_helper_compiles_its_share_and_the_numbers_are_the_same(tmp_path):
    """From an empty cache: the helper compiles the attackers' kernel, the moves and (for a
    recorded run) the snapshot's Voronoi cells; this process compiles the rest, each callee
    of the driver once (``fused.driver_callees`` types them as the driver calls them), and
    the numbers are this process's."""
    from uavintercept.config.loading import load_scenario
    from uavintercept.game.simulate import simulate
    from uavintercept.rules.geometry import voronoi_cell

    got = first_run(tmp_path / "cache", "1")
    helpers = ("vo_evasion.decide", "motion.move_episode", "cell.site_cell")
    for name in helpers:
        mine = [c for c in got["compiled"] if c.endswith(name)]
        assert not mine, f"this process compiled {name}, the helper's to compile"
    assert "uavintercept.strategies.voronoi_defense.decide" in got["compiled"]
    assert set(got["overloads"].values()) == {1}, got["overloads"]
    for stem in ("vo_evasion.decide-", "motion.move_episode-", "cell.site_cell-"):
        assert list((tmp_path / "cache").rglob(f"{stem}*.nbi")), stem  # the helper's work
    here = simulate(load_scenario("seed-fig8"), episodes=1)
    assert got["end_time_s"] == here.episodes["end_time_s"].tolist()
    cell = voronoi_cell([1.0, 1.0], [[3.0, 3.0]], [[0, 0], [10, 0], [10, 10], [0, 10]])
    assert got["cell"] == cell.tolist()
    alone = first_run(tmp_path / "alone", "0")  # everything compiled in one process
    assert "uavintercept.strategies.vo_evasion.decide" in alone["compiled"]
    assert (got["end_time_s"], got["cell"]) == (alone["end_time_s"], alone["cell"])


def _users_kernel(b):
    return b


@pytest.mark.skipif(cores() < 2, reason="below two cores none is ever wanted")
def test_no_helper_where_none_is_wanted(monkeypatch):
    from uavintercept.strategies.vo_evasion import decide

    started = []
    monkeypatch.setattr(subprocess, "Popen", lambda *a, **k: started.append(a))
    sig = (numba.int64,)
    monkeypatch.setenv(helper_process.ENV, "0")
    with compile_helper.helped(decide, sig):
        assert decide._cache.__class__.__name__ != "_AwaitHelper"
    monkeypatch.setenv(helper_process.ENV, "1")
    user_kernel = numba.njit(cache=True)(_users_kernel)  # not the package's: compiled here
    with compile_helper.helped(user_kernel, sig):
        pass
    assert started == []


SIG, OTHER = (numba.int64,), (numba.float64,)  # two signatures


class _Cache:
    """A function's cache as the stand-in sees it."""

    def __init__(self) -> None:
        self.asked = []

    def load_overload(self, sig, target_context):
        self.asked.append(sig)
        return None

    def flush(self):
        return "flushed"


class _Func:
    def __init__(self) -> None:
        self._cache = _Cache()


def test_a_failed_helper_leaves_the_compilation_to_this_process():
    """The stand-in cache waits for the helper, then asks the real cache, whatever the helper
    did (here it exits at once with an error), and puts the real cache back; a lookup of
    another signature never waits."""
    func = _Func()
    cache = func._cache
    proc = subprocess.Popen([sys.executable, "-c", "raise SystemExit(3)"], stdout=subprocess.PIPE)
    helper = compile_helper._Helper(proc)
    stand_in = compile_helper._AwaitHelper(func, SIG, helper)
    func._cache = stand_in
    helper.start_reading()
    assert stand_in.load_overload(SIG, None) is None
    assert proc.poll() is not None  # it waited for the helper's end
    assert proc.wait() == 3 and cache.asked == [SIG]
    assert func._cache is cache  # the function has its own cache again
    assert stand_in.flush() == "flushed"  # everything else is the real cache's
    slow = subprocess.Popen(
        [sys.executable, "-c", "import time; time.sleep(60)"], stdout=subprocess.PIPE
    )
    try:
        helper = compile_helper._Helper(slow)
        helper.start_reading()
        stand_in = compile_helper._AwaitHelper(_Func(), SIG, helper)
        assert stand_in.load_overload(OTHER, None) is None
        assert slow.poll() is None  # it did not wait for the helper
    finally:
        slow.kill()
        slow.wait()


def test_a_lookup_waits_for_its_own_job_only():
    """The helper writes a line per job done: a function's lookup waits for its own job's
    line (here the second), not for the helper's end; after its end nothing waits."""
    script = "import time; print('a', flush=True); print('b', flush=True); time.sleep(60)"
    proc = subprocess.Popen([sys.executable, "-c", script], stdout=subprocess.PIPE)
    try:
        helper = compile_helper._Helper(proc)
        func = _Func()
        cache = func._cache
        func._cache = compile_helper._AwaitHelper(func, SIG, helper, job=1)
        helper.start_reading()
        t0 = time.perf_counter()
        func._cache.load_overload(SIG, None)
        assert time.perf_counter() - t0 < 30 and proc.poll() is None
        assert helper.done == 2 and func._cache is cache
    finally:
        proc.kill()
        proc.wait()
    helper.wait_for(5, timeout=30)  # it ended: no job is left to wait for
    assert helper.done > 5


EARLY = """
import json, os, sys, time
from numba import types
from numba.core import event
from uavintercept.game import compile_helper, helper_process
from uavintercept.rules.geom import closest_point_on_segment as func

compiled = []
class Seen(event.Listener):
    def on_start(self, ev):
        compiled.append(ev.data["dispatcher"].py_func.__qualname__)
    def on_end(self, ev):
        pass
event.register("numba:compile", Seen())
helper_process.start_early()
early = helper_process._EARLY[0].pid
if sys.argv[1] in ("jobs", "dead"):
    if sys.argv[1] == "dead":  # it died before its jobs came: a new helper takes them
        helper_process._EARLY[0].kill()
        helper_process._EARLY[0].wait()
    time.sleep(3)  # the helper has imported what it imports early, and waits for its jobs
    with compile_helper.helped(func, (types.float64,) * 6) as helping:
        took = [h.proc.pid for h in compile_helper._RUNNING]
        assert helping and helper_process._EARLY == []
        func(0.0, 0.0, 1.0, 0.0, 1.0, 1.0)
    print(json.dumps({"early": early, "took": took, "compiled": compiled}))
else:
    print(json.dumps({"early": early}))
"""


def early_run(cache, what: str) -> dict:
    env = {**os.environ, "UAVINTERCEPT_CACHE_DIR": str(cache), helper_process.ENV: "1"}
    done = subprocess.run(
        [sys.executable, "-c", EARLY, what], env=env, capture_output=True, text=True, timeout=300
    )
    assert done.returncode == 0, done.stderr[-3000:]
    return json.loads(done.stdout.splitlines()[-1])


def _alive(pid: int) -> bool:
    try:
        os.kill(pid, 0)
    except ProcessLookupError:
        return False
    return True


@pytest.mark.skipif(cores() < 2, reason="the helper runs only beside a free core")
def test_an_early_helper_takes_the_next_jobs(tmp_path):
    """``start_early`` starts the helper before its jobs are known: the next first compilation
    hands its jobs to that process, waiting for them, which compiles them (not this one);
    where it died before they came, a new helper takes them."""
    got = early_run(tmp_path / "cache", "jobs")
    assert got["took"] == [got["early"]]
    assert "closest_point_on_segment" not in got["compiled"]
    assert list((tmp_path / "cache").rglob("geom.closest_point_on_segment-*.nbi"))
    assert not _alive(got["early"])
    dead = early_run(tmp_path / "other", "dead")  # the early one died: another takes them
    assert len(dead["took"]) == 1 and dead["took"] != [dead["early"]]
    assert "closest_point_on_segment" not in dead["compiled"]


@pytest.mark.skipif(cores() < 2, reason="the helper runs only beside a free core")
def test_an_early_helper_never_given_jobs_is_stopped(tmp_path):
    """A helper started early and never given jobs ends with this process; one whose input
    ends (this process gone without stopping it) ends by itself, having done nothing."""
    got = early_run(tmp_path / "cache", "none")
    assert not _alive(got["early"])
    proc = helper_process._spawn()
    proc.stdin.close()
    assert proc.wait(timeout=120) == 0
    assert proc.stdout.read() == b""
    proc.stdout.close()
