"""The package's own compile settings, applied while (and only while) Numba compiles one of
the package's functions.

The kernels are scalar code over a handful of agents. Numba's defaults (LLVM's level 3 with
the loop vectorizer) compile them about a third slower, and the vectorizer's runtime checks
on loops of four agents make the fused step some 15% slower, than LLVM's level 1 without
the loop vectorizer (``docs/performance.md``). Neither changes a result: without fast-math
every level gives the same IEEE operations.

Numba has no per-function optimisation level, but it reads ``numba.config.OPT`` and
``LOOP_VECTORIZE`` each time it builds an LLVM pass pipeline, and lets a program set them
at run time (``numba.core.config``: "This lets the user modify values directly in the
config module"). So a listener of Numba's ``numba:compile`` event (its public event API)
sets them when a compilation of the package's functions starts and puts the process's
values back when it ends. Numba sends that event inside its global compiler lock, so no
other compilation of the process runs meanwhile: a user's function is never compiled with
these settings, whatever thread compiles it, and after any compilation of the package every
``numba.config`` value is what the process had (``tests/test_house.py``). A function the
package's compilation compiles on the way (a user's strategy kernel inlined into a driver)
is part of it. The process's own choice wins: with ``NUMBA_OPT`` or ``NUMBA_LOOP_VECTORIZE``
in the environment, nothing is changed.
"""

from __future__ import annotations

import os
import threading

import numba
from numba.core import event

SETTINGS = {"OPT": 1, "LOOP_VECTORIZE": 0}
"""``numba.config`` values while the package compiles (LLVM's level 1, no loop vectorizer)."""
ENVIRONMENT = ("NUMBA_OPT", "NUMBA_LOOP_VECTORIZE")
PREFIXES = ("uavintercept.", "uavintercept_composed.")  # the package's and its drivers' modules


def is_the_packages(dispatcher) -> bool:
    """Whether a compilation of ``dispatcher`` is one of the package's (a function of the
    package, or a driver it composed)."""
    module = getattr(getattr(dispatcher, "py_func", None), "__module__", None) or ""
    return module.startswith(PREFIXES)


class PackageSettings(event.Listener):
    """Applies :data:`SETTINGS` for the outermost compilation of a package function."""

    def __init__(self) -> None:
        self._local = threading.local()

    def on_start(self, ev) -> None:
        state = self._local
        depth = getattr(state, "depth", 0)
        state.depth = depth + 1
        if depth or not is_the_packages(ev.data.get("dispatcher")):
            return
        if any(name in os.environ for name in ENVIRONMENT):
            return
        state.saved = {name: getattr(numba.config, name) for name in SETTINGS}
        for name, value in SETTINGS.items():
            setattr(numba.config, name, value)

    def on_end(self, ev) -> None:
        state = self._local
        state.depth -= 1
        saved = getattr(state, "saved", None)
        if state.depth == 0 and saved is not None:
            for name, value in saved.items():
                setattr(numba.config, name, value)
            state.saved = None


event.register("numba:compile", PackageSettings())  # (once: a module is imported once)
