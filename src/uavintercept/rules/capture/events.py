"""Event resolution after each move: capture, breach, timeout (SPEC §0, 6(b), 10.1).

Capture and breach are found on the segment of the step (``kernels.capture``) and their times
interpolated. A captured or breached attacker leaves the game; an episode ends when a breach
ends it (``protected_area.on_breach = "end"``), when no attacker is left, or at ``t_max_s``.
Finished episodes are frozen at their end time.
"""

from __future__ import annotations

from typing import NamedTuple

import numpy as np

from uavintercept.config.params import GameParams
from uavintercept.game.state import GameState, Outcome, TeamState
from uavintercept.rules.capture.resolve import resolve_events_batch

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
    seen_by_defenders: np.ndarray,
    log: EventLog,
    last_step: bool = False,
) -> GameState:
    """Apply one step's events and return the state at t + dt (``log`` updated in place).

    Per attacker j of a running episode: the first fractions s of the step at which some
    defender comes within r_c (capture, the earliest defender) and at which j enters the
    protected area (breach) are found on the segments (``kernels.capture``). A capture at
    the same instant as a breach counts as a capture; the first breach time is logged (also
    when breaches do not end play) unless a capture came first. Captured or breached
    attackers leave the game at t + s dt (with ``protected_area.on_breach = "ignore"`` a breach
    is only logged). The episode ends on a breach (``on_breach = "end"``; nothing after that
    breach happens), when no attacker is left, or at ``t_max_s``; it is BREACHED if some
    attacker breached (with ``"continue"`` the others play on until then, SPEC 10.1). An
    episode ended by an event plays the step only up to that event (everyone interpolated to
    it), and tau_FOV counts each attacker's played part.
    Finished episodes stay frozen.

    Args:
        params: compiled scenario.
        before: the state at t.
        defenders, attackers: the teams after moving (t + dt), before events.
        seen_by_defenders: (B, N, M) bool, defender i saw attacker j at t.
        log: the per-attacker log, updated in place.
        last_step: the run's last step: episodes still running time out.
    """
    a0, d0 = before.attackers, before.defenders
    d_pos, d_heading, a_pos, a_heading, active, time_s, done, outcome = resolve_events_batch(
        params.dt, params.t_max, TIME_TOL_S, last_step, before.time_s, before.done,
        before.outcome,
        a0.pos, a0.heading, a0.active, attackers.pos, attackers.heading,
        d0.pos, d0.heading, d0.active, defenders.pos, defenders.heading,
        seen_by_defenders, params.capture_radius, params.center, params.radius,
        params.scenario.protected_area.breach_code, *log,
    )  # fmt: skip
    return GameState(
        defenders=TeamState(d_pos, d_heading, d0.active),
        attackers=TeamState(a_pos, a_heading, active),
        time_s=time_s,
        done=done,
        outcome=outcome,
    )


def initial_clearance(params: GameParams, state: GameState, log: EventLog) -> None:
    """Start the min-clearance record at t = 0."""
    clearance = np.linalg.norm(state.attackers.pos - params.center, axis=-1) - params.radius
    np.minimum(log.min_clearance_km, clearance, out=log.min_clearance_km)
