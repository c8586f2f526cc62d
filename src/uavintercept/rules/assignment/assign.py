"""Which defender takes which attacker (SPEC 11.3, ``defense.assignment``).

:func:`assign_episode` keeps each defender's attacker (``AssignmentMemory.target``, -1 for
none) for one episode: recomputed every ``defense.reassign_s`` seconds (every step by
default) and whenever the set of tracked attackers changes, among the active defenders and
the tracked attackers only, by one of the methods

- ``nearest``: each defender the tracked attacker nearest it (the baseline);
- ``hungarian``: least total predicted intercept time (``predict``), in rounds, each attacker
  getting at most one defender a round: a pair that does not dominate costs ``K`` = 1e4 s
  more, an infinite time counts as 1e6 s;
- ``matching``: the most attackers stopped: a maximum matching of least total time on the
  dominating pairs (the Hungarian solver with a cost above any sum of times for the
  others); its size, the number the prediction says are stopped, is ``matched``; the
  defenders left over go, in turn, to the attacker with the smallest time to breach that
  they dominate, else to the nearest one.

A new assignment replaces the current one only if its total cost is lower by more than
``defense.reassign_margin`` (a fraction), or if the current one leaves an active defender
without a tracked attacker. Ties go to the lower index. The ``roles`` method (SPEC 10.1)
is not here: the defences keep their own rules for it, and every method reduces to it with
one attacker.
"""

from __future__ import annotations

import math
from typing import NamedTuple

import numpy as np

from uavintercept.compile.jit import kernel
from uavintercept.config.options import Assignment
from uavintercept.rules.assignment.hungarian import HungarianScratch
from uavintercept.rules.assignment.methods import (
    HUNGARIAN,
    MATCHING,
    NEAREST,
    above_any_sum,
    matching_assignment,
    nearest_columns,
    predict_pairs,
    solve_rounds,
    total_cost,
)
from uavintercept.rules.assignment.rank import rank_rows


class AssignOptions(NamedTuple):
    """The method (``Assignment`` code), its period ``reassign_s`` (0: every step), the
    hysteresis ``margin`` (fraction) and the capture radius r_c, km."""

    method: int
    reassign_s: float
    margin: float
    capture_radius: float

    @classmethod
    def of(cls, defense, capture_radius_km: float) -> AssignOptions:
        """From a scenario's ``[defense]`` (``DefenseOptions``) and its r_c, km."""
        return cls(
            int(defense.assignment),
            float(defense.reassign_s or 0.0),
            float(defense.reassign_margin),
            float(capture_radius_km),
        )


class AssignmentMemory(NamedTuple):
    """An episode's assignment, kept between steps, (B, ...) each.

    Attributes:
        target: (B, N) int64 each defender's attacker (-1: none).
        last_s: (B,) time of the last recomputation, s (-inf: none yet).
        tracked: (B, M) bool, the tracked set at the last step.
        stops: (B, N) bool, the defender is the first (by rank) of those assigned to its
            attacker and dominates it: the prediction says it stops that attacker (SPEC 11.2).
        matched: (B,) int64 the attackers so stopped, the sum of ``stops`` (with
            ``matching``, the matching's size: the attackers a dominating defender is
            assigned to form a matching, and the matching is a largest one).
        matched_max: (B,) int64 its largest value so far.
        matched_at_detection: (B,) float its value at the first step with a tracked
            attacker (nan before).
        rank: (B, N) int64 each defender's place among those assigned to its attacker,
            by predicted intercept time at the last recomputation (0 first; the lower index
            of equals first): 0 plays the hunter law, 1 the guard law, the others the
            others' law (SPEC 11.3).
    """

    target: np.ndarray
    last_s: np.ndarray
    tracked: np.ndarray
    stops: np.ndarray
    matched: np.ndarray
    matched_max: np.ndarray
    matched_at_detection: np.ndarray
    rank: np.ndarray

    @classmethod
    def empty(cls, B: int, N: int, M: int) -> AssignmentMemory:
        """Nobody assigned yet."""
        return cls(
            np.full((B, N), -1, np.int64),
            np.full(B, -np.inf),
            np.zeros((B, M), np.bool_),
            np.zeros((B, N), np.bool_),
            np.zeros(B, np.int64),
            np.zeros(B, np.int64),
            np.full(B, np.nan),
            np.zeros((B, N), np.int64),
        )


class AssignScratch(NamedTuple):
    """One thread's work arrays: ``tau`` (N, M) predicted times, ``breach`` (M,), the
    compact ``rows`` (N,) and ``cols`` (M,) indices, ``cost`` (S, S) a solver's matrix
    (S = max(N, M) for the Hungarian methods, else 1), ``pick`` (S,) its result, ``new``
    and ``current`` (N,) the candidate's and the current assignment's columns, ``free``
    (N,) bool, ``order`` and ``merge`` (N,) int64 the ranking's sort, and the solver's own
    scratch."""

    tau: np.ndarray
    breach: np.ndarray
    rows: np.ndarray
    cols: np.ndarray
    cost: np.ndarray
    pick: np.ndarray
    new: np.ndarray
    current: np.ndarray
    free: np.ndarray
    order: np.ndarray
    merge: np.ndarray
    solver: HungarianScratch

    @classmethod
    def empty(cls, N: int, M: int, method: int) -> AssignScratch:
        """Scratch for N defenders and M attackers under ``method``."""
        S = max(N, M) if method in (HUNGARIAN, MATCHING) else 1
        return cls(
            np.empty((N, M)),
            np.empty(M),
            np.empty(N, np.int64),
            np.empty(M, np.int64),
            np.empty((S, S)),
            np.empty(S, np.int64),
            np.empty(N, np.int64),
            np.empty(N, np.int64),
            np.empty(N, np.bool_),
            np.empty(N, np.int64),
            np.empty(N, np.int64),
            HungarianScratch.empty(S),
        )


@kernel
def assign_episode(b, time_s, own, tracked, tgt_pos, tgt_heading, params, tgt_speed, center,
                   radius, dt, opt, mem, scratch) -> None:  # fmt: skip
    """Episode ``b``'s assignment at time ``time_s`` (the module docstring), in place.

    Args:
        b: the episode's row; time_s: its time, s.
        own: the defenders' TeamState (pos (B, N, 2) km, heading (B, N) rad, active).
        tracked, tgt_pos, tgt_heading: the tracks (B, M), (B, M, 2) km, (B, M) rad.
        params: the defenders' TeamParams (speed km/s, turn_step rad a step); tgt_speed:
            (M,) the attackers' speeds, km/s; center (2,), radius: O and R_E, km; dt: s.
        opt: AssignOptions; mem: AssignmentMemory (in/out); scratch: AssignScratch.
    """
    N, M = own.heading.shape[1], tracked.shape[1]
    rows, cols, new = scratch.rows, scratch.cols, scratch.new
    tau, breach = scratch.tau, scratch.breach
    nJ, changed = 0, False
    for j in range(M):
        if tracked[b, j]:
            cols[nJ] = j
            nJ += 1
        changed = changed or tracked[b, j] != mem.tracked[b, j]
        mem.tracked[b, j] = tracked[b, j]
    nR, invalid = 0, False
    for i in range(N):
        if own.active[b, i]:
            rows[nR] = i
            nR += 1
            invalid = invalid or mem.target[b, i] < 0 or not tracked[b, mem.target[b, i]]
        else:
            mem.target[b, i] = -1
            mem.stops[b, i] = False
    if nJ == 0:
        for i in range(N):
            mem.target[b, i] = -1
            mem.stops[b, i] = False
        mem.matched[b] = 0
        return
    due = changed or time_s >= mem.last_s[b] + opt.reassign_s - 1e-9
    if not (due or invalid) or nR == 0:
        return
    predict_pairs(b, own, params, tgt_pos, tgt_heading, tgt_speed, center, radius,
                  opt.capture_radius, dt, rows, nR, cols, nJ, tau, breach)  # fmt: skip
    big = 0.0
    if opt.method == NEAREST:
        nearest_columns(b, own, tgt_pos, rows, nR, cols, nJ, new)
    elif opt.method == HUNGARIAN:
        solve_rounds(HUNGARIAN, tau, breach, 0.0, nR, nJ, scratch.cost, scratch.pick,
                     scratch.free, new, scratch.solver)  # fmt: skip
    elif opt.method == MATCHING:
        matching_assignment(b, own, tgt_pos, tau, breach, nR, nJ, rows, cols, scratch.cost,
                            scratch.pick, scratch.free, new, scratch.solver)  # fmt: skip
        big = above_any_sum(tau, breach, nR, nJ)
    else:
        raise ValueError("defense.assignment: not a method of this kernel")
    keep = not invalid and not math.isinf(mem.last_s[b])
    if keep:  # hysteresis: the current one stays unless the new one is cheaper by the margin
        current = scratch.current  # (its columns, compact)
        for r in range(nR):
            current[r] = -1
            for c in range(nJ):
                if cols[c] == mem.target[b, rows[r]]:
                    current[r] = c
        cur_cost = total_cost(
            opt.method, b, own, tgt_pos, tau, breach, nR, rows, cols, current, big
        )
        new_cost = total_cost(opt.method, b, own, tgt_pos, tau, breach, nR, rows, cols, new, big)
        keep = not new_cost < (1.0 - opt.margin) * cur_cost
    if keep:
        col_of = scratch.current
    else:
        col_of = new
        for r in range(nR):
            mem.target[b, rows[r]] = cols[new[r]]
    rank_rows(b, tau, nR, rows, col_of, scratch.order, scratch.merge, mem.rank)
    size = 0  # the attackers a dominating defender is assigned (the first of them by rank)
    for r in range(nR):
        i, c = rows[r], col_of[r]
        mem.stops[b, i] = mem.rank[b, i] == 0 and tau[r, c] < breach[c]
        size += mem.stops[b, i]
    mem.matched[b] = size
    mem.matched_max[b] = max(mem.matched_max[b], size)
    if math.isnan(mem.matched_at_detection[b]):
        mem.matched_at_detection[b] = size
    mem.last_s[b] = time_s


def matching_columns(method: int, mem: AssignmentMemory) -> dict[str, np.ndarray]:
    """The per-episode columns of an assignment method (SPEC 11.3, 11.5): the attackers it
    predicts stopped (``AssignmentMemory.matched``; with ``matching`` the matching's size)
    at the first detection (nan: never detected) and the largest; none for ``roles``."""
    if method == int(Assignment.ROLES):
        return {}
    return {
        "matched_at_detection": mem.matched_at_detection,
        "matched_max": mem.matched_max.astype(np.float64),
    }
