"""``arctan2`` from the C library, the same on every CPU.

NumPy picks its ``arctan2`` by the CPU it runs on: on one with AVX-512 (x86-64-v4) it runs
SIMD code that differs from the C library's ``atan2`` in the last bit for about one argument
in thirteen (15,633 of 200,000 uniform ones, numpy 2.4 on an AMD EPYC), where on an AVX2 CPU
it calls the C library. A bearing one bit apart at the start of an episode ends it
hundredths of a second apart some hundred steps later, and a committed report played again
on the other kind of machine no longer matches. The kernels call the C library (Numba lowers
``math.atan2`` to it), so the Python side of the game (start states, strategies' memories,
observations) does too: the same seed gives the same numbers on both.

NumPy's ``sin``, ``cos``, ``hypot``, ``tanh`` and ``sqrt`` gave the same bits on both kinds
(numpy 2.4, the same 200,000 arguments), and ``tests/test_libm.py`` plays a game as on each
kind where the CPU has AVX-512. OpenBLAS is another matter: it picks its kernels by the CPU
too, and the search plans' small matrix products round otherwise with another CPU's kernels
than the Haswell ones the committed figures were made with (``OPENBLAS_CORETYPE=Haswell``
reproduces them on any x86-64 CPU with AVX2).
"""

from __future__ import annotations

import math

import numpy as np

_ATAN2 = np.frompyfunc(math.atan2, 2, 1)


def arctan2(y: np.ndarray | float, x: np.ndarray | float) -> np.ndarray:
    """``np.arctan2(y, x)`` computed by the C library's ``atan2``, element by element.

    Args:
        y, x: arrays (or scalars) of one broadcast shape S.

    Returns:
        float64 array of shape S, rad in [-pi, pi].
    """
    return np.asarray(_ATAN2(y, x), dtype=np.float64)
