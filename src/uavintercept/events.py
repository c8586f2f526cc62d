"""Event resolution after each move: capture, breach, timeout (SPEC §0, 6(b), 10.1).

Capture and breach are found on the segment of the step (``kernels.capture``) and their times
interpolated. A captured or breached attacker leaves the game; an episode ends when a breach
ends it (``protected_area.ends_episode``), when every attacker is captured, or at ``t_max_s``.
Finished episodes are frozen at their end time.
"""

from __future__ import annotations

from typing import NamedTuple

import numpy as np

from uavintercept.kernels.capture import step_events_batch
from uavintercept.params import GameParams
from uavintercept.state import GameState, Outcome, TeamState

TIME_TOL_S = 1e-9


class EventLog(NamedTuple):
    """Per-attacker results, (B, M) each.

    Attributes:
        outcome: Outcome codes of each attacker.
        end_s: capture or breach time (nan while running).
        capturer: capturing defender (-1: none).
        breach_s: first time inside the protected area (also when breaches do not end play).
        min_clearance_km: min over time of |x_a - O| - R_E.
        in_fan_s: cumulative time inside at least one defender fan, tau_FOV.
    """

    outcome: np.ndarray
    end_s: np.ndarray
    capturer: np.ndarray
    breach_s: np.ndarray
    min_clearance_km: np.ndarray
    in_fan_s: np.ndarray

    @classmethod
    def empty(cls, B: int, M: int) -> EventLog:
        """Nothing happened yet."""
        nan = np.full((B, M), np.nan)
        return cls(
            np.full((B, M), Outcome.RUNNING, np.int8),
            nan.copy(),
            np.full((B, M), -1, np.int64),
            nan.copy(),
            np.full((B, M), np.inf),
            np.zeros((B, M)),
        )


def resolve_step(
    params: GameParams,
    before: GameState,
    defenders: TeamState,
    attackers: TeamState,
    in_fan: np.ndarray,
    log: EventLog,
) -> GameState:
    """Apply one step's events and return the state at t + dt (``log`` updated in place).

    Args:
        params: compiled scenario.
        before: the state at t.
        defenders, attackers: the teams after moving (t + dt), before events.
        in_fan: (B, M) bool, attacker j was inside some defender fan at t.
        log: the per-attacker log, updated in place.
    """
    dt, t = params.dt, before.time_s
    running = ~before.done
    a0, d0 = before.attackers, before.defenders
    cap_s, capturer, breach_s = step_events_batch(
        a0.pos,
        attackers.pos,
        a0.active,
        d0.pos,
        defenders.pos,
        d0.active,
        params.capture_radius,
        params.center,
        params.radius,
        before.done,
    )
    ends_on_breach = params.scenario.protected_area.ends_episode
    first_breach = np.isfinite(breach_s) & np.isnan(log.breach_s)
    log.breach_s[first_breach] = (t[:, None] + breach_s * dt)[first_breach]
    event_s = np.minimum(cap_s, breach_s) if ends_on_breach else cap_s
    # a capture at the same instant as the breach counts as a capture
    captured = np.isfinite(cap_s) & (cap_s <= event_s)
    breached = ~captured & np.isfinite(event_s)
    hit = captured | breached
    log.outcome[captured] = Outcome.CAPTURED
    log.outcome[breached] = Outcome.BREACHED
    log.end_s[hit] = (t[:, None] + event_s * dt)[hit]
    log.capturer[captured] = capturer[captured]

    active = a0.active & ~hit
    episode_breach = breached.any(axis=1)
    all_captured = ~(active | breached).any(axis=1) & running
    timeout = running & ~episode_breach & ~all_captured & (t + dt >= params.t_max - TIME_TOL_S)
    ending = running & (episode_breach | all_captured | timeout)
    # the fraction of this step actually played: up to the event that ends the episode
    played = np.ones_like(t)
    ends_by_event = ending & ~timeout
    played[ends_by_event] = np.where(hit, event_s, -np.inf)[ends_by_event].max(axis=1)
    played[~running] = 0.0
    log.in_fan_s[...] += np.where(in_fan & a0.active, played[:, None] * dt, 0.0)

    a_pos = _interpolate(a0.pos, attackers.pos, np.where(hit, event_s, 1.0))
    a_pos = np.where(running[:, None, None], a_pos, a0.pos)
    d_pos = _interpolate(d0.pos, defenders.pos, np.broadcast_to(played[:, None], d0.active.shape))
    clearance = np.linalg.norm(a_pos - params.center, axis=-1) - params.radius
    np.minimum(
        log.min_clearance_km, np.where(a0.active, clearance, np.inf), out=log.min_clearance_km
    )

    outcome = before.outcome.copy()
    outcome[ending & episode_breach] = Outcome.BREACHED
    outcome[ending & ~episode_breach & all_captured] = Outcome.CAPTURED
    outcome[timeout] = Outcome.TIMEOUT
    timed_out = timeout[:, None] & active
    log.outcome[timed_out] = Outcome.TIMEOUT
    return GameState(
        defenders=TeamState(
            d_pos, np.where(running[:, None], defenders.heading, d0.heading), d0.active
        ),
        attackers=TeamState(
            a_pos, np.where(running[:, None], attackers.heading, a0.heading), active
        ),
        time_s=np.where(running, t + played * dt, t),
        done=before.done | ending,
        outcome=outcome,
    )


def _interpolate(p0: np.ndarray, p1: np.ndarray, s: np.ndarray) -> np.ndarray:
    """p0 + s (p1 - p0) with s (B, K) broadcast over the xy axis."""
    return p0 + s[..., None] * (p1 - p0)


def initial_clearance(params: GameParams, state: GameState, log: EventLog) -> None:
    """Start the min-clearance record at t = 0."""
    clearance = np.linalg.norm(state.attackers.pos - params.center, axis=-1) - params.radius
    np.minimum(log.min_clearance_km, clearance, out=log.min_clearance_km)
