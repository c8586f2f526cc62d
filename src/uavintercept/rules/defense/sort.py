"""An allocation-free argsort for small arrays inside parallel kernels (Numba's quicksort,
written into a caller's buffer so that no array is allocated per episode)."""

from __future__ import annotations

import math

import numpy as np

from uavintercept.compile.jit import njit

SMALL_QUICKSORT = 15  # numba.misc.quicksort's cut-off to insertion sort
SORT_STACK = 100  # numba.misc.quicksort.MAX_STACK


@njit(cache=True)
def _lt(a: float, b: float) -> bool:
    """Numba's ``lt_floats`` (NaN sorts last)."""
    return a < b or (math.isnan(b) and not math.isnan(a))


@njit(cache=True)
def _insertion_sort(A, R, low, high) -> None:
    for i in range(low + 1, high + 1):
        k = R[i]
        v = A[k]
        j = i
        while j > low and _lt(v, A[R[j - 1]]):
            R[j] = R[j - 1]
            j -= 1
        R[j] = k


@njit(cache=True)
def _partition(A, R, low, high) -> int:
    mid = (low + high) >> 1
    if _lt(A[R[mid]], A[R[low]]):  # median of three
        R[low], R[mid] = R[mid], R[low]
    if _lt(A[R[high]], A[R[mid]]):
        R[high], R[mid] = R[mid], R[high]
    if _lt(A[R[mid]], A[R[low]]):
        R[low], R[mid] = R[mid], R[low]
    pivot = A[R[mid]]
    R[high], R[mid] = R[mid], R[high]
    i = low
    j = high - 1
    while True:
        while i < high and _lt(A[R[i]], pivot):
            i += 1
        while j >= low and _lt(pivot, A[R[j]]):
            j -= 1
        if i >= j:
            break
        R[i], R[j] = R[j], R[i]
        i += 1
        j -= 1
    R[i], R[high] = R[high], R[i]
    return i


@njit(cache=True, _nrt=False, forceinline=True)
def argsort_into(A: np.ndarray, R: np.ndarray, stack: np.ndarray) -> None:
    """``R[:] = np.argsort(A)`` for a 1-D float64 ``A``, exactly as Numba sorts it.

    A port of ``numba.misc.quicksort`` (argsort, NaN last): the same order for ties as
    ``np.argsort`` inside a kernel, without compiling Numba's generic sort (seconds).
    ``stack`` is (2, SORT_STACK) int64 scratch (nothing is allocated: see ``NO_NRT``).
    """
    n = A.shape[0]
    for k in range(n):
        R[k] = k
    if n < 2:
        return
    stack_lo = stack[0]
    stack_hi = stack[1]
    stack_lo[0] = 0
    stack_hi[0] = n - 1
    depth = 1
    while depth > 0:
        depth -= 1
        low = stack_lo[depth]
        high = stack_hi[depth]
        while high - low >= SMALL_QUICKSORT:
            i = _partition(A, R, low, high)
            if high - i > i - low:  # push the larger part
                if high > i:
                    stack_lo[depth] = i + 1
                    stack_hi[depth] = high
                    depth += 1
                high = i - 1
            else:
                if i > low:
                    stack_lo[depth] = low
                    stack_hi[depth] = i - 1
                    depth += 1
                low = i + 1
        _insertion_sort(A, R, low, high)
