"""Which branch of the velocity-obstacle decision rule of SPEC 1.6 produced a heading."""

from __future__ import annotations

from enum import IntEnum


class VOCase(IntEnum):
    """The rule of SPEC 1.6 that decided (recorded as ``attackers.case``)."""

    NOT_DECIDED = -1  # not evading: an inactive attacker, an ended episode, evasion off
    NO_THREAT = 0  # |T| = 0: fly to the goal
    ONE_THREAT = 1  # |T| = 1: minimal heading change
    TWO_THREATS = 2  # |T| = 2: union of the two threatened arcs
    NEAREST_OF_MANY = 3  # |T| >= 3 within factor d: avoid the nearest
    MIDPOINT = 4  # |T| >= 3 spread: fly to the farthest pair's midpoint
    UNION_MANY = 5  # |T| >= 3, union mode
