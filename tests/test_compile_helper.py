"""The first compilation of a fused driver shared with a helper process (compile.helper):
the helper compiles its share into Numba's cache, this process loads it from there, and the
numbers are the same."""

from __future__ import annotations

import json
import os
import subprocess
import sys
import time

import numba
import pytest

from uavintercept.compile import helper
from uavintercept.machine import cores

FIRST_RUN = """
import json, sys
from numba.core import event
from uavintercept.config.loading import load_scenario
from uavintercept.game.simulate import simulate
from uavintercept.rules.checked_geometry import voronoi_cell

compiled = []
class Seen(event.Listener):
    def on_start(self, ev):
        f = ev.data["dispatcher"].py_func
        compiled.append(f.__module__ + "." + f.__qualname__)
    def on_end(self, ev):
        pass
event.register("numba:compile", Seen())
res = simulate(load_scenario("seed-fig8"), episodes=1, record=1)
from uavintercept.compile.helper import finish
finish()  # (what run_files does before it draws the snapshot)
cell = voronoi_cell([1.0, 1.0], [[3.0, 3.0]], [[0, 0], [10, 0], [10, 10], [0, 10]])
print(json.dumps({
    "compiled": compiled,
    "end_time_s": res.episodes["end_time_s"].tolist(),
    "cell": cell.tolist(),
}))
"""


def empty_cache_env(tmp, helper_on: str) -> dict:
    """A process environment with an empty Numba cache and uavintercept cache under ``tmp``."""
    return {
        **os.environ,
        "NUMBA_CACHE_DIR": str(tmp / "numba"),
        "UAVINTERCEPT_CACHE_DIR": str(tmp / "uavintercept"),
        helper.ENV: helper_on,
    }


def first_run(tmp, helper_on: str) -> dict:
    env = empty_cache_env(tmp, helper_on)
    done = subprocess.run(
        [sys.executable, "-c", FIRST_RUN], env=env, capture_output=True, text=True, timeout=600
    )
    assert done.returncode == 0, done.stderr[-3000:]
    return json.loads(done.stdout.splitlines()[-1])


@pytest.mark.slow
@pytest.mark.skipif(cores() < 2, reason="the helper runs only beside a free core")
def test_the_helper_compiles_its_share_and_the_numbers_are_the_same(tmp_path):
    """From an empty cache: the helper compiles the attackers' kernel, the step's second
    stage and (for a recorded run) the snapshot's Voronoi cells; this process compiles the
    rest and loads those from the cache; the numbers are those of a first run compiled in
    one process."""
    got = first_run(tmp_path / "shared", "1")
    theirs = ("vo_evasion.decide", "step.after_decisions", "cell.site_cell")
    for name in theirs:
        mine = [c for c in got["compiled"] if c.endswith(name)]
        assert not mine, f"this process compiled {name}, the helper's to compile"
        assert list((tmp_path / "shared" / "numba").rglob(f"*{name}-*.nbi")), name
    assert "uavintercept.strategies.voronoi_kernels.decide" in got["compiled"]
    assert "uavintercept.game.step.before_decisions" in got["compiled"]
    alone = first_run(tmp_path / "alone", "0")  # everything compiled in one process
    assert "uavintercept.strategies.vo_evasion.decide" in alone["compiled"]
    assert (got["end_time_s"], got["cell"]) == (alone["end_time_s"], alone["cell"])


def _users_function(b):
    return b


def test_no_helper_where_none_is_wanted(monkeypatch):
    """Turned off, or given only a user's functions (compiled here, where their errors are
    reported best), no helper starts."""
    from uavintercept.rules.primitives import wrap_angle

    monkeypatch.setenv(helper.ENV, "0")
    assert not helper.wanted()
    assert helper.share([(wrap_angle, (numba.float64,))]) is None
    monkeypatch.setenv(helper.ENV, "1")
    user = numba.njit(cache=True)(_users_function)
    assert helper.share([(user, (numba.int64,))]) is None


def test_a_helper_that_fails_leaves_nothing_to_wait_for():
    """A helper that exits at once (with an error) counts as done with every job: waiting
    for it returns at once, and this process compiles what it needs itself."""
    proc = subprocess.Popen([sys.executable, "-c", "raise SystemExit(3)"], stdout=subprocess.PIPE)
    second = helper.Helper(proc, ["a", "b"])
    t0 = time.perf_counter()
    assert second.wait(timeout=60)
    assert time.perf_counter() - t0 < 30 and proc.wait() == 3


def test_a_wait_is_for_the_jobs_asked_for():
    """The helper writes a line per job done: a wait for its first two jobs returns when it
    has written two lines, not at its end; a wait for all of them times out meanwhile."""
    script = "import time; print('a', flush=True); print('b', flush=True); time.sleep(60)"
    proc = subprocess.Popen([sys.executable, "-c", script], stdout=subprocess.PIPE)
    try:
        second = helper.Helper(proc, ["a", "b", "c"])
        assert second.wait(2, timeout=30) and proc.poll() is None
        assert not second.wait(timeout=0.5)
    finally:
        second.stop()
    assert second.wait(timeout=30)  # it ended: nothing is left to wait for


def test_a_wait_counts_only_the_jobs_handed_on(monkeypatch):
    """``share`` leaves a user's function out (a plug-in's kernel): a wait for the first two
    jobs given (the driver's share: the attackers' kernel, the second stage) waits for the
    one handed on, not for a second that never comes (it waited WAIT_S, 300 s, for a
    plug-in attacker's first run)."""
    from uavintercept.rules.primitives import wrap_angle

    monkeypatch.setenv(helper.ENV, "1")
    user = numba.njit(cache=True)(_users_function)
    t0 = time.perf_counter()
    second = helper.share([(user, (numba.int64,)), (wrap_angle, (numba.float64,))])
    if second is None:
        pytest.skip("no helper here (fewer than two cores)")
    try:
        assert (second.jobs, second.given) == (["wrap_angle"], [1])
        assert second.wait(2, timeout=120)
        assert second.wait(1, timeout=0)  # (the user's job: nothing of it to wait for)
    finally:
        second.stop()
    assert time.perf_counter() - t0 < 100
    script = "import time; print('b', flush=True); time.sleep(60)"
    proc = subprocess.Popen([sys.executable, "-c", script], stdout=subprocess.PIPE)
    try:
        alive = helper.Helper(proc, ["b", "c"], given=[1, 3])  # jobs 0 and 2 left out
        assert alive.wait(2, timeout=30) and proc.poll() is None
        assert not alive.wait(4, timeout=0.5)
    finally:
        alive.stop()


EARLY = """
import json, sys, time
from numba import types
from numba.core import event
from uavintercept.compile import helper
from uavintercept.rules.primitives import closest_point_on_segment as func

compiled = []
class Seen(event.Listener):
    def on_start(self, ev):
        compiled.append(ev.data["dispatcher"].py_func.__qualname__)
    def on_end(self, ev):
        pass
event.register("numba:compile", Seen())
helper.start_early()
early = helper._EARLY[0].pid
if sys.argv[1] in ("jobs", "dead"):
    if sys.argv[1] == "dead":  # it died before its jobs came: a new helper takes them
        helper._EARLY[0].kill()
        helper._EARLY[0].wait()
    time.sleep(3)  # the helper has imported what it imports early, and waits for its jobs
    second = helper.share([(func, (types.float64,) * 6)])
    took = second.proc.pid
    assert helper._EARLY == [] and second.wait(timeout=120)
    func(0.0, 0.0, 1.0, 0.0, 1.0, 1.0)
    print(json.dumps({"early": early, "took": took, "compiled": compiled}))
else:
    print(json.dumps({"early": early}))
"""


def early_run(tmp, what: str) -> dict:
    env = empty_cache_env(tmp, "1")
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
    """``start_early`` starts the helper before its jobs are known: the next ``share`` hands
    its jobs to that process, which compiles them into the cache (this process loads them);
    where it died before they came, a new helper takes them."""
    got = early_run(tmp_path / "a", "jobs")
    assert got["took"] == got["early"]
    assert "closest_point_on_segment" not in got["compiled"]
    assert list((tmp_path / "a" / "numba").rglob("primitives.closest_point_on_segment-*.nbi"))
    assert not _alive(got["early"])
    dead = early_run(tmp_path / "b", "dead")  # the early one died: another takes them
    assert dead["took"] != dead["early"]
    assert "closest_point_on_segment" not in dead["compiled"]


@pytest.mark.skipif(cores() < 2, reason="the helper runs only beside a free core")
def test_an_early_helper_never_given_jobs_is_stopped(tmp_path):
    """A helper started early and never given jobs ends with this process; one whose input
    ends (this process gone without stopping it) ends by itself, having done nothing."""
    got = early_run(tmp_path, "none")
    assert not _alive(got["early"])
    proc = helper._spawn()
    proc.stdin.close()
    assert proc.wait(timeout=120) == 0
    assert proc.stdout.read() == b""
    proc.stdout.close()
