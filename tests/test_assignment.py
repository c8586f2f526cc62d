"""The assignment of defenders to attackers (SPEC 11.2-11.3) against its oracles:
``scipy.optimize.linear_sum_assignment`` for the Hungarian solver and its rounds,
``networkx``'s maximum-weight matching for the matching, and a brute-force flight for the
predicted intercept time."""

from __future__ import annotations

import math

import networkx as nx
import numpy as np
import pytest
from scipy.optimize import linear_sum_assignment

from uavintercept.compile.jit import njit
from uavintercept.config.options import Assignment
from uavintercept.rules.assignment import assign, methods
from uavintercept.rules.assignment.hungarian import HungarianScratch, solve
from uavintercept.rules.assignment.predict import breach_time, intercept_time
from uavintercept.rules.assignment.rank import rank_rows

SHAPES = [(1, 1), (1, 5), (3, 3), (4, 7), (6, 6), (5, 12), (12, 12), (16, 30)]


def run_solve(cost: np.ndarray) -> tuple[np.ndarray, float]:
    """The solver on an (n, m) matrix with n <= m: each row's column and the total."""
    n, m = cost.shape
    S = max(n, m)
    buf = np.zeros((S, S))
    buf[:n, :m] = cost
    out = np.full(S, -1, np.int64)
    total = solve(buf, n, m, HungarianScratch.empty(S), out)
    return out[:n], total


@pytest.mark.parametrize("shape", SHAPES)
def test_the_solver_is_scipys_on_distinct_costs(shape):
    rng = np.random.default_rng(sum(shape))
    for _ in range(20):
        cost = rng.uniform(0.0, 100.0, shape)
        cols, total = run_solve(cost)
        rows_s, cols_s = linear_sum_assignment(cost)
        assert np.array_equal(cols, cols_s[np.argsort(rows_s)])  # the optimum is unique
        assert total == pytest.approx(cost[rows_s, cols_s].sum(), rel=1e-12)
        assert len(set(cols.tolist())) == len(cols)


@pytest.mark.parametrize("shape", SHAPES)
def test_the_solver_reaches_scipys_total_with_ties_and_huge_costs(shape):
    """Integer costs (many equal optima) and entries standing for infinity (1e6 s): the
    same total as scipy, each row a distinct column."""
    rng = np.random.default_rng(7 + sum(shape))
    for _ in range(30):
        cost = rng.integers(0, 4, shape).astype(float)
        cost[rng.random(shape) < 0.2] = methods.NEVER_S
        cols, total = run_solve(cost)
        r, c = linear_sum_assignment(cost)
        assert total == cost[r, c].sum()
        assert cost[np.arange(shape[0]), cols].sum() == total
        assert len(set(cols.tolist())) == shape[0]


def rounds_oracle(method: int, tau: np.ndarray, breach: np.ndarray) -> float:
    """SPEC 11.3 ``hungarian``: rounds of scipy's rectangular assignment, each column once a
    round, until every row has a column; the total cost."""
    cost = np.where(np.isfinite(tau), tau, methods.NEVER_S) + np.where(
        tau < breach, 0.0, methods.PENALTY_S
    )
    free = list(range(tau.shape[0]))
    total = 0.0
    while free:
        r, c = linear_sum_assignment(cost[free])
        total += cost[free][r, c].sum()
        taken = {free[k] for k in r}
        free = [i for i in free if i not in taken]
    return total


def random_times(rng, n: int, m: int) -> tuple[np.ndarray, np.ndarray]:
    tau = rng.uniform(10.0, 500.0, (n, m))
    tau[rng.random((n, m)) < 0.15] = math.inf
    return tau, rng.uniform(50.0, 600.0, m)


def run_rounds(method: int, tau: np.ndarray, breach: np.ndarray) -> np.ndarray:
    n, m = tau.shape
    S = max(n, m)
    out = np.full(n, -1, np.int64)
    big = methods.above_any_sum(tau, breach, n, m) if method == methods.MATCHING else 0.0
    methods.solve_rounds(method, tau, breach, big, n, m, np.zeros((S, S)),
                         np.zeros(S, np.int64), np.zeros(n, np.bool_), out,
                         HungarianScratch.empty(S))  # fmt: skip
    return out


@pytest.mark.parametrize("n,m", [(3, 1), (2, 5), (4, 4), (9, 4), (16, 5), (5, 16), (32, 16)])
def test_hungarian_rounds_are_scipys(n, m):
    """N < M, N = M and N > M: every defender gets an attacker, at the oracle's total."""
    rng = np.random.default_rng(n * 100 + m)
    for _ in range(15):
        tau, breach = random_times(rng, n, m)
        out = run_rounds(methods.HUNGARIAN, tau, breach)
        assert (out >= 0).all()
        cost = np.where(np.isfinite(tau), tau, methods.NEVER_S) + np.where(
            tau < breach, 0.0, methods.PENALTY_S
        )
        assert cost[np.arange(n), out].sum() == pytest.approx(
            rounds_oracle(methods.HUNGARIAN, tau, breach), rel=1e-12
        )
        counts = np.bincount(out, minlength=m)  # rounds: the columns evenly used
        assert counts.max() - counts.min() <= 1 or n < m


def matching_oracle(tau: np.ndarray, breach: np.ndarray) -> tuple[int, float]:
    """networkx: a maximum-cardinality matching of least total time on the dominating
    pairs (size, total time)."""
    g = nx.Graph()
    top = max((t for t in tau[np.isfinite(tau)]), default=0.0)
    for i in range(tau.shape[0]):
        for j in range(tau.shape[1]):
            if tau[i, j] < breach[j]:
                g.add_edge(("d", i), ("a", j), weight=top + 1.0 - tau[i, j])
    pairs = nx.max_weight_matching(g, maxcardinality=True)
    times = [tau[u[1], v[1]] if u[0] == "d" else tau[v[1], u[1]] for u, v in pairs]
    return len(pairs), float(sum(times))


def run_matching(tau: np.ndarray, breach: np.ndarray, pos, tgt):
    """``methods.matching_assignment`` on defenders at ``pos`` (n, 2) and attackers at ``tgt``
    (m, 2)."""
    from uavintercept.state import TeamState

    n, m = tau.shape
    S = max(n, m)
    own = TeamState(pos[None], np.zeros((1, n)), np.ones((1, n), np.bool_))
    out = np.full(n, -1, np.int64)
    size = methods.matching_assignment(
        0, own, tgt[None], tau, breach, n, m, np.arange(n), np.arange(m), np.zeros((S, S)),
        np.zeros(S, np.int64), np.zeros(n, np.bool_), out, HungarianScratch.empty(S),
    )  # fmt: skip
    return size, out


@pytest.mark.parametrize("n,m", [(1, 3), (3, 1), (4, 4), (8, 4), (5, 9), (32, 16)])
def test_matching_is_networkxs(n, m):
    """The matching's size and its total time are networkx's; every defender ends with an
    attacker: a matched one its pair, a left-over one the dominated attacker soonest to
    breach, else the nearest."""
    rng = np.random.default_rng(n + 31 * m)
    for _ in range(15):
        tau, breach = random_times(rng, n, m)
        pos, tgt = rng.uniform(0, 100, (n, 2)), rng.uniform(0, 100, (m, 2))
        size, out = run_matching(tau, breach, pos, tgt)
        want, want_total = matching_oracle(tau, breach)
        assert size == want
        assert (out >= 0).all()
        pairs = run_pairs(tau, breach)
        total = sum(tau[i, j] for i, j in pairs)
        assert len(pairs) == want and total == pytest.approx(want_total, rel=1e-9)
        matched = dict(pairs)
        for i in range(n):
            if i in matched:
                assert out[i] == matched[i]
                continue
            dominated = [j for j in range(m) if tau[i, j] < breach[j]]
            if dominated:
                assert out[i] == min(dominated, key=lambda j: (breach[j], j))
            else:
                assert out[i] == int(np.argmin(np.hypot(*(tgt - pos[i]).T)))


def run_pairs(tau, breach) -> list[tuple[int, int]]:
    """The matched (dominating) pairs of the solver's round alone."""
    out = run_rounds(methods.MATCHING, tau, breach)
    return [(i, int(j)) for i, j in enumerate(out) if j >= 0 and tau[i, j] < breach[j]]


def flown_intercept(px, py, v, qx, qy, ux, uy, rc, horizon=5000.0, dt=0.01) -> float:
    """The first time a defender flying straight at the meeting point could be within r_c:
    the smallest t with |q + u t - p| <= v t + r_c, by stepping t."""
    t = np.arange(0.0, horizon, dt)
    gap = np.hypot(qx + ux * t - px, qy + uy * t - py) - (v * t + rc)
    hit = np.flatnonzero(gap <= 0.0)
    return t[hit[0]] if len(hit) else math.inf


def test_intercept_time_is_the_first_meeting():
    rng = np.random.default_rng(3)
    for _ in range(200):
        px, py, qx, qy = rng.uniform(-50, 50, 4)
        v = rng.uniform(0.1, 0.5)
        speed, course = rng.uniform(0.0, 0.6), rng.uniform(-math.pi, math.pi)
        ux, uy = speed * math.cos(course), speed * math.sin(course)
        t = intercept_time(px, py, v, 0.0, math.inf, qx, qy, ux, uy, 1.0)
        flown = flown_intercept(px, py, v, qx, qy, ux, uy, 1.0)
        if math.isinf(flown):
            assert math.isinf(t) or t > 4900
        else:
            assert t == pytest.approx(flown, abs=0.02)


def test_intercept_time_adds_the_turn_and_breach_time_the_straight_flight():
    # a defender heading away (+x) from an attacker at rest 10 km to its left (-x)
    t_turn = intercept_time(0.0, 0.0, 0.5, 0.0, math.radians(5.0), -10.0, 0.0, 0.0, 0.0, 1.0)
    assert t_turn == pytest.approx(9.0 / 0.5 + 180.0 / 5.0)
    assert intercept_time(0, 0, 0.3, 0, math.inf, 0.5, 0, 0.1, 0, 1.0) == 0.0  # within r_c
    assert math.isinf(intercept_time(0, 0, 0.1, 0, math.inf, 10, 0, 0.3, 0, 1.0))  # outrun
    assert breach_time(100.0, 0.0, -0.5, 0.0, 0.0, 0.0, 25.0) == pytest.approx(150.0)
    assert breach_time(10.0, 0.0, 0.0, 0.0, 0.0, 0.0, 25.0) == 0.0  # inside
    assert math.isinf(breach_time(100.0, 0.0, 0.0, 0.0, 0.0, 0.0, 25.0))  # at rest


def test_the_methods_are_the_configs_choices():
    assert {m.label for m in Assignment} == {"roles", "nearest", "hungarian", "matching"}
    assert (methods.NEAREST, methods.HUNGARIAN, methods.MATCHING) == (1, 2, 3)


@pytest.mark.parametrize("n,m", [(1, 1), (7, 1), (9, 3), (40, 6), (33, 33)])
def test_the_rank_is_a_stable_sort_by_attacker_then_time(n, m):
    """Each defender's place among its attacker's defenders: by intercept time, the lower
    index of equal times first (numpy's lexsort is the oracle)."""
    rng = np.random.default_rng(n * 7 + m)
    for _ in range(10):
        col_of = rng.integers(0, m, n).astype(np.int64)
        tau = rng.integers(0, 5, (n, m)).astype(float)  # many ties
        rows = rng.permutation(n + 3)[:n].astype(np.int64)  # compact rows -> defender index
        rank = np.full((1, n + 3), -1, np.int64)
        rank_rows(0, tau, n, rows, col_of, np.empty(n, np.int64), np.empty(n, np.int64), rank)
        key = tau[np.arange(n), col_of]
        order = np.lexsort((np.arange(n), key, col_of))
        want = np.empty(n, np.int64)
        for k, r in enumerate(order):
            first = k == 0 or col_of[order[k - 1]] != col_of[r]
            want[r] = 0 if first else want[order[k - 1]] + 1
        assert np.array_equal(rank[0, rows], want)


@njit
def _assign_one(*args):  # (a kernel runs inside compiled code, as in the drivers)
    assign.assign_episode(*args)


def play_assignment(method, pos, heading, tgt, tgt_heading, tracked, time_s, mem, opt=None):
    """``assign_episode`` on one episode: defenders (n, 2) at speed 0.3 km/s turning 5 deg/s,
    attackers (m, 2) at 0.3 km/s; O = (0, 0), R_E = 25 km."""
    from uavintercept.config.params import TeamParams
    from uavintercept.state import TeamState

    n, m = len(pos), len(tgt)
    own = TeamState(np.asarray(pos, float)[None], np.asarray(heading, float)[None],
                    np.ones((1, n), np.bool_))  # fmt: skip
    params = TeamParams(np.full(n, 0.3), np.full(n, math.radians(5.0)), np.zeros(n),
                        np.zeros(n), np.zeros(n), np.ones(n), np.ones(n), np.zeros(n))  # fmt: skip
    opt = opt or assign.AssignOptions(method, 0.0, 0.1, 1.0)
    _assign_one(0, time_s, own, np.asarray(tracked)[None], np.asarray(tgt, float)[None],
                          np.asarray(tgt_heading, float)[None], params, np.full(m, 0.3),
                          np.zeros(2), 25.0, 1.0, opt, mem,
                          assign.AssignScratch.empty(n, m, method))  # fmt: skip
    return mem


def test_an_episode_assigns_stops_and_keeps_its_assignment_by_the_margin():
    """Two attackers flying at O from +x and +y, a defender beside each: the matching pairs
    each with its neighbour, both predicted stopped; moved a little, the pairing stays."""
    tgt = [[100.0, 0.0], [0.0, 100.0]]
    tgt_heading = [math.pi, -math.pi / 2]
    pos = [[0.0, 95.0], [95.0, 0.0], [60.0, 60.0]]  # d0 beside A1, d1 beside A0, d2 between
    heading = [0.0, math.pi / 2, 0.0]
    mem = assign.AssignmentMemory.empty(1, 3, 2)
    play_assignment(methods.MATCHING, pos, heading, tgt, tgt_heading, [True, True], 0.0, mem)
    assert mem.target[0, :2].tolist() == [1, 0]
    assert mem.stops[0, :2].all() and not mem.stops[0, 2]  # d2 is second on its attacker
    assert mem.matched[0] == 2 == mem.matched_max[0] and mem.matched_at_detection[0] == 2
    assert sorted(mem.rank[0].tolist()) == [0, 0, 1]
    before = mem.target.copy()
    pos2 = [[1.0, 95.0], [95.0, 1.0], [60.0, 60.0]]
    play_assignment(methods.MATCHING, pos2, heading, tgt, tgt_heading, [True, True], 1.0, mem)
    assert np.array_equal(mem.target, before) and mem.last_s[0] == 1.0
    # an attacker lost: its defenders are reassigned at once, whatever the margin
    play_assignment(methods.MATCHING, pos2, heading, tgt, tgt_heading, [True, False], 2.0, mem)
    assert mem.target[0].tolist() == [0, 0, 0]
    # nothing tracked: nobody is assigned
    play_assignment(methods.MATCHING, pos2, heading, tgt, tgt_heading, [False, False], 3.0, mem)
    assert mem.target[0].tolist() == [-1, -1, -1] and mem.matched[0] == 0


def test_reassign_s_waits_between_recomputations():
    tgt, tgt_heading = [[100.0, 0.0], [0.0, 100.0]], [math.pi, -math.pi / 2]
    heading = [0.0, 0.0]
    opt = assign.AssignOptions(methods.NEAREST, 10.0, 0.0, 1.0)
    mem = assign.AssignmentMemory.empty(1, 2, 2)
    play_assignment(methods.NEAREST, [[90.0, 0.0], [0.0, 90.0]], heading, tgt, tgt_heading,
                    [True, True], 0.0, mem, opt)  # fmt: skip
    assert mem.target[0].tolist() == [0, 1]
    swapped = [[0.0, 90.0], [90.0, 0.0]]  # each now nearest the other attacker
    play_assignment(
        methods.NEAREST, swapped, heading, tgt, tgt_heading, [True, True], 5.0, mem, opt
    )
    assert mem.target[0].tolist() == [0, 1]  # not due before 10 s
    play_assignment(
        methods.NEAREST, swapped, heading, tgt, tgt_heading, [True, True], 10.0, mem, opt
    )
    assert mem.target[0].tolist() == [1, 0]
