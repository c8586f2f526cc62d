"""Event resolution after each move (SPEC §0, 6(b), 10.1): capture, breach, timeout, the
log and the state at t + dt, from the sub-step contact times of ``rules.capture.segment``.

Per attacker j of a running episode: the first fractions s of the step at which some
defender comes within r_c (capture, the earliest defender) and at which j enters the
protected area (breach) are found on the segments of the step. A capture at the same
instant as a breach counts as a capture; the first breach time is logged (also when
breaches do not end play) unless a capture came first. Captured or breached attackers
leave the game at t + s dt. What a breach does is ``protected_area.on_breach``: END, the
first breach ends the episode (nothing after that breach happens); CONTINUE, the breached
attacker leaves and the others play on (SPEC 10.1); IGNORE, the breach is only logged and
the attacker plays on. The episode ends at an ending breach, when no attacker is left, or at
``t_max_s``, and is BREACHED if any attacker breached; an episode ended by an event plays
the step only up to that event (everyone interpolated to it), and tau_FOV counts each
attacker's played part. Nothing happens after ``t_max_s``: a step that would end later is
clipped there (a capture or breach after it does not count, and a running episode times out
at exactly ``t_max_s``); and no capture counts after the breach that ended the episode.
Finished episodes stay frozen.

:func:`resolve_episode` applies the rule to one episode: the last stage of the step
(``game.step``).
"""

from __future__ import annotations

import math
from typing import NamedTuple

import numpy as np

from uavintercept.compile.jit import kernel
from uavintercept.config.options import OnBreach
from uavintercept.config.params import GameParams
from uavintercept.rules.capture.segment import attacker_events
from uavintercept.state import EventLog, GameState, Outcome, TeamState

# the Outcome values the kernel writes (plain ints, for int8 arrays), and the OnBreach codes
RUNNING = int(Outcome.RUNNING)
CAPTURED = int(Outcome.CAPTURED)
BREACHED = int(Outcome.BREACHED)
TIMEOUT = int(Outcome.TIMEOUT)
IGNORE = int(OnBreach.IGNORE)
END = int(OnBreach.END)


class ResolveScratch(NamedTuple):
    """Scratch of ``resolve_episode`` (one episode at a time), each (M,)."""

    event: np.ndarray
    capture: np.ndarray
    breach: np.ndarray
    hit: np.ndarray
    was_active: np.ndarray
    capturer: np.ndarray

    @classmethod
    def empty(cls, M: int) -> ResolveScratch:
        """Uninitialised scratch for M attackers (every call writes before it reads)."""
        f = np.empty
        return cls(f(M), f(M), f(M), f(M, np.bool_), f(M, np.bool_), f(M, np.int64))


@kernel
def resolve_episode(
    b: int,
    game: GameParams,
    before: GameState,
    moved_d: TeamState,
    moved_a: TeamState,
    seen_by_defenders: np.ndarray,
    log: EventLog,
    after: GameState,
    last_step: bool,
    scratch: ResolveScratch,
) -> None:
    """Episode ``b``'s events of one step (the rule of this module's docstring).

    ``after`` receives row ``b`` of the state at t + dt; it may be ``before`` itself (every
    input entry is read before its output entry is written); a separate ``after`` must hold
    ``before``'s rows of the attackers' ``active`` and of ``outcome`` on entry (its
    ``defenders.active`` is not written). ``log`` is updated in place.
    """
    a0, d0 = before.attackers, before.defenders
    att_active, def_active = a0.active, d0.active
    active = after.attackers.active
    M = att_active.shape[1]
    N = def_active.shape[1]
    event, caps, breaches = scratch.event, scratch.capture, scratch.breach
    hit, was_active, whos = scratch.hit, scratch.was_active, scratch.capturer
    dt = game.dt
    on_breach = game.on_breach
    for j in range(M):
        was_active[j] = att_active[b, j]  # (att_active may be the output ``active``)
    running = not before.done[b]
    t = before.time_s[b]
    # the part of the step inside the time limit (SPEC 0.5 t_max): when a step overshoots
    # t_max, events after t_max do not happen and a running episode stops at t_max
    horizon = 1.0
    if t + dt > game.t_max + game.time_tol:
        horizon = max(0.0, (game.t_max - t) / dt)
    episode_breach = False  # a breach in this step ends the episode
    any_breached = False  # an attacker has breached, in this step or before
    any_left = False  # an attacker still active at t + dt
    pending = False  # an attacker not launched yet (SPEC 11.1): the episode goes on
    limit = math.inf  # an episode-ending breach: nothing after it happens
    for j in range(M):
        caps[j] = math.inf
        whos[j] = -1
        breaches[j] = math.inf
        if running and was_active[j]:
            caps[j], whos[j], breaches[j] = attacker_events(
                b, j, a0.pos, moved_a.pos, d0.pos, moved_d.pos, def_active,
                game.capture_radius, game.center, game.radius,
            )  # fmt: skip
            if caps[j] > horizon:
                caps[j], whos[j] = math.inf, -1
            if breaches[j] > horizon:
                breaches[j] = math.inf
        if on_breach == END and breaches[j] < caps[j]:
            limit = min(limit, breaches[j])
    for j in range(M):
        cap, who, breach = caps[j], whos[j], breaches[j]
        breach_first = breach < math.inf and breach <= cap and breach <= limit
        if breach_first and math.isnan(log.breach_s[b, j]):
            log.breach_s[b, j] = t + breach * dt  # logged only if it happened first
        ev = min(cap, breach) if on_breach != IGNORE else cap
        if ev > limit:
            ev = math.inf
        # a capture at the breach instant wins; none after an episode-ending breach
        captured = cap <= ev < math.inf
        breached = not captured and ev < math.inf
        event[j] = ev
        hit[j] = captured or breached
        if captured:
            log.outcome[b, j] = CAPTURED
            log.capturer[b, j] = who
        elif breached:
            log.outcome[b, j] = BREACHED
        if hit[j]:
            log.end_s[b, j] = t + ev * dt
            active[b, j] = False
        episode_breach = episode_breach or (breached and on_breach == END)
        any_breached = any_breached or log.outcome[b, j] == BREACHED
        any_left = any_left or active[b, j]
        pending = pending or (not active[b, j] and log.outcome[b, j] == RUNNING)
    all_captured = running and not any_left and not pending  # (CONTINUE: every one gone)
    timeout = (
        running and not episode_breach and not all_captured
        and (last_step or t + dt >= game.t_max - game.time_tol)
    )  # fmt: skip
    ending = running and (episode_breach or all_captured or timeout)
    # the fraction of this step actually played: up to the event that ends the episode
    played = horizon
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
            log.in_fan_s[b, j] += s * dt
        for k in range(2):
            p0 = a0.pos[b, j, k]
            after.attackers.pos[b, j, k] = p0 + s * (moved_a.pos[b, j, k] - p0) if running else p0
        if was_active[j]:
            dx = after.attackers.pos[b, j, 0] - game.center[0]
            dy = after.attackers.pos[b, j, 1] - game.center[1]
            c = math.sqrt(dx * dx + dy * dy) - game.radius
            m = log.min_clearance_km[b, j]
            log.min_clearance_km[b, j] = m if (m <= c or math.isnan(m)) else c  # np.minimum
        after.attackers.heading[b, j] = moved_a.heading[b, j] if running else a0.heading[b, j]
    for i in range(N):
        for k in range(2):
            p0 = d0.pos[b, i, k]
            after.defenders.pos[b, i, k] = p0 + played * (moved_d.pos[b, i, k] - p0)
        after.defenders.heading[b, i] = moved_d.heading[b, i] if running else d0.heading[b, i]
    if ending and any_breached:
        after.outcome[b] = BREACHED
    elif ending and all_captured:
        after.outcome[b] = CAPTURED
    elif timeout:
        after.outcome[b] = TIMEOUT
    if timeout:  # (an attacker still to launch times out too, SPEC 11.1)
        for j in range(M):
            if active[b, j] or log.outcome[b, j] == RUNNING:
                log.outcome[b, j] = TIMEOUT
    if running:
        after.time_s[b] = game.t_max if timeout and horizon < 1.0 else t + played * dt
    after.done[b] = before.done[b] or ending
