"""The first compilation of a fused driver shared with a helper process (game.compile_helper):
the helper compiles the attackers' kernel into the cache, this process loads it, and the
numbers are the same."""

from __future__ import annotations

import json
import os
import subprocess
import sys

import numba
import pytest

from uavintercept.game import compile_helper

FIRST_RUN = """
import json, sys
from numba.core import event
from uavintercept.config.loading import load_scenario
from uavintercept.game.simulate import simulate

compiled = []
class Seen(event.Listener):
    def on_start(self, ev):
        f = ev.data["dispatcher"].py_func
        compiled.append(f.__module__ + "." + f.__qualname__)
    def on_end(self, ev):
        pass
event.register("numba:compile", Seen())
res = simulate(load_scenario("seed-fig8"), episodes=1)
print(json.dumps({"compiled": compiled, "end_time_s": res.episodes["end_time_s"].tolist()}))
"""


def first_run(cache, helper: str) -> dict:
    env = {**os.environ, "UAVINTERCEPT_CACHE_DIR": str(cache), compile_helper.ENV: helper}
    done = subprocess.run(
        [sys.executable, "-c", FIRST_RUN], env=env, capture_output=True, text=True, timeout=600
    )
    assert done.returncode == 0, done.stderr[-3000:]
    return json.loads(done.stdout.splitlines()[-1])


@pytest.mark.slow
@pytest.mark.skipif((os.cpu_count() or 1) < 2, reason="the helper runs only beside a free core")
def test_the_helper_compiles_the_attackers_kernel_and_the_numbers_are_the_same(tmp_path):
    from uavintercept.config.loading import load_scenario
    from uavintercept.game.simulate import simulate

    got = first_run(tmp_path / "cache", "1")
    kernel = "uavintercept.strategies.vo_evasion.decide"
    assert kernel not in got["compiled"], "this process compiled what the helper was to"
    assert "uavintercept.strategies.voronoi_defense.decide" in got["compiled"]
    assert list((tmp_path / "cache").rglob("vo_evasion.decide-*.nbi"))  # the helper's work
    here = simulate(load_scenario("seed-fig8"), episodes=1)
    assert got["end_time_s"] == here.episodes["end_time_s"].tolist()


def test_no_helper_where_none_is_wanted(monkeypatch):
    from uavintercept.strategies.vo_evasion import decide

    started = []
    monkeypatch.setattr(subprocess, "Popen", lambda *a, **k: started.append(a))
    sig = (numba.int64,)
    monkeypatch.setenv(compile_helper.ENV, "0")
    with compile_helper.helped(decide, sig):
        assert decide._cache.__class__.__name__ != "_AwaitHelper"
    monkeypatch.setenv(compile_helper.ENV, "1")
    user_kernel = numba.njit(cache=False)(lambda b: b)  # not the package's: compiled here
    with compile_helper.helped(user_kernel, sig):
        pass
    assert started == []


def test_a_failed_helper_leaves_the_compilation_to_this_process(tmp_path):
    """The stand-in cache waits for the helper, then asks the real cache, whatever the helper
    did (here it exits at once with an error); a lookup of another signature never waits."""

    class Cache:
        asked = []

        def load_overload(self, sig, target_context):
            self.asked.append(sig)
            return None

        def flush(self):
            return "flushed"

    proc = subprocess.Popen([sys.executable, "-c", "raise SystemExit(3)"])
    stand_in = compile_helper._AwaitHelper(Cache(), ("sig",), proc)
    assert stand_in.load_overload(("sig",), None) is None
    assert proc.returncode == 3 and Cache.asked == [("sig",)]
    assert stand_in.flush() == "flushed"  # everything else is the real cache's
    slow = subprocess.Popen([sys.executable, "-c", "import time; time.sleep(60)"])
    try:
        stand_in = compile_helper._AwaitHelper(Cache(), ("sig",), slow)
        assert stand_in.load_overload(("other",), None) is None
        assert slow.poll() is None  # it did not wait for the helper
    finally:
        slow.kill()
        slow.wait()
