"""The per-attacker event log of a batch (SPEC §0, 6(b), 10.1)."""

from __future__ import annotations

from typing import NamedTuple

import numpy as np

from uavintercept.state.game import Outcome


class EventLog(NamedTuple):
    """Per-attacker results, (B, M) each.

    Attributes:
        outcome: Outcome codes of each attacker (RUNNING until it is captured, breaches, or
            the episode ends; an attacker still active when its episode ends otherwise is
            logged TIMEOUT at a timeout and keeps RUNNING when another attacker's breach
            ended the episode).
        end_s: capture or breach time, s (nan while running).
        capturer: capturing defender (-1: none).
        breach_s: first time inside the protected area, s (also when breaches do not end
            play; nan: never).
        min_clearance_km: min over time of |x_a - O| - R_E, km.
        in_fan_s: cumulative time inside at least one defender fan, tau_FOV, s.
    """

    outcome: np.ndarray
    end_s: np.ndarray
    capturer: np.ndarray
    breach_s: np.ndarray
    min_clearance_km: np.ndarray
    in_fan_s: np.ndarray

    @classmethod
    def start(cls, attacker_pos: np.ndarray, center: np.ndarray, radius: float) -> EventLog:
        """Nothing happened yet; the clearance record starts at the attackers' positions
        at t = 0 (``attacker_pos`` (B, M, 2) km)."""
        B, M = attacker_pos.shape[:2]
        nan = np.full((B, M), np.nan)
        clearance = np.linalg.norm(attacker_pos - center, axis=-1) - radius
        return cls(
            np.full((B, M), Outcome.RUNNING, np.int8),
            nan.copy(),
            np.full((B, M), -1, np.int64),
            nan.copy(),
            clearance,
            np.zeros((B, M)),
        )
