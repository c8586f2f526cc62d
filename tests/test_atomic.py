"""The atomic counter that shares episodes out between the fused kernel's threads."""

from __future__ import annotations

import threading

import numpy as np
import pytest
from numba import njit
from numba.core.errors import TypingError

from uavintercept.game.atomic import claim_back, claim_front, fetch_add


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


@njit(nogil=True)
def _claim_range(ranges, s, front, taken):
    while True:
        k = claim_front(ranges, s) if front else claim_back(ranges, s)
        if k < 0:
            return
        taken[k] += 1


def test_claims_from_both_ends_take_every_index_once():
    from uavintercept.game.atomic import pack_ranges

    n = 300_000
    ranges = pack_ranges(np.array([0, 5, n]))
    taken = np.zeros(n, np.int64)
    _claim_range(pack_ranges(np.array([0, 1])), 0, True, np.zeros(1, np.int64))  # compile
    _claim_range(pack_ranges(np.array([0, 1])), 0, False, np.zeros(1, np.int64))
    threads = [
        threading.Thread(target=_claim_range, args=(ranges, 1, front, taken))
        for front in (True, False, True, False)
    ]
    for t in threads:
        t.start()
    for t in threads:
        t.join()
    assert (taken[5:] == 1).all() and (taken[:5] == 0).all()  # range 0 is left alone


def test_claims_meet_in_the_middle():
    from uavintercept.game.atomic import pack_ranges

    ranges = pack_ranges(np.array([3, 7]))
    order = [claim_front(ranges, 0), claim_back(ranges, 0), claim_back(ranges, 0)]
    order += [claim_front(ranges, 0), claim_front(ranges, 0), claim_back(ranges, 0)]
    assert order == [3, 6, 5, 4, -1, -1]
