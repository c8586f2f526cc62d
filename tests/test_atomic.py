"""The atomic counter that shares episodes out between the fused kernel's threads."""

from __future__ import annotations

import threading

import numpy as np
import pytest
from numba import njit
from numba.core.errors import TypingError

from uavintercept.kernels.atomic import fetch_add


@njit(nogil=True)
def _claim(counters, which, taken, stop):
    """Take indices from counters[which] until ``stop``, counting each one taken."""
    while True:
        k = fetch_add(counters, which, 1)
        if k >= stop:
            return
        taken[k] += 1


def test_threads_take_every_index_exactly_once():
    counters = np.array([7, 0], np.int64)
    taken = np.zeros(200_000, np.int64)
    _claim(np.zeros(2, np.int64), 1, np.zeros(1, np.int64), 1)  # compile first
    threads = [
        threading.Thread(target=_claim, args=(counters, 1, taken, taken.size)) for _ in range(4)
    ]
    for t in threads:
        t.start()
    for t in threads:
        t.join()
    assert (taken == 1).all()
    assert counters[0] == 7  # the other counter is untouched
    assert counters[1] == taken.size + len(threads)  # each thread's last, refused take


def test_fetch_add_returns_the_old_value_and_adds_any_step():
    @njit
    def twice(counters):
        return fetch_add(counters, 0, 5), fetch_add(counters, 0, -2)

    counters = np.array([10], np.int64)
    assert twice(counters) == (10, 15)
    assert counters[0] == 13


def test_fetch_add_refuses_counters_that_are_not_int64():
    @njit
    def take(counters):
        return fetch_add(counters, 0, 1)

    with pytest.raises(TypingError):
        take(np.zeros(2, np.int32))
