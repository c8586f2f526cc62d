"""The Hungarian (Kuhn-Munkres) algorithm for rectangular assignment (SPEC 11.3), in Numba.

:func:`solve` finds, for an (n, m) cost matrix with n <= m, the assignment of each row to a
distinct column of least total cost, by shortest augmenting paths with potentials: O(n^2 m).
Ties are broken by the lower index (the column of least reduced cost is the first found).
Its oracle is ``scipy.optimize.linear_sum_assignment`` (``tests/test_assignment.py``: the
same total, and the same assignment where the optimum is unique).
"""

from __future__ import annotations

import math
from typing import NamedTuple

import numpy as np

from uavintercept.compile.jit import njit


class HungarianScratch(NamedTuple):
    """Work arrays for matrices of up to ``size`` columns: the potentials ``u``, ``v``, the
    matching ``p`` and path ``way`` (int64), the reduced costs ``minv`` and ``used`` flags."""

    u: np.ndarray
    v: np.ndarray
    p: np.ndarray
    way: np.ndarray
    minv: np.ndarray
    used: np.ndarray

    @classmethod
    def empty(cls, size: int) -> HungarianScratch:
        """Scratch for matrices with at most ``size`` rows and columns."""
        n = size + 1
        f, i = np.empty(n), np.empty(n, np.int64)
        return cls(f, f.copy(), i, i.copy(), f.copy(), np.empty(n, np.bool_))


@njit(cache=True)
def solve(cost: np.ndarray, n: int, m: int, scratch: HungarianScratch, row_to_col: np.ndarray):
    """The least-cost assignment of rows 0..n-1 of ``cost[:n, :m]`` (n <= m, finite costs)
    to distinct columns, into ``row_to_col[:n]``; returns its total cost."""
    u, v, p, way, minv, used = scratch
    for j in range(m + 1):
        v[j] = 0.0
        p[j] = 0
    for i in range(n + 1):
        u[i] = 0.0
    for i in range(1, n + 1):  # rows and columns are 1-based here; column 0 is the root
        p[0] = i
        j0 = 0
        for j in range(m + 1):
            minv[j] = math.inf
            used[j] = False
        while True:
            used[j0] = True
            i0 = p[j0]
            delta = math.inf
            j1 = -1
            for j in range(1, m + 1):
                if not used[j]:
                    cur = cost[i0 - 1, j - 1] - u[i0] - v[j]
                    if cur < minv[j]:
                        minv[j] = cur
                        way[j] = j0
                    if minv[j] < delta:
                        delta = minv[j]
                        j1 = j
            for j in range(m + 1):
                if used[j]:
                    u[p[j]] += delta
                    v[j] -= delta
                else:
                    minv[j] -= delta
            j0 = j1
            if p[j0] == 0:
                break
        while True:  # augment along the path
            j1 = way[j0]
            p[j0] = p[j1]
            j0 = j1
            if j0 == 0:
                break
    total = 0.0
    for j in range(1, m + 1):
        if p[j] > 0:
            row_to_col[p[j] - 1] = j - 1
            total += cost[p[j] - 1, j - 1]
    return total
