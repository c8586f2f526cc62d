"""An atomic counter for kernels that share out work between threads.

Numba has no atomic operations on the CPU; :func:`fetch_add` is LLVM's ``atomicrmw add``
on one element of an int64 array. Threads that call the same nogil kernel on the same
counter each take the next unclaimed index, so every index is taken exactly once. With
``NUMBA_DISABLE_JIT=1`` (kernels run as Python, for debugging) it is a function under a lock.
"""

from __future__ import annotations

import threading

from numba import config, types
from numba.core import cgutils
from numba.extending import intrinsic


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


if config.DISABLE_JIT:
    _lock = threading.Lock()

    def fetch_add(counters, index, value):  # noqa: F811 - the pure-Python stand-in
        """``fetch_add`` for kernels run as Python (``NUMBA_DISABLE_JIT=1``)."""
        with _lock:
            old = int(counters[index])
            counters[index] = old + value
            return old
