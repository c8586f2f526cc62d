"""The assignment methods of SPEC 11.3 on one episode's active defenders (rows) and tracked
attackers (columns): the predicted intercept and breach times of every pair, the least-cost
rounds of ``hungarian``, the maximum matching of ``matching``, the ``nearest`` baseline, and
an assignment's total cost. ``assign.assign_episode`` chooses among them and keeps the result.
"""

from __future__ import annotations

import math

import numpy as np

from uavintercept.compile.jit import njit
from uavintercept.config.options import Assignment
from uavintercept.rules.assignment.hungarian import solve
from uavintercept.rules.assignment.predict import breach_time, intercept_time

NEAREST = int(Assignment.NEAREST)
HUNGARIAN = int(Assignment.HUNGARIAN)
MATCHING = int(Assignment.MATCHING)
PENALTY_S = 1e4  # K: a pair that does not dominate costs this much more (hungarian)
NEVER_S = 1e6  # an infinite intercept time in the cost matrix


@njit(cache=True)
def predict_pairs(b, own, params, tgt_pos, tgt_heading, tgt_speed, center, radius, rc, dt,
                  rows, nR, cols, nJ, tau, breach) -> None:  # fmt: skip
    """tau[r, c] of active defender rows[r] against tracked attacker cols[c] (each turning
    at params.turn_step / dt rad/s), and breach[c]."""
    for c in range(nJ):
        j = cols[c]
        ux = tgt_speed[j] * math.cos(tgt_heading[b, j])
        uy = tgt_speed[j] * math.sin(tgt_heading[b, j])
        qx, qy = tgt_pos[b, j, 0], tgt_pos[b, j, 1]
        breach[c] = breach_time(qx, qy, ux, uy, center[0], center[1], radius)
        for r in range(nR):
            i = rows[r]
            rate = params.turn_step[i] / dt
            tau[r, c] = intercept_time(own.pos[b, i, 0], own.pos[b, i, 1], params.speed[i],
                                       own.heading[b, i], rate, qx, qy, ux, uy, rc)  # fmt: skip


@njit(cache=True)
def pair_cost(method: int, tau: float, breach: float, big: float) -> float:
    """A pair's entry in the solver's matrix (``hungarian`` or ``matching``)."""
    dominates = tau < breach
    if method == MATCHING:
        return tau if dominates else big
    return (tau if math.isfinite(tau) else NEVER_S) + (0.0 if dominates else PENALTY_S)


@njit(cache=True)
def solve_rounds(method, tau, breach, big, nR, nJ, cost, pick, free, out, solver) -> None:
    """``out[r]`` = a column for every row r: least-cost rounds, each column at most once a
    round (``hungarian``), or the one least-cost round (``matching``: rows left without a
    column get -1)."""
    for r in range(nR):
        free[r] = True
        out[r] = -1
    left = nR
    while left > 0:
        if left <= nJ:  # the free rows each get a distinct column
            k = 0
            for r in range(nR):
                if free[r]:
                    for c in range(nJ):
                        cost[k, c] = pair_cost(method, tau[r, c], breach[c], big)
                    k += 1
            solve(cost, left, nJ, solver, pick)
            k = 0
            for r in range(nR):
                if free[r]:
                    out[r], free[r] = pick[k], False
                    k += 1
            return
        free_rows = 0  # more rows than columns: each column gets a distinct free row
        for r in range(nR):
            if free[r]:
                for c in range(nJ):
                    cost[c, free_rows] = pair_cost(method, tau[r, c], breach[c], big)
                free_rows += 1
        solve(cost, nJ, left, solver, pick)
        for c in range(nJ):
            k = 0
            for r in range(nR):
                if free[r]:
                    if k == pick[c]:
                        out[r] = c
                    k += 1
        for r in range(nR):
            if out[r] >= 0:
                free[r] = False
        left -= nJ
        if method == MATCHING:
            return


@njit(cache=True)
def nearest_columns(b, own, tgt_pos, rows, nR, cols, nJ, out) -> float:
    """Each row's nearest column (the lower index of equals); the sum of the distances."""
    total = 0.0
    for r in range(nR):
        i = rows[r]
        best, best_d = 0, np.inf
        for c in range(nJ):
            j = cols[c]
            d = math.hypot(own.pos[b, i, 0] - tgt_pos[b, j, 0], own.pos[b, i, 1] - tgt_pos[b, j, 1])
            if d < best_d:
                best, best_d = c, d
        out[r] = best
        total += best_d
    return total


@njit(cache=True)
def above_any_sum(tau, breach, nR, nJ) -> float:
    """A cost above any sum of a matching's dominating intercept times (``matching``)."""
    top = 0.0
    for r in range(nR):
        for c in range(nJ):
            if tau[r, c] < breach[c]:
                top = max(top, tau[r, c])
    return (min(nR, nJ) + 1) * (top + 1.0)


@njit(cache=True)
def matching_assignment(b, own, tgt_pos, tau, breach, nR, nJ, rows, cols, cost, pick, free,
                        out, solver) -> int:  # fmt: skip
    """The ``matching`` assignment into ``out`` (columns); returns the matching's size."""
    big = above_any_sum(tau, breach, nR, nJ)
    solve_rounds(MATCHING, tau, breach, big, nR, nJ, cost, pick, free, out, solver)
    size = 0
    for r in range(nR):  # keep the dominating pairs only
        c = out[r]
        if c >= 0 and tau[r, c] < breach[c]:
            size += 1
        else:
            out[r] = -1
    for r in range(nR):  # the others, in turn: the dominated attacker soonest to breach
        if out[r] >= 0:
            continue
        best, best_t = -1, np.inf
        for c in range(nJ):
            if tau[r, c] < breach[c] and breach[c] < best_t:
                best, best_t = c, breach[c]
        if best < 0:  # dominates none: the nearest
            i = rows[r]
            best_d = np.inf
            for c in range(nJ):
                j = cols[c]
                d = math.hypot(own.pos[b, i, 0] - tgt_pos[b, j, 0],
                               own.pos[b, i, 1] - tgt_pos[b, j, 1])  # fmt: skip
                if d < best_d:
                    best, best_d = c, d
        out[r] = best
    return size


@njit(cache=True)
def total_cost(method, b, own, tgt_pos, tau, breach, nR, rows, cols, col_of, big) -> float:
    """The total cost of the assignment ``col_of`` (a column per row) under ``method``."""
    total = 0.0
    for r in range(nR):
        c = col_of[r]
        if method == NEAREST:
            i, j = rows[r], cols[c]
            total += math.hypot(own.pos[b, i, 0] - tgt_pos[b, j, 0],
                                own.pos[b, i, 1] - tgt_pos[b, j, 1])  # fmt: skip
        else:
            total += pair_cost(method, tau[r, c], breach[c], big)
    return total
