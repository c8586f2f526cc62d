"""The grouped switches of SPEC §0.5, each resolved once, at the configuration boundary, to an enum.

Every switch is one :class:`Choice` (an IntEnum) that Python and the kernels share; its
first value is the default. Labels appear only in TOML and JSON; the simulator sees enum
members, so a typo is a validation error that lists the valid choices.
"""

from __future__ import annotations

from enum import IntEnum
from typing import Any

from pydantic import GetCoreSchemaHandler, GetJsonSchemaHandler
from pydantic_core import core_schema


class Choice(IntEnum):
    """A switch: an IntEnum that Python and the kernels share (kernels compare its integer
    values), written in TOML and JSON by its label (the lower-case member name unless a
    subclass says otherwise). A value is validated by label only: ``threat_test = "ray"``,
    never ``threat_test = 0``."""

    @property
    def label(self) -> str:
        """The member's name in scenario files."""
        return self.name.lower()

    def __str__(self) -> str:
        return self.label

    @classmethod
    def configurable(cls) -> dict[str, Choice]:
        """The members a scenario may name, by label."""
        return {m.label: m for m in cls}

    @classmethod
    def parse(cls, value: object) -> Choice:
        """The member named ``value`` (a label, or a member); ValueError otherwise."""
        choices = cls.configurable()
        if isinstance(value, cls) and value in choices.values():
            return value
        if isinstance(value, str) and value in choices:
            return choices[value]
        labels = ", ".join(repr(k) for k in choices)
        raise ValueError(f"must be one of {labels}, got {value!r}")

    @classmethod
    def __get_pydantic_core_schema__(cls, source: Any, handler: GetCoreSchemaHandler):
        return core_schema.no_info_plain_validator_function(
            cls.parse,
            serialization=core_schema.plain_serializer_function_ser_schema(
                lambda m: m.label, when_used="json-unless-none"
            ),
        )

    @classmethod
    def __get_pydantic_json_schema__(cls, schema: Any, handler: GetJsonSchemaHandler):
        return {"type": "string", "enum": list(cls.configurable()), "title": cls.__name__}


class ThreatTest(Choice):
    """Which part of the relative-velocity line counts (SPEC 1.2, 1(c)-1)."""

    RAY = 0  # forward cone (default)
    LINE = 1  # the seed, literally


class MultiThreat(Choice):
    """Rule for three or more threats (SPEC 1.6)."""

    FOUR_D_RULE = 0  # the seed's rule
    UNION = 1


class RoleCode(Choice):
    """What a defender does: the behaviours of the role map (SPEC 2.3-2.6), and the code
    recorded as ``defenders.role`` at every step (int8)."""

    SEARCH = 0
    AREA_REDUCTION = 1  # "AR"
    DISTANCE_REDUCTION = 2  # "DR"
    PURSUIT = 3  # "PIERSON": Pierson et al. [8]
    PURE_PURSUIT = 4  # "PURE_PURSUIT": straight at the attacker
    LOITER = 5
    OVERLAP_AREA_REDUCTION = 6  # the guard's overlap mode (SPEC 2.4)

    @classmethod
    def configurable(cls) -> dict[str, Choice]:
        """The behaviours a role map may name, by their labels in scenario files."""
        return {
            "AR": cls.AREA_REDUCTION,
            "DR": cls.DISTANCE_REDUCTION,
            "PIERSON": cls.PURSUIT,
            "PURE_PURSUIT": cls.PURE_PURSUIT,
        }

    @property
    def label(self) -> str:
        """The behaviour's name in scenario files (``AR``, ``DR``, ...), else the lower-case
        member name."""
        for label, member in RoleCode.configurable().items():
            if member is self:
                return label
        return self.name.lower()


class GuardRule(Choice):
    """How the guard is chosen (SPEC 2.6, 2(c)-3)."""

    NEAREST_CRITICAL_POINT = 0
    NEAREST_CENTER_AT_DETECTION = 1
    NEAREST_CENTER = 2
    CRITICAL_FACE_OWNER = 3


class GuardMode(Choice):
    """What the guard does (SPEC 2.6)."""

    DR_OVERLAP = 0
    DR_ONLY = 1
    SWITCHING = 2


class SearchRegion(Choice):
    """Which region the defenders search before detection (SPEC 4(c)-1).

    SPEC's non-convex alternative D minus E is not offered: the anchored division here is the
    convex algorithm of SPEC 4.3.
    """

    SECTOR = 0
    WHOLE = 1
    POLYGON = 2  # search.polygon_km, given by the user


class TrackDirection(Choice):
    """Orientation of the sweep tracks (SPEC 4.4)."""

    MIN_WIDTH = 0
    CROSS_THREAT_AXIS = 1


class AnchorSource(Choice):
    """Where the partition anchors come from (SPEC 4.2)."""

    CHORD = 0  # evenly spaced on the protected area's chord (the default layout)
    START = 1  # the defenders' start positions, which must lie on the search boundary
    START_PROJECTED = 2  # start positions projected onto the boundary


class DefenderTracks(Choice):
    """How long the defenders keep a track (SPEC 5(b))."""

    PERSISTENT = 0
    TRACK_LOSS = 3  # coast on the last estimate for coast_s, then drop


class AttackerMemory(Choice):
    """What the attacker remembers of defenders it has seen (SPEC 5(b))."""

    PERSISTENT = 0
    LAST_SEEN = 1  # the last seen state, extrapolated at constant velocity
    VISIBLE_ONLY = 2


class VelocityKnowledge(Choice):
    """How the attacker knows a tracked defender's velocity (SPEC 1(c)-11)."""

    EXACT = 0
    FINITE_DIFFERENCE = 1


class TrackFilter(Choice):
    """How the defenders' network track estimates a tracked attacker (SPEC 12.2)."""

    EXACT = 0  # the true position and velocity (SPEC 5(b))
    KALMAN = 1  # a constant-velocity Kalman filter on the measurements


class OnBreach(Choice):
    """What a breach of the protected area does (SPEC §0, 10.1)."""

    IGNORE = 0  # the breach time is logged and the attacker plays on (capture studies)
    END = 1  # the first breach ends the episode, as BREACHED
    CONTINUE = 2  # the breached attacker leaves the game and the others play on


class Spread(Choice):
    """How several attackers' start bearings are drawn when no ``start_km`` is given (SPEC
    11.1)."""

    INDEPENDENT = 0  # attacker 0 stratified (6(c)), the others uniform on the arc
    EVEN = 1  # evenly spaced on the arc, all shifted by one jitter per episode


class Assignment(Choice):
    """Which defender takes which attacker (SPEC 11.3)."""

    ROLES = 0  # the roles of SPEC 10.1
    NEAREST = 1
    HUNGARIAN = 2  # least total predicted intercept time
    MATCHING = 3  # most attackers stopped (maximum matching on dominating pairs)


class Boundary(Choice):
    """What happens at the edge of the region (SPEC 1(c)-12)."""

    CLAMP = 0
    FORBID = 1
