"""The same seed gives the same numbers with NumPy's AVX-512 code and without it
(``uavintercept.libm``).

NumPy's ``arctan2`` runs SIMD code of its own on an AVX-512 CPU and the C library's on an
AVX2 one; the game's Python side takes its bearings from the C library, as the kernels do,
so a game played with NumPy's x86-64-v4 code off (``NPY_DISABLE_CPU_FEATURES``, in a process
of its own) ends at the same instants, bit for bit, as one played with it on.

Both play with OpenBLAS's Haswell kernels (``OPENBLAS_CORETYPE=Haswell``, as this
environment sets it and as the committed figures were made): OpenBLAS picks its kernels by
the CPU too, and the search plans' matrix products (``rules.search.sweep``) round otherwise
with another CPU's (seen here: swarm-8v4 ends 3e-10 s apart with this AMD EPYC's own, and
the study's scenario elsewhere with the Sandybridge kernels, which have no FMA).
"""

from __future__ import annotations

import json
import math
import os
import subprocess
import sys

import numpy as np
import pytest
from numpy.lib.introspect import opt_func_info

from uavintercept.libm import arctan2

V4_OFF = "X86_V4 AVX512_ICL AVX512_SPR"  # NumPy 2.4's names of the AVX-512 groups
GAME = """
import json, sys
from uavintercept import simulate
from uavintercept.config.loading import load_scenario
out = {}
for name, strategy in [("seed-montecarlo", "pure-pursuit"), ("swarm-8v4", "voronoi-defense")]:
    s = load_scenario(name).replace(**{"defenders.strategy": strategy})
    out[name] = simulate(s, episodes=3, batch_size=3).episodes["end_time_s"].tolist()
json.dump(out, sys.stdout)
"""


def numpy_arctan2_runs(group: str) -> bool:
    """Whether NumPy's float64 ``arctan2`` runs its ``group`` code on this CPU."""
    info = opt_func_info(func_name="arctan2", signature="float64")
    return info.get("arctan2", {}).get("ddd", {}).get("current") == group


def test_arctan2_is_the_c_librarys_element_by_element():
    rng = np.random.default_rng(7)
    y, x = rng.uniform(-5, 5, (40, 3)), rng.uniform(-5, 5, 3)
    got = arctan2(y, x)
    assert got.dtype == np.float64 and got.shape == (40, 3)
    want = [[math.atan2(y[i, j], x[j]) for j in range(3)] for i in range(40)]
    assert got.tolist() == want
    assert arctan2(0.0, -1.0).shape == () and float(arctan2(0.0, -1.0)) == math.pi


def _play(env: dict[str, str]) -> dict:
    done = subprocess.run([sys.executable, "-c", GAME], env=env, capture_output=True, text=True,
                          timeout=600, check=True)  # fmt: skip
    return json.loads(done.stdout)


@pytest.mark.skipif(not numpy_arctan2_runs("X86_V4"), reason="NumPy runs no AVX-512 arctan2 here")
def test_a_game_ends_alike_with_numpys_avx512_code_off_and_on():
    env = {k: v for k, v in os.environ.items() if k != "NPY_DISABLE_CPU_FEATURES"}
    env["OPENBLAS_CORETYPE"] = "Haswell"
    on = _play(env)
    off = _play({**env, "NPY_DISABLE_CPU_FEATURES": V4_OFF})
    assert off == on
