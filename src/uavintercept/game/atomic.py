"""Atomic work sharing for kernels that threads call at once.

Numba has no atomic operations on the CPU; :func:`fetch_add` is LLVM's ``atomicrmw add``
on one element of an int64 array. On it, :func:`claim_front` and :func:`claim_back` take
indices from either end of a range [lo, hi) packed in one int64 (``hi << 32 | lo``, see
:func:`pack_ranges`): a claim is one atomic addition, valid when the range it saw was not
empty, so every index is taken exactly once, whoever takes it. An owner takes its range
from the front while helpers take it from the back, so they work far apart. With
``NUMBA_DISABLE_JIT=1`` (kernels run as Python, for debugging) ``fetch_add`` is a function
under a lock.
"""

from __future__ import annotations

import threading

import numpy as np
from numba import config, types
from numba.core import cgutils
from numba.extending import intrinsic

from uavintercept.compile.jit import njit


@intrinsic
def fetch_add(typingctx, counters, index, value):
    """Add ``value`` to ``counters[index]`` atomically; return the value it held before.

    Args:
        counters: (K,) int64 array shared by the threads (C-contiguous).
        index: int, which counter (not bounds-checked).
        value: int, the increment.

    Returns:
        int64, ``counters[index]`` before the addition.
    """
    if not (
        isinstance(counters, types.Array)
        and counters.dtype == types.int64
        and counters.ndim == 1
        and counters.layout == "C"
        and isinstance(index, types.Integer)
        and isinstance(value, types.Integer)
    ):
        return None

    def codegen(context, builder, signature, args):
        array = context.make_array(signature.args[0])(context, builder, args[0])
        i = context.cast(builder, args[1], signature.args[1], types.intp)
        step = context.cast(builder, args[2], signature.args[2], types.int64)
        ptr = cgutils.gep(builder, array.data, i)
        return builder.atomic_rmw("add", ptr, step, "seq_cst")

    return types.int64(counters, index, value), codegen


LOW_BITS = (1 << 32) - 1


def pack_ranges(bounds: np.ndarray) -> np.ndarray:
    """(T,) int64 words of the ranges ``bounds[s]`` .. ``bounds[s + 1] - 1`` ((T + 1,), < 2^31)."""
    bounds = np.asarray(bounds, np.int64)
    return (bounds[1:] << 32) | bounds[:-1]


@njit(cache=True)
def claim_front(ranges: np.ndarray, s: int) -> int:
    """Take the lowest unclaimed index of range ``s`` (-1: the range is used up)."""
    word = fetch_add(ranges, s, 1)
    lo = word & LOW_BITS
    return lo if lo < (word - lo) >> 32 else -1


@njit(cache=True)
def claim_back(ranges: np.ndarray, s: int) -> int:
    """Take the highest unclaimed index of range ``s`` (-1: the range is used up)."""
    word = fetch_add(ranges, s, -(1 << 32))
    lo = word & LOW_BITS
    hi = (word - lo) >> 32
    return hi - 1 if lo < hi else -1


if config.DISABLE_JIT:
    _lock = threading.Lock()

    def fetch_add(counters, index, value):  # noqa: F811 - the pure-Python stand-in
        """``fetch_add`` for kernels run as Python (``NUMBA_DISABLE_JIT=1``)."""
        with _lock:
            old = int(counters[index])
            counters[index] = old + value
            return old
