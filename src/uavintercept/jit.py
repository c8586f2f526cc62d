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

Importing this module turns Numba's loop vectorizer off unless ``NUMBA_LOOP_VECTORIZE`` is
set, and sets LLVM's optimisation level to 1 unless ``NUMBA_OPT`` is set: the kernels are
scalar code; the vectorizer cost a quarter of the first compilation and level 3 another fifth,
for no measurable speed, and neither changes a result (no fast-math: the same instructions'
IEEE semantics at every level; ``benchmarks/first_contact.py``, ``docs/performance.md``).
Both are process-wide Numba settings, read when Numba compiles its first function.

It also caps how many operands LLVM's instruction selector merges into one memory-ordering
node (``-combiner-tokenfactor-inline-limit`` to :data:`TOKENFACTOR_LIMIT`): a fused driver
takes some 1,200 scalar arguments, most on the stack, and merging the chains of their loads
is quadratic work in LLVM's code generator; the cap only forgoes a scheduling freedom between
memory accesses, it changes no instruction's semantics, so no result.

It also gives Numba's compilation flags (``numba.core.targetconfig.TargetConfig``) an
equality test and a hash that do not build a dict of every option at each call
(:func:`_quick_flags`): Numba compares the flags of a compilation at every lookup of an
overloaded function's implementation, tens of thousands of times in a first compilation of
the study's driver. The answers are Numba's own.

And it optimises the LLVM module of a function without a Python entry (a :data:`kernel`)
once at LLVM's level, not twice as Numba does for every function
(:func:`_one_pass_for_kernels`): a kernel's own machine code never runs, its optimised IR is
inlined into a driver, whose module still gets Numba's two rounds (its speed needs them).
What each of these three saves: ``benchmarks/compile_settings.py`` and
``docs/performance.md``, "The first compilation".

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
from numba.core import caching, codegen, targetconfig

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


KERNEL_SOURCES = ("jit.py", "defaults.py", "config", "game", "rules", "strategies", "hj")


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


TOKENFACTOR_LIMIT = 128
"""LLVM's ``-combiner-tokenfactor-inline-limit`` for every compilation (LLVM's own: 2048)."""


def _light_llvm() -> None:
    if "NUMBA_LOOP_VECTORIZE" not in os.environ:
        numba.config.LOOP_VECTORIZE = 0
    if "NUMBA_OPT" not in os.environ:
        numba.config.OPT = type(numba.config.OPT)(1)  # Numba's level type (an int)
    import llvmlite.binding as llvm

    llvm.set_option("uavintercept", f"-combiner-tokenfactor-inline-limit={TOKENFACTOR_LIMIT}")


def _quick_flags() -> None:
    """Numba's ``TargetConfig.__eq__`` and ``__hash__``, with the same answers for less work.

    Numba's own compare ``values()`` (a new dict of every option's value, each read through a
    property) and hash the sorted option names. Two configs of one class are equal when each
    option set in either has the same value in both, its default where it is not set (an
    option set in neither is the default in both); the hash is the same tuple's hash as
    Numba's, kept per class.
    """
    cls = targetconfig.TargetConfig
    numba_eq = cls.__eq__
    if getattr(numba_eq, "_uavintercept", False):
        return
    hashes: dict[type, int] = {}

    def __eq__(self, other):  # noqa: N807 (Numba's method)
        if type(other) is not type(self):
            return numba_eq(self, other)
        mine, theirs = self._values, other._values
        if mine == theirs:
            return True
        options = self.options
        return all(
            mine.get(k, options[k].default) == theirs.get(k, options[k].default)
            for k in mine.keys() | theirs.keys()
        )

    def __hash__(self):  # noqa: N807
        kind = type(self)
        if kind not in hashes:
            hashes[kind] = hash(tuple(sorted(self.options)))
        return hashes[kind]

    __eq__._uavintercept = True
    __eq__.numba, __hash__.numba = numba_eq, cls.__hash__  # (Numba's, for tests and benchmarks)
    cls.__eq__, cls.__hash__ = __eq__, __hash__


def _has_python_entry(module) -> bool:
    """Whether an LLVM module defines a Python or C entry point (Numba's ``cpython.`` and
    ``cfunc.`` wrappers, mangled ``_ZN7cpython`` and ``_ZN5cfunc``)."""
    return any(
        fn.name.startswith(("_ZN7cpython", "_ZN5cfunc")) and not fn.is_declaration
        for fn in module.functions
    )


def _one_pass_for_kernels() -> None:
    """Numba's ``CPUCodeLibrary._optimize_final_module`` with its first round only (its
    "cheap" module pipeline) for a module without an entry point; Numba's own for the rest.

    Numba runs its module pipeline twice: once to inline reference-count operations into one
    function, then again after pruning them. A module without an entry point (a kernel, or an
    implementation Numba compiles for an overload) is only linked into its callers' modules,
    where both rounds run again over it; a second round in its own module is work repeated.
    """
    cls = codegen.CPUCodeLibrary
    numba_optimize = cls._optimize_final_module
    if getattr(numba_optimize, "_uavintercept", False):
        return

    def _optimize_final_module(self) -> None:
        if not numba.config.LLVM_REFPRUNE_PASS or _has_python_entry(self._final_module):
            numba_optimize(self)
            return
        cg = self._codegen
        mpm, pb = cg._module_pass_manager(
            loop_vectorize=cg._loopvect, slp_vectorize=False, opt=cg._opt_level, cost="cheap"
        )
        with self._recorded_timings.record("Module passes (one round, a kernel)", pb):
            mpm.run(self._final_module, pb)

    _optimize_final_module._uavintercept = True
    _optimize_final_module.numba = numba_optimize  # (Numba's, for benchmarks)
    cls._optimize_final_module = _optimize_final_module


_install_locator()
_preload_tbb()
_light_llvm()
_quick_flags()
_one_pass_for_kernels()
