"""How uavintercept compiles its kernels, and where the compiled code is kept.

:data:`kernel` is the flavour of ``numba.njit`` for a per-episode function that a driver
plays inside its loop (the strategy kernel contract of ``docs/writing-a-strategy.md``, and
every per-episode rule function). It is compiled without reference counting (``_nrt=False``:
a call passes its arrays without touching their counts, so it must not allocate; scratch
arrays are passed in), without the GIL, and marked ``forceinline`` (LLVM ``alwaysinline``):
each array is passed as some ten scalars, so an out-of-line call with dozens of arrays would
spend hundreds of cycles on its arguments. A kernel gets no Python entry point (it is called
from compiled code only), which saves compile time. Scalar helpers are plain
``numba.njit(cache=True)`` functions.

Loops over the episodes of a batch are serial kernels: the fused driver runs one per core on
threads of its own (``game.fused``), and a Numba parallel region could not take the
NamedTuples of arrays the rules take anyway.

Compiled code is cached on disk (``cache=True``) under :func:`cache_dir`, keyed by the
sources it was compiled from: Numba keys a cache entry by its own file only, so after an edit
of a module that others import, the importers would run stale code. Here the key of every
function in the package's kernel sources (and in a generated driver) is a hash of all those
sources (:func:`source_stamp`): no edit can run stale compiled code.
``uavintercept cache clear`` removes it all.

Importing this module applies the package's compile settings (``compile_settings``: LLVM's
level and vectorizer, and three settings that save compile time without changing a result).

It also loads Intel TBB from the environment's ``lib/`` where the ``tbb``
wheel puts it, so that Numba's ``tbb`` threading layer loads in a plain virtual environment
for a user's kernels that use ``prange`` (Numba looks only on the system's library path, and
silently falls back to OpenMP, which stalls for milliseconds per parallel region when the
other core is busy).
"""

from __future__ import annotations

import ctypes
import functools
import hashlib
import os
import sys
import threading
import time
from pathlib import Path

import numba
from numba.core import caching

from uavintercept import compile_settings
from uavintercept.cache_paths import (  # noqa: F401 (re-exported: the cache's places)
    PACKAGE_DIR,
    cache_dir,
    checkout_key,
    compiled_dir,
)

kernel = numba.njit(
    cache=True,
    nogil=True,
    _nrt=False,
    forceinline=True,
    no_cpython_wrapper=True,  # (called from compiled code only: no Python entry is built)
    no_cfunc_wrapper=True,
)


KERNEL_SOURCES = (
    "jit.py",
    "compile_settings.py",
    "defaults.py",
    "config",
    "game",
    "rules",
    "strategies",
    "hj",
)


@functools.cache
def package_stamp() -> str:
    """A hash of every source file that kernels can be compiled from (:data:`KERNEL_SOURCES`),
    with the versions of Python and Numba: an edit of any of them starts the cache afresh."""
    digest = hashlib.sha256(f"{sys.version}|{numba.__version__}".encode())
    for name in KERNEL_SOURCES:
        top = PACKAGE_DIR / name
        files = [top] if top.is_file() else sorted(top.rglob("*.py"))
        for path in files:
            digest.update(str(path.relative_to(PACKAGE_DIR)).encode())
            digest.update(path.read_bytes())
    return digest.hexdigest()


def source_stamp(py_file: str) -> str:
    """The cache key of a function in ``py_file``: :func:`package_stamp` for the package's
    files, and for a generated driver also its own text (which names the hashes of the
    strategy kernels it calls, see ``game.compose``)."""
    stamp = package_stamp()
    if not os.path.realpath(py_file).startswith(str(PACKAGE_DIR) + os.sep):
        with open(py_file, "rb") as f:
            stamp += hashlib.sha256(f.read()).hexdigest()
    return stamp


class SourceTreeLocator(caching._CacheLocator):
    """Numba cache locator for the package's own files and for generated drivers: the cache
    lives in :func:`compiled_dir`, and its stamp is :func:`source_stamp`."""

    def __init__(self, py_func, py_file: str) -> None:
        self._py_file = py_file
        self._lineno = py_func.__code__.co_firstlineno
        path = Path(py_file).resolve()
        if path.is_relative_to(PACKAGE_DIR):
            sub = Path("package") / path.parent.relative_to(PACKAGE_DIR)
        else:
            sub = Path("generated")
        self._cache_path = compiled_dir() / sub

    def get_cache_path(self) -> str:
        return str(self._cache_path)

    def get_source_stamp(self) -> str:
        return source_stamp(self._py_file)

    def get_disambiguator(self) -> str:
        return str(self._lineno)

    @classmethod
    def from_function(cls, py_func, py_file: str):
        path = Path(py_file).resolve()
        if not (path.is_relative_to(PACKAGE_DIR) or path.is_relative_to(generated_dir())):
            return None
        locator = cls(py_func, py_file)
        try:
            locator.ensure_cache_path()
        except OSError:
            return None  # not writable: Numba's own locators take over
        return locator


def generated_dir() -> Path:
    """Where generated drivers are written (``game.compose``)."""
    return compiled_dir() / "modules"


def _install_locator() -> None:
    classes = caching.CacheImpl._locator_classes
    if SourceTreeLocator not in classes:
        classes.insert(0, SourceTreeLocator)


def _preload_tbb() -> None:
    """Load ``libtbb.so.12`` from the environment where the ``tbb`` wheel installs it."""
    if not sys.platform.startswith("linux"):
        return
    for prefix in dict.fromkeys((sys.prefix, sys.exec_prefix, sys.base_prefix)):
        lib = Path(prefix) / "lib" / "libtbb.so.12"
        if lib.exists():
            try:
                ctypes.CDLL(str(lib), mode=ctypes.RTLD_GLOBAL)
                return
            except OSError:
                continue


class CompileClock:
    """Seconds spent compiling (Numba's outermost compilations) while the clock is on::

    with CompileClock() as clock:
        ...
    clock.seconds
    """

    def __init__(self) -> None:
        self.seconds = 0.0
        self._depth = threading.local()
        self._listener = None

    def __enter__(self) -> CompileClock:
        from numba.core import event

        clock = self

        class Listener(event.Listener):
            def on_start(self, ev) -> None:
                depth = getattr(clock._depth, "n", 0)
                if depth == 0:
                    clock._depth.start = time.perf_counter()
                clock._depth.n = depth + 1

            def on_end(self, ev) -> None:
                clock._depth.n -= 1
                if clock._depth.n == 0:
                    clock.seconds += time.perf_counter() - clock._depth.start

        self._listener = Listener()
        event.register("numba:compile", self._listener)
        return self

    def __exit__(self, *exc) -> None:
        from numba.core import event

        event.unregister("numba:compile", self._listener)


_install_locator()
_preload_tbb()
compile_settings.apply()
