"""Actions of the environments: their spaces here; the mapping from an action to the desired
headings is ``strategies.learned.actions`` (one definition, shared with learned policies).
See that module for the three conventions.
"""

from __future__ import annotations

import math

import numpy as np
from gymnasium import spaces

from uavintercept.strategies.learned.actions import action_of_heading, desired_headings, turn_scale

__all__ = [
    "action_of_heading",
    "action_space",
    "agent_action_space",
    "desired_headings",
    "turn_scale",
]


def action_space(kind: str, count: int, levels: int, shape: tuple[int, ...] | None = None):
    """The action space of ``count`` agents (``shape`` default (count,))."""
    shape = (count,) if shape is None else shape
    if kind == "turn":
        return spaces.Box(-1.0, 1.0, shape, np.float32)
    if kind == "discrete":
        return spaces.MultiDiscrete(np.full(shape, levels, np.int64))
    return spaces.Box(-math.pi, math.pi, shape, np.float64)


def agent_action_space(kind: str, levels: int):
    """One agent's action space (PettingZoo): a Box (1,) or a Discrete."""
    if kind == "discrete":
        return spaces.Discrete(levels)
    return action_space(kind, 1, levels)
