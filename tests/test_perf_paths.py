"""The loop's fused and shortcut paths against the plain ones, bit for bit.

- ``game.loop.rollout``'s Python loop (sensing in one kernel with the heading memos, the
  move of both teams in one kernel, event resolution in one kernel) against a reference
  loop made of unfused calls without memos (the fan test of each side, one team's move at a
  time) and the NumPy event resolution below, on several scenarios: every table, log and
  final array must be identical. The track and knowledge updates are the same kernels on
  both sides here (``tests/test_tracking.py`` checks them against hand-computed values).
- The strategies' bookkeeping kernels against the NumPy expressions they replaced.
- The fallback sampler's exact shortcuts against the plain 720-sample loop.
- ``argsort_into`` against Numba's ``np.argsort``.
"""

from __future__ import annotations

import math
from functools import partial

import numpy as np
import pytest
from numba import njit

from uavintercept.config.loading import load_scenario
from uavintercept.config.options import OnBreach
from uavintercept.config.params import GameParams
from uavintercept.game import loop as sim
from uavintercept.game.initial import initial_state
from uavintercept.rules.capture import resolve
from uavintercept.rules.defense import engagement as ke
from uavintercept.rules.defense.sort import SORT_STACK, argsort_into
from uavintercept.rules.evasion import batch as vb
from uavintercept.rules.evasion import decide as vo
from uavintercept.rules.evasion.fallback import (
    FALLBACK_SAMPLES,
    FALLBACK_TIE_TOL_RAD,
    REPLAY_BAND_RAD,
    _wrap_sample,
    fallback_delta,
    work_array,
)
from uavintercept.rules.evasion.vo_geometry import TABLE_COLS, clearance_row, defender_table
from uavintercept.rules.sensing import tracks
from uavintercept.state import (
    AttackerKnowledge,
    Detections,
    EventLog,
    GameState,
    HeadingMemos,
    Outcome,
    Pictures,
    TeamState,
    TrackState,
    World,
    attacker_view,
    defender_view,
)
from uavintercept.strategies import build_strategy

from reference.batches import fan_detect_batch, move_team
from reference.step_events import step_events_batch


def numpy_resolve_step(params, before, defenders, attackers, in_fan, log, last) -> GameState:
    """The event resolution written in NumPy (the oracle of the fused kernel)."""
    dt, t = params.dt, before.time_s
    running = ~before.done
    a0, d0 = before.attackers, before.defenders
    cap_s, capturer, breach_s = step_events_batch(
        a0.pos, attackers.pos, a0.active, d0.pos, defenders.pos, d0.active,
        params.capture_radius, params.center, params.radius, before.done,
    )  # fmt: skip
    on_breach = OnBreach(params.on_breach)
    # an episode-ending breach (before any capture of that attacker): nothing after it happens
    ending_breach = (
        np.where(breach_s < cap_s, breach_s, np.inf)
        if on_breach == OnBreach.END
        else (np.full_like(breach_s, np.inf))
    )
    limit = ending_breach.min(axis=1, keepdims=True)
    first_breach = (
        np.isfinite(breach_s) & (breach_s <= cap_s) & (breach_s <= limit) & np.isnan(log.breach_s)
    )
    log.breach_s[first_breach] = (t[:, None] + breach_s * dt)[first_breach]
    event_s = np.minimum(cap_s, breach_s) if on_breach != OnBreach.IGNORE else cap_s
    event_s = np.where(event_s > limit, np.inf, event_s)
    captured = np.isfinite(cap_s) & (cap_s <= event_s)
    breached = ~captured & np.isfinite(event_s)
    hit = captured | breached
    log.outcome[captured] = Outcome.CAPTURED
    log.outcome[breached] = Outcome.BREACHED
    log.end_s[hit] = (t[:, None] + event_s * dt)[hit]
    log.capturer[captured] = capturer[captured]
    active = a0.active & ~hit
    episode_breach = breached.any(axis=1) & (on_breach == OnBreach.END)
    any_breached = (log.outcome == Outcome.BREACHED).any(axis=1)  # now or before (SPEC 10.1)
    all_captured = ~active.any(axis=1) & running
    timeout = (
        running
        & ~episode_breach
        & ~all_captured
        & (last | (t + dt >= params.t_max - params.time_tol))
    )
    ending = running & (episode_breach | all_captured | timeout)
    played = np.ones_like(t)
    ends_by_event = ending & ~timeout
    played[ends_by_event] = np.where(hit, event_s, -np.inf)[ends_by_event].max(axis=1)
    played[~running] = 0.0
    s = np.where(hit, event_s, played[:, None])
    log.in_fan_s[...] += np.where(in_fan & a0.active, s * dt, 0.0)
    a_pos = a0.pos + s[..., None] * (attackers.pos - a0.pos)
    a_pos = np.where(running[:, None, None], a_pos, a0.pos)
    d_pos = d0.pos + played[:, None, None] * (defenders.pos - d0.pos)
    clearance = np.linalg.norm(a_pos - params.center, axis=-1) - params.radius
    np.minimum(
        log.min_clearance_km, np.where(a0.active, clearance, np.inf), out=log.min_clearance_km
    )
    outcome = before.outcome.copy()
    outcome[ending & any_breached] = Outcome.BREACHED
    outcome[ending & ~any_breached & all_captured] = Outcome.CAPTURED
    outcome[timeout & ~any_breached] = Outcome.TIMEOUT
    log.outcome[timeout[:, None] & active] = Outcome.TIMEOUT
    return GameState(
        TeamState(d_pos, np.where(running[:, None], defenders.heading, d0.heading), d0.active),
        TeamState(a_pos, np.where(running[:, None], attackers.heading, a0.heading), active),
        np.where(running, t + played * dt, t),
        before.done | ending,
        outcome,
    )


@njit(cache=True)
def _knowledge(game, state, seen, memo, tracks_, know):
    for b in range(state.done.shape[0]):
        if not state.done[b]:
            tracks.defender_tracks_episode(b, game, state, seen.by_defenders, tracks_)
            tracks.attacker_memory_episode(b, game, state, seen.by_attackers, memo, know,
                                           np.uint64(0), 0)  # fmt: skip


def detect(params, state) -> Detections:
    """Both sides' fan tests, one after the other, without heading memos."""
    d, a = state.defenders, state.attackers
    pd_, pa = params.defenders, params.attackers
    by_d = fan_detect_batch(d.pos, d.heading, d.active, pd_.sensor_range, pd_.sensor_half_angle,
                            a.pos, a.active, state.done)  # fmt: skip
    by_a = fan_detect_batch(a.pos, a.heading, a.active, pa.sensor_range, pa.sensor_half_angle,
                            d.pos, d.active, state.done)  # fmt: skip
    return Detections(by_d, by_a, np.zeros(len(state.done), np.uint64))


def _pictures(params, tracks_) -> Pictures:
    """Every defender's picture the network's track (perfect links, SPEC 12.3)."""
    B, M = tracks_.tracked.shape
    N = params.defenders.count
    pics = Pictures.empty(B, N, M)
    v = params.attackers.speed
    est = np.stack([*np.moveaxis(tracks_.pos, -1, 0), v * np.cos(tracks_.heading),
                    v * np.sin(tracks_.heading)], axis=-1)  # fmt: skip
    pics.known[:] = tracks_.tracked[:, None]
    pics.est[:] = np.where(tracks_.tracked[..., None], est, 0.0)[:, None]
    return pics


def reference_rollout(params, defenders, attackers, state, rngs):
    """``game.loop.rollout`` written with unfused calls and no heading memos, step by step."""
    B, N = state.defenders.active.shape
    M = state.attackers.active.shape[1]
    tracks_ = TrackState.empty(B, N, M)
    know = AttackerKnowledge.empty(B, M, N)
    log = EventLog.start(state.attackers.pos, params.center, params.radius)
    no_memos = HeadingMemos.empty(B, N, M)  # (NaN: every cos and sin computed afresh)
    mem_d = defenders.init_memory(params, state, rngs)
    mem_a = attackers.init_memory(params, state, rngs)
    step = 0
    while step < params.steps and not state.done.all():
        det = detect(params, state)
        _knowledge(params, state, det, no_memos.defenders, tracks_, know)
        world = World(params, state, no_memos, det, tracks_, know, log, _pictures(params, tracks_))
        wish_d, mem_d = defenders.act(params, defender_view(world), mem_d)
        wish_a, mem_a = attackers.act(params, attacker_view(world), mem_a)
        moved_d = move_team(params, state.defenders, params.defenders, wish_d, state.done)
        moved_a = move_team(params, state.attackers, params.attackers, wish_a, state.done)
        in_fan = det.by_defenders.any(axis=1)
        last = step + 1 >= params.steps
        state = numpy_resolve_step(params, state, moved_d, moved_a, in_fan, log, last)
        step += 1
    return state, log, tracks_, know._replace(memo=None), mem_d, mem_a, step


def assert_identical(a, b, where: str) -> None:
    if isinstance(a, dict):
        assert a.keys() == b.keys(), where
        for k in a:
            assert_identical(a[k], b[k], f"{where}.{k}")
    elif isinstance(a, tuple):
        for k, (x, y) in enumerate(zip(a, b, strict=True)):
            assert_identical(x, y, f"{where}[{k}]")
    else:
        x, y = np.asarray(a), np.asarray(b)
        assert x.dtype == y.dtype and x.shape == y.shape, where
        if x.dtype.kind == "f":
            assert np.array_equal(x, y, equal_nan=True), where
            assert np.array_equal(np.signbit(x), np.signbit(y)), where
        else:
            assert np.array_equal(x, y), where


SCENARIOS = {
    "montecarlo": ("seed-montecarlo", {}, 24),
    "three attackers, breach does not end play": (
        "seed-fig8",
        {
            "attackers.count": 3,
            "attackers.start_km": [[180, 80], [150, 150], [60, 180]],
            "protected_area.on_breach": "ignore",
            "t_max_s": 900.0,
        },
        3,
    ),
    "three attackers, a breached attacker leaves and the others play on": (
        "seed-fig8",
        {
            "attackers.count": 3,
            "attackers.start_km": [[180, 80], [150, 150], [60, 180]],
            "protected_area.on_breach": "continue",
        },
        3,
    ),
    "track loss, last seen, forbid boundary": (
        "seed-montecarlo",
        {
            "tracking.defenders": "track_loss",
            "tracking.attacker_memory": "last_seen",
            "tracking.velocity": "finite_difference",
            "motion.boundary": "forbid",
            "defenders.count": 6,
            "defenders.start_km": None,
        },
        12,
    ),
    "pure pursuit, direct, timeout": (
        "seed-montecarlo",
        {"defenders.strategy": "pure-pursuit", "attackers.strategy": "direct", "t_max_s": 200.0},
        8,
    ),
}


@pytest.mark.parametrize("name", list(SCENARIOS))
def test_fused_rollout_equals_reference_loop(name):
    preset, changes, episodes = SCENARIOS[name]
    scenario = load_scenario(preset).replace(**changes) if changes else load_scenario(preset)
    params = GameParams.from_scenario(scenario)
    runs = []
    for play in (partial(sim.rollout, fuse=False), reference_rollout):
        d = build_strategy(scenario.defenders.strategy, "defenders", scenario)
        a = build_strategy(scenario.attackers.strategy, "attackers", scenario)
        state, rngs = initial_state(scenario, params, np.arange(episodes), episodes, scenario.seed)
        out = play(params, d, a, state, rngs)
        if isinstance(out, sim.Rollout):  # (the Python loop; tests/test_fused.py: the kernel)
            out = (
                out.final, out.log, out.tracks, out.knowledge._replace(memo=None),
                out.defender_memory, out.attacker_memory, out.steps,
            )  # fmt: skip
        runs.append(out)
    fused, ref = runs
    assert fused[-1] == ref[-1]
    for label, x, y in zip(
        ("final", "log", "tracks", "knowledge", "defender memory", "attacker memory"),
        fused[:-1],
        ref[:-1],
        strict=True,
    ):
        assert_identical(tuple(x) if not isinstance(x, dict) else x, y, label)
    assert fused[0].done.all() or fused[-1] == params.steps


def test_outcome_codes_of_the_event_kernel():
    assert (resolve.CAPTURED, resolve.BREACHED, resolve.TIMEOUT) == (
        Outcome.CAPTURED,
        Outcome.BREACHED,
        Outcome.TIMEOUT,
    )


@njit(cache=True)
def _engaged_and_combined(tracked, done, desired, wish, area, prev, steps, growth):
    B = tracked.shape[0]
    engaged = np.zeros(B, np.bool_)
    heading = np.empty_like(desired)
    recorded = np.empty_like(area)
    for b in range(B):
        engaged[b] = ke.engaged_episode(b, tracked) and not done[b]
        ke.combine_episode(
            b, engaged[b], tracked, desired, wish, area, prev, steps, growth, heading, recorded
        )
    return engaged, heading, recorded


def test_defence_bookkeeping_kernels_equal_numpy():
    rng = np.random.default_rng(7)
    B, N, M = 40, 5, 3
    for _ in range(20):
        tracked = rng.random((B, M)) < 0.4
        done = rng.random(B) < 0.3
        desired, wish = rng.random((B, N)), rng.random((B, N))
        area = rng.random((B, M)) * 100
        prev = np.where(rng.random((B, M)) < 0.3, np.nan, area * rng.uniform(0.9, 1.1, (B, M)))
        steps, growth = rng.integers(0, 9, B), rng.integers(0, 9, B)
        steps0, growth0 = steps.copy(), growth.copy()
        engaged, heading, recorded = _engaged_and_combined(
            tracked, done, desired, wish, area, prev, steps, growth
        )
        assert_identical(engaged, tracked.any(axis=1) & ~done, "engagement")
        want_area = np.where(tracked & engaged[:, None], area, np.nan)
        both = ~np.isnan(want_area) & ~np.isnan(prev)
        assert_identical(recorded, want_area, "area")
        assert_identical(heading, np.where(engaged[:, None], desired, wish), "heading")
        assert_identical(steps, steps0 + both.any(axis=1), "area steps")
        grew = (both & (want_area > prev * (1 + 1e-9))).any(axis=1)
        assert_identical(growth, growth0 + grew, "growth steps")


@njit(cache=True)
def _count(threats, t, steps_1, steps_2, steps_3, first):
    for b in range(threats.shape[0]):
        vb.count_threats_episode(b, threats, t[b], steps_1, steps_2, steps_3, first)


def test_threat_counter_kernel_equals_numpy():
    rng = np.random.default_rng(3)
    B, M, N = 30, 3, 6
    counters = [np.zeros(B, np.int64) for _ in range(3)]
    first = np.full(B, np.nan)
    want = [c.copy() for c in counters]
    want_first = first.copy()
    for step in range(15):
        threats = rng.random((B, M, N)) < 0.15
        t = np.full(B, float(step))
        _count(threats, t, *counters, first)
        n = threats.sum(axis=2).max(axis=1)
        for k in range(3):
            want[k] += n >= k + 1
        new = np.isnan(want_first) & (n >= 1)
        want_first[new] = t[new]
    assert_identical(tuple(counters) + (first,), tuple(want) + (want_first,), "counters")


@njit(cache=False)
def plain_fallback(table, heading, speed, threat_test, horizon_s, threats, only):
    """The 720-sample fallback with no shortcut: every sample, every defender."""
    step = 2.0 * math.pi / FALLBACK_SAMPLES
    best = -np.inf
    best_delta = 0.0
    for k in range(FALLBACK_SAMPLES):
        m = (k + 1) // 2
        delta = m * step if k % 2 == 1 else -m * step
        h = heading + delta
        vx = speed * math.cos(h)
        vy = speed * math.sin(h)
        worst = math.pi
        for i in range(threats.shape[0]):
            if threats[i] and (only < 0 or i == only):
                worst = min(worst, clearance_row(vx, vy, speed, table, i, threat_test, horizon_s))
        if worst > best + FALLBACK_TIE_TOL_RAD:
            best = worst
            best_delta = delta
    return best_delta


@pytest.mark.parametrize("rho", [1.0, 0.7, 1.4, 1.0005])
@pytest.mark.parametrize("threat_test", [vo.THREAT_RAY, vo.THREAT_LINE])
def test_fallback_shortcuts_are_exact(rho, threat_test):
    rng = np.random.default_rng(int(rho * 1000) + threat_test)
    speed = 0.3063
    for trial in range(150):
        n = int(rng.integers(1, 6))
        ax, ay = rng.uniform(-5, 5, 2)
        # defenders around the attacker, many inside the threat radius (where the rule falls
        # back), with headings near the attacker's and exact opposites
        dist = rng.uniform(0.0, 12.0, n)
        bearing = rng.uniform(-math.pi, math.pi, n)
        xy = np.stack([ax + dist * np.cos(bearing), ay + dist * np.sin(bearing)], axis=1)
        heading = float(rng.uniform(-math.pi, math.pi))
        dh = np.where(rng.random(n) < 0.3, heading + math.pi, rng.uniform(-math.pi, math.pi, n))
        members = rng.random(n) < 0.8
        members[0] = True
        table = np.zeros((n, TABLE_COLS))
        no_memo = np.full((n, 3), np.nan)
        defender_table(ax, ay, speed, xy, dh, np.full(n, rho * speed), members, 5.0, table, no_memo)
        for horizon in (np.inf, 40.0):
            only = -1 if trial % 4 else int(rng.integers(0, n))
            got = fallback_delta(
                table, heading, speed, threat_test, horizon, members, only, work_array(n)
            )
            want = plain_fallback(table, heading, speed, threat_test, horizon, members, only)
            assert got == want and math.copysign(1, got) == math.copysign(1, want)


@pytest.mark.parametrize("rho", [1.0, 0.8])
def test_fallback_shortcuts_are_exact_on_mirrored_threats(rho):
    """Defenders mirrored about the attacker's heading: values at +Delta and -Delta tie."""
    rng = np.random.default_rng(17)
    speed = 0.3063
    for _ in range(120):
        heading = float(rng.uniform(-math.pi, math.pi))
        n = 2 * int(rng.integers(1, 3))
        dist = np.repeat(rng.uniform(0.5, 9.0, n // 2), 2)
        off = np.repeat(rng.uniform(0.0, math.pi, n // 2), 2) * np.tile([1.0, -1.0], n // 2)
        xy = np.stack([dist * np.cos(heading + off), dist * np.sin(heading + off)], axis=1)
        turn = np.repeat(rng.uniform(-math.pi, math.pi, n // 2), 2) * np.tile([1.0, -1.0], n // 2)
        dh = heading + turn
        members = np.ones(n, bool)
        table = np.zeros((n, TABLE_COLS))
        no_memo = np.full((n, 3), np.nan)
        defender_table(
            0.0, 0.0, speed, xy, dh, np.full(n, rho * speed), members, 5.0, table, no_memo
        )
        for threat_test in (vo.THREAT_RAY, vo.THREAT_LINE):
            got = fallback_delta(
                table, heading, speed, threat_test, np.inf, members, -1, work_array(n)
            )
            want = plain_fallback(table, heading, speed, threat_test, np.inf, members, -1)
            assert got == want and math.copysign(1, got) == math.copysign(1, want)


def record_pick(values):
    """The fallback's rule over sample values in order: the index of the last record."""
    best, pick = -np.inf, -1
    for k, v in enumerate(values):
        if v > best + FALLBACK_TIE_TOL_RAD:
            best, pick = v, k
    return pick


def zigzag(top, n, start):
    """Values climbing 0.55 tolerances a sample to ``top``, after one sample ``start``.

    Without the first sample, the records fall on the other samples of the climb: the rule
    over all samples and over all but the first disagree to the end, if the climb is long.
    """
    climb = top - 0.55 * FALLBACK_TIE_TOL_RAD * np.arange(n - 2, -1, -1)
    return np.concatenate([[start], climb])


def test_samples_below_the_band_never_change_the_pick():
    """Leaving out samples below (best value) - REPLAY_BAND_RAD keeps the pick (vo_fallback)."""
    top = 0.3
    # the longest possible climb, after a sample just below the band: the same pick
    values = zigzag(top, FALLBACK_SAMPLES, top - REPLAY_BAND_RAD - 0.5 * FALLBACK_TIE_TOL_RAD)
    assert values[0] < values.max() - REPLAY_BAND_RAD
    assert record_pick(values[1:]) + 1 == record_pick(values)
    # the same climb with a band a quarter as wide: the picks differ (the band is needed)
    narrow = REPLAY_BAND_RAD / 4
    values = zigzag(top, FALLBACK_SAMPLES, top - narrow - 0.5 * FALLBACK_TIE_TOL_RAD)
    assert values[0] < values.max() - narrow
    assert record_pick(values[1:]) + 1 != record_pick(values)
    # random near-ties: any samples below the band may be left out
    rng = np.random.default_rng(5)
    for _ in range(300):
        steps = rng.uniform(-1.2, 1.6, FALLBACK_SAMPLES) * FALLBACK_TIE_TOL_RAD
        values = top + np.cumsum(steps) - np.sum(steps)
        low = rng.random(FALLBACK_SAMPLES) < 0.3
        values[low] -= rng.uniform(0.0, 3.0, low.sum()) * REPLAY_BAND_RAD
        below = values < values.max() - REPLAY_BAND_RAD
        left_out = below & (rng.random(FALLBACK_SAMPLES) < 0.7)
        kept = np.flatnonzero(~left_out)
        assert kept[record_pick(values[kept])] == record_pick(values)


def test_probe_sample_numbers_wrap_onto_the_samples():
    half = FALLBACK_SAMPLES // 2
    for m in range(-3 * FALLBACK_SAMPLES, 3 * FALLBACK_SAMPLES):
        w = _wrap_sample(m)
        assert -half < w <= half and (w - m) % FALLBACK_SAMPLES == 0


@njit(cache=False)
def numba_argsort(a):
    return np.argsort(a)


def test_argsort_port_equals_numba_argsort():
    rng = np.random.default_rng(11)
    for trial in range(3000):
        n = int(rng.integers(0, 70))
        a = rng.integers(0, 4, n).astype(float) if trial % 3 == 0 else rng.random(n)
        if trial % 5 == 0 and n:
            a[rng.integers(0, n, max(1, n // 4))] = np.nan
        if trial % 7 == 0 and n:
            a[rng.integers(0, n, max(1, n // 4))] = np.inf
        order = np.empty(n, np.int64)
        argsort_into(a, order, np.full((2, SORT_STACK), -7, np.int64))
        assert np.array_equal(order, numba_argsort(a))
