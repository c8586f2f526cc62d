"""The whole game step fused into one kernel: threads take whole episodes, steps inside.

:func:`play_batch` plays running episodes of a batch for a window of steps with the
Voronoi defence (search, cells, roles) against the velocity-obstacle attacker (or the same
attacker with evasion off). Each step of episode ``b`` calls, in the order of
``sim.rollout``, the very per-episode functions the loop's batch kernels call for row ``b``:
fan sensing and knowledge (``kernels.tracking``), engagement, search, cells, roles and the
merge of headings (``kernels.engagement``, ``search``, ``cells``, ``defense``), the VO
decision and its counters (``kernels.vo_batch``), the moves (``kernels.motion``) and the
events (``kernels.resolve``). So the numbers are the loop's, bit for bit
(``tests/test_fused.py``); what changes is that an episode runs to its end on one thread
with its data in cache, with no Python and no parallel region per step. The fused step
also keeps each agent's (heading, cos, sin) from its move (the ``geom.cos_sin`` memos of
:func:`step_outputs`) for the next step's fan test and VO table; the loop keeps none, and
the values are the same either way.

The kernel is serial and releases the GIL (``nogil``): ``fused.play`` calls it from as many
Python threads as Numba is set to use, the batch cut into one contiguous segment per
thread; each call takes the next unplayed episode from the front of its own segment, then
from the back of the others (:mod:`kernels.atomic`), until none is left, so long and
short episodes balance. Compiled serially, it builds several times faster than the same loop
under ``parallel=True``, which compiles the ``prange`` body a second time as a gufunc.

All state lives in the caller's batch arrays (updated in place; each episode's rows belong
to the thread that took it). Each thread's per-step outputs (:func:`step_outputs`, one row
per episode) and scratch (:func:`episode_scratch`) are allocated by the caller,
so the kernel, like the per-episode functions it calls, allocates nothing and is compiled
without reference counting (``_nrt=False``). With reference counting, every array passed
in the step loop cost an atomic increment and decrement of its count per step: a third of
the step's time (``perf`` showed ``NRT_incref``/``NRT_decref`` on top), and the threads'
atomics on the same counts slowed each other down. An ended episode is left as it ended
(the loop goes on computing its strategies' records one more step; the records of an
ended episode are not part of any result).
"""

from __future__ import annotations

import math

import numpy as np
from numba import njit

from uavintercept.game.atomic import claim_back, claim_front
from uavintercept.rules.capture.resolve import resolve_episodes
from uavintercept.rules.defense.engagement import combine_episode, engaged_episode
from uavintercept.rules.defense.roles import defense_episode
from uavintercept.rules.defense.sort import SORT_STACK
from uavintercept.rules.evasion.batch import count_threats_episode, vo_episode
from uavintercept.rules.evasion.fallback import work_array
from uavintercept.rules.evasion.geometry import TABLE_COLS
from uavintercept.rules.geom import bearing_to
from uavintercept.rules.motion import move_episode
from uavintercept.rules.search.follow import search_episode
from uavintercept.rules.sensing.fan import fan_detect_episode
from uavintercept.rules.sensing.tracks import attacker_memory_episode, defender_tracks_episode
from uavintercept.rules.voronoi.cells import cells_episode


def step_outputs(B: int, N: int, M: int, K: int) -> tuple[np.ndarray, ...]:
    """The per-step outputs of the functions a step calls, one row per episode.

    Args:
        B, N, M: episodes, defenders, attackers.
        K: vertices of the region.

    Returns:
        (wish_d, desired_d, heading_d (B, N); cells (B, M, K + N + M, 2), cell_counts
        (B, M) int64, edge_mid (B, M, N, 2), edge_len (B, M, N), area (B, M), critical
        (B, M, 2); wish_a (B, M), new_threats (B, M, N) bool; the moved d_pos1 (B, N, 2),
        d_heading1 (B, N), a_pos1 (B, M, 2), a_heading1 (B, M)), uninitialised; then the
        ``geom.cos_sin`` memos of the new headings, d_trig (B, N, 3) and a_trig (B, M, 3),
        NaN (every row they ever hold is a true (angle, cos, sin) of that episode).
    """
    return (
        np.empty((B, N)), np.empty((B, N)), np.empty((B, N)),
        np.empty((B, M, K + N + M, 2)), np.empty((B, M), np.int64), np.empty((B, M, N, 2)),
        np.empty((B, M, N)), np.empty((B, M)), np.empty((B, M, 2)),
        np.empty((B, M)), np.empty((B, M, N), np.bool_),
        np.empty((B, N, 2)), np.empty((B, N)), np.empty((B, M, 2)), np.empty((B, M)),
        np.full((B, N, 3), np.nan), np.full((B, M, 3), np.nan),
    )  # fmt: skip


def episode_scratch(N: int, M: int, K: int) -> tuple[np.ndarray, ...]:
    """One thread's scratch for the episodes it plays (every step writes before it reads).

    The arrays are carved from one zeroed buffer, each starting on a cache line of its own,
    with a free line before the first and after the last: scratch written at every step by
    one thread must not share a line with another thread's data, or both threads stall.

    Returns:
        (gens (N + M, 2), gen_active (N + M,) bool, bufs (2, K + N + M, 2), dist (N + M,)
        for the cells; behaviour (N,) int64, free (N,) bool, clearance (M,), order (M,)
        int64, sort_stack (2, SORT_STACK) int64 for the roles; table (N, TABLE_COLS), work
        (``vo_fallback.work_array``), flags (N,) bool for the VO decision; ev_scratch
        (3, M), ev_hit (M,) bool, ev_was_active (M,) bool, ev_who (M,) int64 for the
        events).
    """
    f, b, i = np.float64, np.bool_, np.int64
    specs = (
        ((N + M, 2), f), ((N + M,), b), ((2, K + N + M, 2), f), ((N + M,), f),
        ((N,), i), ((N,), b), ((M,), f), ((M,), i), ((2, SORT_STACK), i),
        ((N, TABLE_COLS), f), (work_array(N).shape, f), ((N,), b),
        ((3, M), f), ((M,), b), ((M,), b), ((M,), i),
    )  # fmt: skip
    return _on_own_lines(specs)


CACHE_LINE = 64  # bytes


def _on_own_lines(specs) -> tuple[np.ndarray, ...]:
    """Zeroed C-contiguous arrays of the given (shape, dtype), none sharing a cache line."""
    spans = [-(-math.prod(shape) * np.dtype(dtype).itemsize // CACHE_LINE) * CACHE_LINE
             for shape, dtype in specs]  # fmt: skip
    buffer = np.zeros(sum(spans) + 3 * CACHE_LINE, np.uint8)
    start = CACHE_LINE + (-buffer.ctypes.data) % CACHE_LINE
    arrays = []
    for (shape, dtype), span in zip(specs, spans, strict=True):
        size = math.prod(shape) * np.dtype(dtype).itemsize
        arrays.append(buffer[start : start + size].view(dtype).reshape(shape))
        start += span
    return tuple(arrays)


@njit(cache=True, nogil=True, _nrt=False)
def play_batch(
    first_step, stop_step, segment, ranges, played, game, teams, state, tracks, know, log,
    seen, dmem, amem, dopt, aopt, outputs, scratch,
):  # fmt: skip
    """Play steps ``first_step`` .. ``stop_step - 1`` of the episodes this call takes, in place.

    Episodes are shared out between concurrent calls in T contiguous segments, packed in
    ``ranges`` ((T,) int64, ``kernels.atomic.pack_ranges``) and shared by the calls. A call
    takes the episodes of segment ``segment`` from the front, one at a time
    (``claim_front``), then helps with each other segment in turn from its back
    (``claim_back``). So threads work on episodes far apart in the batch arrays and do not
    write into the same cache lines. ``played`` (B,) int64 is incremented by the steps each
    taken episode plays. ``outputs`` are the call's own batch-shaped per-step buffers
    (:func:`step_outputs`; it writes the rows of the episodes it takes) and ``scratch`` its
    own :func:`episode_scratch`, reused by those episodes.

    Argument groups (tuples, in this order; shapes as in ``state.GameState``, B episodes,
    N defenders, M attackers):

    - ``game``: (dt s, t_max s, timeout tolerance s, total steps, region (K, 2) km,
      centre O (2,) km, R_E km, r_c km, a breach ends the episode, boundary code,
      defender track mode, coast s, attacker memory mode, velocity mode, shared knowledge);
    - ``teams``: defenders' (speed km/s, turn step rad, sensor range km, half angle rad),
      then the attackers' (each (N,) / (M,)), then the defenders' and the attackers'
      ``kernels.fan.cos_half_angles``;
    - ``state``: (defender pos, heading, active, attacker pos, heading, active, time_s,
      done, outcome);
    - ``tracks``, ``know``, ``log``, ``seen``: ``sensing.TrackState``,
      ``sensing.AttackerKnowledge``, ``events.EventLog`` and ``sensing.Detections`` as
      tuples (``seen`` holds the last step's detections; an ended episode's are zeros);
    - ``dmem``: the Voronoi defence memory (wp_index, wp_direction, engaged, was_done,
      hunter_of, guard_of, started, fixed_guard, role, target, cell_area, area_steps,
      area_growth_steps); ``amem``: the VO attacker's (side, threats, case, dplus, dminus,
      desired, steps_threat_1, _2, _3, first_evasion_s);
    - ``dopt``: (waypoints (N, W, 2), counts (N,), switch km (N,), pass km (N,), min edge
      km, role codes (3,), guard rule, guard mode, band km, hysteresis km);
      ``aopt``: (evasion enabled, threat radius km, threat test, horizon s, multi mode,
      multi factor, H1 margin rad, H2 switch rad, H3 lookahead, avoid all known).
    """
    dt, t_max, time_tol, steps, region, center, radius, r_c, ends_on_breach = game[:9]
    boundary, d_mode, coast_s, a_mode, velocity, share = game[9:]
    d_speed, d_turn, d_range, d_half, a_speed, a_turn, a_range, a_half = teams[:8]
    d_cos_half, a_cos_half = teams[8:]
    d_pos, d_heading, d_active, a_pos, a_heading, a_active, time_s, done, outcome = state
    tracked, trk_pos, trk_heading, trk_last_s, trk_first_s, trk_detector, trk_pair_s = tracks
    known, kn_pos, kn_heading, kn_seen_pos, kn_seen_heading, kn_seen_s, kn_pair_s = know
    ev_outcome, ev_end_s, ev_capturer, ev_breach_s, ev_clearance, ev_in_fan_s = log
    waypoints, counts, switch_km, pass_km, min_edge_km = dopt[:5]
    role_codes, guard_rule, guard_mode, band_km, hysteresis_km = dopt[5:]
    evade, threat_radius, threat_test, horizon_s, multi_mode, multi_factor = aopt[:6]
    clear_margin, side_switch, lookahead, avoid_all_known = aopt[6:]
    wp_index, wp_direction, engaged_mem, was_done = dmem[0], dmem[1], dmem[2], dmem[3]
    hunter_of, guard_of, started, fixed_guard = dmem[4], dmem[5], dmem[6], dmem[7]
    role, target, cell_area, area_steps, area_growth = dmem[8:]
    side, threats, case, dplus, dminus, desired_a = amem[:6]
    steps_1, steps_2, steps_3, first_evasion_s = amem[6:]
    by_d, by_a = seen
    wish_d, desired_d, heading_d, cells, cell_counts = outputs[:5]
    edge_mid, edge_len, area, critical, wish_a, new_threats = outputs[5:11]
    d_pos1, d_heading1, a_pos1, a_heading1, d_trig, a_trig = outputs[11:]
    gens, gen_active, bufs, dist, behaviour, free, clearance, order = scratch[:8]
    sort_stack, table, work, flags, ev_scratch, ev_hit, ev_was_active, ev_who = scratch[8:]
    N = d_heading.shape[1]
    M = a_heading.shape[1]
    T = ranges.shape[0]
    s = segment
    while True:
        b = claim_front(ranges, s) if s == segment else claim_back(ranges, s)
        if b < 0:  # this segment is used up: go on with the next one
            s = (s + 1) % T
            if s == segment:
                break
            continue
        for step in range(first_step, stop_step):
            for i in range(N):  # an ended episode senses nothing (the loop's zeros)
                for j in range(M):
                    by_d[b, i, j] = False
                    by_a[b, j, i] = False
            if done[b]:
                break
            # 1. sense (sensing.sense)
            fan_detect_episode(
                b, d_pos, d_heading, d_active, d_range, d_half, a_pos, a_active, by_d, d_trig,
                d_cos_half,
            )  # fmt: skip
            fan_detect_episode(
                b, a_pos, a_heading, a_active, a_range, a_half, d_pos, d_active, by_a, a_trig,
                a_cos_half,
            )  # fmt: skip
            defender_tracks_episode(
                b, by_d, a_pos, a_heading, a_active, a_speed, d_pos, time_s, d_mode, coast_s,
                dt, tracked, trk_pos, trk_heading, trk_last_s, trk_first_s, trk_detector,
                trk_pair_s,
            )  # fmt: skip
            attacker_memory_episode(
                b, by_a, d_pos, d_heading, d_speed, a_pos, time_s, a_mode, velocity, share,
                known, kn_pos, kn_heading, kn_seen_pos, kn_seen_heading, kn_seen_s, kn_pair_s,
            )  # fmt: skip
            # 2. defenders (VoronoiDefense.act): search where no attacker is tracked
            engaged = engaged_episode(b, tracked, False)
            for i in range(N):
                wish_d[b, i] = d_heading[b, i]
            if not engaged:
                search_episode(
                    b, d_pos, d_heading, d_active, waypoints, counts, switch_km, pass_km,
                    engaged_mem[b], wp_index, wp_direction, wish_d,
                )  # fmt: skip
            else:
                cells_episode(
                    b, trk_pos, tracked, d_pos, d_active, region, center, min_edge_km, cells,
                    cell_counts, edge_mid, edge_len, area, critical, gens, gen_active, bufs,
                    dist,
                )  # fmt: skip
            defense_episode(
                b, d_pos, d_heading, d_active, trk_pos, tracked, trk_detector, edge_mid,
                edge_len, critical, center, radius, role_codes, guard_rule, guard_mode,
                band_km, hysteresis_km, hunter_of, guard_of, started, fixed_guard, desired_d,
                role, target, behaviour, free, clearance, order, sort_stack,
            )  # fmt: skip
            combine_episode(
                b, engaged, tracked, desired_d, wish_d, area, cell_area, area_steps,
                area_growth, heading_d, cell_area,
            )  # fmt: skip
            engaged_mem[b] = engaged
            was_done[b] = False
            # 3. attackers (VOEvasionAttacker.act)
            if evade:
                vo_episode(
                    b, a_pos, a_heading, a_speed, a_active, kn_pos, kn_heading, d_speed,
                    known, center, threat_radius, a_turn, threat_test, horizon_s,
                    multi_mode, multi_factor, clear_margin, side_switch, lookahead,
                    avoid_all_known, side, threats, table, work, flags, wish_a, case, new_threats,
                    dplus, dminus, side, a_trig, d_trig,
                )  # fmt: skip
                for j in range(M):
                    for i in range(N):
                        threats[b, j, i] = new_threats[b, j, i]
                count_threats_episode(
                    b, threats, time_s[b], steps_1, steps_2, steps_3, first_evasion_s
                )
            else:
                for j in range(M):  # straight at O (strategies' bearing_to_batch)
                    wish_a[b, j] = bearing_to(a_pos[b, j, 0], a_pos[b, j, 1], center[0], center[1])
            for j in range(M):
                desired_a[b, j] = wish_a[b, j]
            # 4. move (sim.move_teams): inactive agents stay where they are
            for i in range(N):
                d_pos1[b, i, 0], d_pos1[b, i, 1] = d_pos[b, i, 0], d_pos[b, i, 1]
                d_heading1[b, i] = d_heading[b, i]
            for j in range(M):
                a_pos1[b, j, 0], a_pos1[b, j, 1] = a_pos[b, j, 0], a_pos[b, j, 1]
                a_heading1[b, j] = a_heading[b, j]
            move_episode(
                b, d_pos, d_heading, d_active, heading_d, d_speed, d_turn, dt, region,
                boundary, d_pos1, d_heading1, d_trig,
            )  # fmt: skip
            move_episode(
                b, a_pos, a_heading, a_active, wish_a, a_speed, a_turn, dt, region, boundary,
                a_pos1, a_heading1, a_trig,
            )  # fmt: skip
            # 5. events (events.resolve_step): the state at t + dt, written in place
            resolve_episodes(
                b, b + 1, dt, t_max, time_tol, step + 1 >= steps, time_s, done, a_pos, a_heading,
                a_active, a_pos1, a_heading1, d_pos, d_heading, d_active, d_pos1, d_heading1,
                by_d, r_c, center, radius, ends_on_breach, ev_outcome, ev_end_s, ev_capturer,
                ev_breach_s, ev_clearance, ev_in_fan_s, d_pos, d_heading, a_pos,
                a_heading, a_active, time_s, done, outcome, ev_scratch, ev_hit, ev_was_active,
                ev_who,
            )  # fmt: skip
            played[b] += 1
