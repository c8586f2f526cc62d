"""Observations of the environments: their spaces here; the features themselves are computed
in ``strategies.learned.observation`` (one definition, shared with learned policies that
``simulate`` plays). See that module for the layout (SPEC §5).
"""

from __future__ import annotations

import numpy as np
from gymnasium import spaces

from uavintercept.strategies.learned.observation import (
    CLIP,
    FLAG_FEATURES,
    MATE,
    OPPONENT,
    OWN,
    UNIT_FEATURES,
    feature_count,
    feature_names,
    nearest_boundary,
    observe,
    team_observation,
)

__all__ = [
    "CLIP",
    "MATE",
    "OPPONENT",
    "OWN",
    "feature_count",
    "feature_names",
    "nearest_boundary",
    "observation_space",
    "observe",
    "team_observation",
]


def observation_space(own_count: int, opponent_count: int, rows: int | None = None):
    """Box of one agent's features (rows None) or of ``rows`` agents' (rows, F), float32."""
    low, high = [], []
    for name in feature_names(own_count, opponent_count):
        leaf = name.split(".")[1]
        if leaf in FLAG_FEATURES:
            lo, hi = 0.0, 1.0
        elif leaf in UNIT_FEATURES:
            lo, hi = -1.0, 1.0
        elif leaf == "clearance":
            lo, hi = -CLIP, CLIP
        else:  # distances
            lo, hi = 0.0, CLIP
        low.append(lo)
        high.append(hi)
    low, high = np.array(low, np.float32), np.array(high, np.float32)
    if rows is not None:
        low, high = np.tile(low, (rows, 1)), np.tile(high, (rows, 1))
    return spaces.Box(low, high, dtype=np.float32)
