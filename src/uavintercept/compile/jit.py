"""The decorators of the package's Numba functions: :func:`njit` and :func:`kernel`.

Both compile with ``cache=True`` and register a function of this package with
``compile.cache.check_sources``, so that its cached code is never older than the package's
sources. The options are each function's own; the LLVM settings the package's functions are
compiled with apply while they compile only (``compile.settings``).

:func:`kernel` is the flavour for a per-episode function that a driver plays inside its loop
(every per-episode rule function, and the strategy kernel contract of
``docs/writing-a-strategy.md``): compiled without the GIL, without reference counting
(``_nrt=False``: a call passes its arrays without touching their counts, so it must not
allocate; scratch arrays are passed in), marked ``forceinline`` (LLVM ``alwaysinline``: each
array is passed as some ten scalars, so an out-of-line call with dozens of arrays would spend
hundreds of cycles on its arguments), and without a Python or C entry point (it is called
from compiled code only, which saves compile time). ``_nrt`` is the one option here that
Numba does not document; without it the study's step runs 2.8 to 4.5 times slower
(``docs/performance.md``), and a Numba release that dropped it fails the test suite at once.
"""

from __future__ import annotations

import numba

from uavintercept.compile import settings  # noqa: F401 (the package's own compile settings)
from uavintercept.compile.cache import check_sources

KERNEL_OPTIONS = dict(
    cache=True,
    nogil=True,
    _nrt=False,
    forceinline=True,
    no_cpython_wrapper=True,
    no_cfunc_wrapper=True,
)
"""``numba.njit``'s options of a :func:`kernel`."""


def registered(dispatcher):
    """``dispatcher`` (a Numba function), its cache directory checked against the package's
    sources if it is one of the package's functions (a user's is Numba's alone)."""
    py_func = getattr(dispatcher, "py_func", None)
    stats = getattr(dispatcher, "stats", None)  # (absent under NUMBA_DISABLE_JIT=1)
    if py_func is not None and stats is not None and is_the_packages(py_func):
        check_sources(stats.cache_path)
    return dispatcher


def is_the_packages(func) -> bool:
    """Whether a Python function (or a Numba function's ``py_func``) is this package's."""
    func = getattr(func, "py_func", func)
    return (getattr(func, "__module__", None) or "").startswith("uavintercept.")


def njit(func=None, **options):
    """``numba.njit`` with ``cache=True`` (unless ``options`` say otherwise), for the
    package's scalar helpers and batch loops: ``@njit`` or ``@njit(**options)``."""
    options.setdefault("cache", True)
    if func is None:
        return lambda f: registered(numba.njit(**options)(f))
    return registered(numba.njit(**options)(func))


def kernel(func):
    """A per-episode function a driver inlines (the module docstring; ``@kernel``)."""
    return registered(numba.njit(**KERNEL_OPTIONS)(func))
