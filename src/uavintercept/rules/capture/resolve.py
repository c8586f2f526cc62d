"""Event resolution after each move (SPEC §0, 6(b), 10.1): capture, breach, timeout, the
log and the state at t + dt, from the sub-step contact times of :mod:`kernels.capture`.

The rule is documented by ``events.resolve_step``; :func:`resolve_events_batch` applies it
to a batch (the loop), :func:`resolve_episodes` to a range of episodes (also the fused
kernel's one episode).
"""

from __future__ import annotations

import math

import numpy as np
from numba import njit

from uavintercept.rules.capture.segment import attacker_events

# outcome codes (state.Outcome)
RUNNING = 0
CAPTURED = 1
BREACHED = 2
TIMEOUT = 3
# what a breach does (scenario.ON_BREACH_CODES, ``protected_area.on_breach``)
ON_BREACH_IGNORE = 0
ON_BREACH_END = 1
ON_BREACH_CONTINUE = 2


@njit(cache=True)  # serial: cheap per episode; a parallel region costs compile time
def resolve_events_batch(
    dt: float,
    t_max: float,
    time_tol: float,
    last_step: bool,
    time_s: np.ndarray,
    done: np.ndarray,
    outcome: np.ndarray,
    att_pos0: np.ndarray,
    att_heading0: np.ndarray,
    att_active: np.ndarray,
    att_pos1: np.ndarray,
    att_heading1: np.ndarray,
    def_pos0: np.ndarray,
    def_heading0: np.ndarray,
    def_active: np.ndarray,
    def_pos1: np.ndarray,
    def_heading1: np.ndarray,
    seen_by_defenders: np.ndarray,
    capture_radius: float,
    center: np.ndarray,
    area_radius: float,
    ends_on_breach: bool,
    log_outcome: np.ndarray,
    log_end_s: np.ndarray,
    log_capturer: np.ndarray,
    log_breach_s: np.ndarray,
    log_min_clearance: np.ndarray,
    log_in_fan_s: np.ndarray,
):
    """One step's events, the log and the state at t + dt, for every episode (SPEC §0, 6(b)).

    The rule of ``events.resolve_step`` (which documents it), episode by episode. The
    per-attacker log arrays (B, M) are updated in place.

    Args:
        dt, t_max, time_tol: time step, time limit and the timeout tolerance, s.
        last_step: this is the run's last step (``ceil(t_max / dt)``): running episodes time
            out whatever rounding the accumulated time carries.
        time_s, done, outcome: (B,) the episodes at t.
        att_pos0, att_heading0, att_active: attackers at t.
        att_pos1, att_heading1: attackers after moving, before events.
        def_pos0, def_heading0, def_active, def_pos1, def_heading1: the same for defenders.
        seen_by_defenders: (B, N, M) bool, this step's fan detections of the defenders.
        capture_radius, center, area_radius: r_c, O and R_E (km).
        ends_on_breach: what a breach does, ``protected_area.breach_code``: ON_BREACH_END
            (it ends the episode), ON_BREACH_CONTINUE (the attacker leaves, the others play
            on, SPEC 10.1) or ON_BREACH_IGNORE (logged only).
        log_*: the EventLog arrays, in/out.

    Returns:
        (def_pos, def_heading, att_pos, att_heading, att_active, time_s, done, outcome) at
        t + dt.
    """
    B, M = att_active.shape
    d_pos = np.empty_like(def_pos0)
    d_heading = np.empty_like(def_heading0)
    a_pos = np.empty_like(att_pos0)
    a_heading = np.empty_like(att_heading0)
    active = att_active.copy()
    new_time = time_s.copy()
    new_done = done.copy()
    new_outcome = outcome.copy()
    scratch = np.empty((3, M))
    hit = np.empty(M, np.bool_)
    was_active = np.empty(M, np.bool_)
    whos = np.empty(M, np.int64)
    resolve_episodes(
        0, B, dt, t_max, time_tol, last_step, time_s, done, att_pos0, att_heading0,
        att_active, att_pos1, att_heading1, def_pos0, def_heading0, def_active, def_pos1,
        def_heading1, seen_by_defenders, capture_radius, center, area_radius,
        ends_on_breach, log_outcome, log_end_s, log_capturer, log_breach_s,
        log_min_clearance, log_in_fan_s, d_pos, d_heading, a_pos, a_heading, active,
        new_time, new_done, new_outcome, scratch, hit, was_active, whos,
    )  # fmt: skip
    return d_pos, d_heading, a_pos, a_heading, active, new_time, new_done, new_outcome


@njit(cache=True, _nrt=False, forceinline=True)
def resolve_episodes(
    first, stop, dt, t_max, time_tol, last_step, time_s, done, att_pos0, att_heading0,
    att_active, att_pos1, att_heading1, def_pos0, def_heading0, def_active, def_pos1,
    def_heading1, seen_by_defenders, capture_radius, center, area_radius, ends_on_breach,
    log_outcome, log_end_s, log_capturer, log_breach_s, log_min_clearance, log_in_fan_s,
    d_pos, d_heading, a_pos, a_heading, active, new_time, new_done, new_outcome, scratch, hit,
    was_active, whos,
) -> None:  # fmt: skip
    """Episodes ``first`` .. ``stop - 1`` of :func:`resolve_events_batch` (one call for a
    batch, or one episode), written into the outputs ``d_pos`` .. ``new_outcome``, which
    may be the inputs themselves (``d_pos`` the array of ``def_pos0``, ``active`` that of
    ``att_active`` ...: every input entry is read before its output entry is written);
    separate outputs must hold the inputs' rows of ``att_active`` and ``outcome`` on entry.
    Scratch: ``scratch`` (3, M) float64, ``hit`` and ``was_active`` (M,) bool, ``whos``
    (M,) int64.
    """
    M = att_active.shape[1]
    N = def_active.shape[1]
    event, caps, breaches = scratch[0], scratch[1], scratch[2]
    for b in range(first, stop):
        for j in range(M):
            was_active[j] = att_active[b, j]  # (att_active may be the output ``active``)
        running = not done[b]
        t = time_s[b]
        episode_breach = False  # an attacker breached in this step
        any_breached = False  # an attacker has breached, in this step or before
        any_left = False  # an attacker still active at t + dt
        limit = math.inf  # an episode-ending breach: nothing after it happens
        for j in range(M):
            caps[j] = math.inf
            whos[j] = -1
            breaches[j] = math.inf
            if running and was_active[j]:
                caps[j], whos[j], breaches[j] = attacker_events(
                    b, j, att_pos0, att_pos1, def_pos0, def_pos1, def_active, capture_radius,
                    center, area_radius,
                )  # fmt: skip
            if ends_on_breach == ON_BREACH_END and breaches[j] < caps[j]:
                limit = min(limit, breaches[j])
        for j in range(M):
            cap, who, breach = caps[j], whos[j], breaches[j]
            breach_first = breach < math.inf and breach <= cap and breach <= limit
            if breach_first and math.isnan(log_breach_s[b, j]):
                log_breach_s[b, j] = t + breach * dt  # logged only if it happened first
            ev = min(cap, breach) if ends_on_breach != ON_BREACH_IGNORE else cap
            if ev > limit:
                ev = math.inf
            captured = cap < math.inf and cap <= ev  # a capture at the breach instant wins
            breached = not captured and ev < math.inf
            event[j] = ev
            hit[j] = captured or breached
            if captured:
                log_outcome[b, j] = CAPTURED
                log_capturer[b, j] = who
            elif breached:
                log_outcome[b, j] = BREACHED
            if hit[j]:
                log_end_s[b, j] = t + ev * dt
                active[b, j] = False
            episode_breach = episode_breach or (breached and ends_on_breach == ON_BREACH_END)
            any_breached = any_breached or log_outcome[b, j] == BREACHED
            any_left = any_left or active[b, j]
        all_captured = running and not any_left  # (with "continue": every attacker gone)
        timeout = (
            running and not episode_breach and not all_captured
            and (last_step or t + dt >= t_max - time_tol)
        )  # fmt: skip
        ending = running and (episode_breach or all_captured or timeout)
        # the fraction of this step actually played: up to the event that ends the episode
        played = 1.0
        if ending and not timeout:
            played = -math.inf
            for j in range(M):
                played = max(played, event[j] if hit[j] else -math.inf)
        if not running:
            played = 0.0
        for j in range(M):
            in_fan = False  # tau_FOV: inside at least one defender fan at t
            for i in range(N):
                in_fan = in_fan or seen_by_defenders[b, i, j]
            s = event[j] if hit[j] else played  # j's part of the step
            if in_fan and was_active[j]:
                log_in_fan_s[b, j] += s * dt
            for k in range(2):
                p0 = att_pos0[b, j, k]
                a_pos[b, j, k] = p0 + s * (att_pos1[b, j, k] - p0) if running else p0
            if was_active[j]:
                dx = a_pos[b, j, 0] - center[0]
                dy = a_pos[b, j, 1] - center[1]
                c = math.sqrt(dx * dx + dy * dy) - area_radius
                m = log_min_clearance[b, j]
                log_min_clearance[b, j] = m if (m <= c or math.isnan(m)) else c  # np.minimum
            a_heading[b, j] = att_heading1[b, j] if running else att_heading0[b, j]
        for i in range(N):
            for k in range(2):
                p0 = def_pos0[b, i, k]
                d_pos[b, i, k] = p0 + played * (def_pos1[b, i, k] - p0)
            d_heading[b, i] = def_heading1[b, i] if running else def_heading0[b, i]
        if ending and any_breached:
            new_outcome[b] = BREACHED
        elif ending and all_captured:
            new_outcome[b] = CAPTURED
        elif timeout:
            new_outcome[b] = TIMEOUT
        if timeout:
            for j in range(M):
                if active[b, j]:
                    log_outcome[b, j] = TIMEOUT
        if running:
            new_time[b] = t + played * dt
        new_done[b] = done[b] or ending
