"""The grouped switches of SPEC §0.5, each resolved once, at the configuration boundary, to an enum.

The first value of every enum is the default. Strings appear only in TOML; the simulator
sees enum members, so a typo is a validation error that lists the valid choices.
"""

from __future__ import annotations

from enum import StrEnum
from typing import Annotated

from pydantic import BaseModel, ConfigDict, Field


class _Options(BaseModel):
    model_config = ConfigDict(frozen=True, extra="forbid", strict=True, allow_inf_nan=False)


class ThreatTest(StrEnum):
    """Which part of the relative-velocity line counts (SPEC 1.2, 1(c)-1)."""

    RAY = "ray"  # forward cone (default)
    LINE = "line"  # the seed, literally


class MultiThreat(StrEnum):
    """Rule for three or more threats (SPEC 1.6)."""

    FOUR_D_RULE = "four_d_rule"
    UNION = "union"


class Role(StrEnum):
    """A defender's behaviour after detection (SPEC 2.3-2.6)."""

    AR = "AR"  # area reduction
    DR = "DR"  # distance reduction
    PIERSON = "PIERSON"  # pursuit of Pierson et al. [8]
    PURE_PURSUIT = "PURE_PURSUIT"  # straight at the attacker


class GuardRule(StrEnum):
    """How the guard is chosen (SPEC 2.6, 2(c)-3)."""

    NEAREST_CRITICAL_POINT = "nearest_critical_point"
    NEAREST_CENTER_AT_DETECTION = "nearest_center_at_detection"
    NEAREST_CENTER = "nearest_center"
    CRITICAL_FACE_OWNER = "critical_face_owner"


class GuardMode(StrEnum):
    """What the guard does (SPEC 2.6)."""

    DR_OVERLAP = "dr_overlap"
    DR_ONLY = "dr_only"
    SWITCHING = "switching"


class SearchRegion(StrEnum):
    """Which region the defenders search before detection (SPEC 4(c)-1).

    SPEC's non-convex alternative D minus E is not offered: the anchored division here is the
    convex algorithm of SPEC 4.3.
    """

    SECTOR = "sector"
    WHOLE = "whole"
    POLYGON = "polygon"  # search.polygon_km, given by the user


class TrackDirection(StrEnum):
    """Orientation of the sweep tracks (SPEC 4.4)."""

    MIN_WIDTH = "min_width"
    CROSS_THREAT_AXIS = "cross_threat_axis"


class AnchorSource(StrEnum):
    """Where the partition anchors come from (SPEC 4.2)."""

    CHORD = "chord"  # evenly spaced on the protected area's chord (the default layout)
    START = "start"  # the defenders' start positions, which must lie on the search boundary
    START_PROJECTED = "start_projected"  # start positions projected onto the boundary


class DefenderTracks(StrEnum):
    """How long the defenders keep a track (SPEC 5(b))."""

    PERSISTENT = "persistent"
    TRACK_LOSS = "track_loss"


class AttackerMemory(StrEnum):
    """What the attacker remembers of defenders it has seen (SPEC 5(b))."""

    PERSISTENT = "persistent"
    LAST_SEEN = "last_seen"
    VISIBLE_ONLY = "visible_only"


class VelocityKnowledge(StrEnum):
    """How the attacker knows a tracked defender's velocity (SPEC 1(c)-11)."""

    EXACT = "exact"
    FINITE_DIFFERENCE = "finite_difference"


class Boundary(StrEnum):
    """What happens at the edge of the region (SPEC 1(c)-12)."""

    CLAMP = "clamp"
    FORBID = "forbid"


Finite = Annotated[float, Field(allow_inf_nan=False)]
NonNegative = Annotated[float, Field(ge=0, allow_inf_nan=False)]
Positive = Annotated[float, Field(gt=0, allow_inf_nan=False)]


class EvasionOptions(_Options):
    """Velocity-obstacle evasion switches (SPEC §1, 1(c))."""

    enabled: bool = True
    threat_test: ThreatTest = ThreatTest.RAY
    multi_threat: MultiThreat = MultiThreat.FOUR_D_RULE
    multi_factor: Positive = 4.0  # the "4d" rule's factor
    avoid_all_known: bool = False
    clear_margin_deg: NonNegative = 0.0  # H1 (off at 0)
    side_switch_deg: Positive | None = None  # H2 (off when absent)
    lookahead: bool = False  # H3
    horizon_s: Positive | None = None  # closest-approach horizon tau_max (off when absent)


class Roles(_Options):
    """The role map of SPEC 2.6."""

    hunter: Role = Role.AR
    guard: Role = Role.DR
    others: Role = Role.PIERSON


class DefenseOptions(_Options):
    """Voronoi defence and the baseline defenders' settings (SPEC §2, 2.6)."""

    roles: Roles = Roles()
    guard_rule: GuardRule = GuardRule.NEAREST_CRITICAL_POINT
    guard_mode: GuardMode = GuardMode.DR_OVERLAP
    guard_band_km: Positive = 10.0
    guard_hysteresis_km: NonNegative = 5.0
    min_edge_km: Positive = 1e-6  # Voronoi neighbour test (SPEC 2.1, geometry.min_edge_km)
    loiter_offset_km: Positive = 30.0  # pure-pursuit baseline: station beyond the protected area


class SearchOptions(_Options):
    """Anchored division and parallel search (SPEC §4)."""

    region: SearchRegion = SearchRegion.SECTOR
    polygon_km: list[tuple[Finite, Finite]] | None = None  # with region = "polygon"
    anchors: AnchorSource = AnchorSource.CHORD
    area_shares: list[Positive] | None = None  # km^2 per piece, adding up to |S|; default ∝ v W
    swath_km: Positive | None = None  # default 2 R_s sin(psi_s) per defender
    track_direction: TrackDirection = TrackDirection.MIN_WIDTH
    randomize_phase: bool = False  # P1's optional second factor (SPEC 6(c)-1)


class TrackingOptions(_Options):
    """Information model (SPEC §5(b))."""

    defenders: DefenderTracks = DefenderTracks.PERSISTENT
    attacker_memory: AttackerMemory = AttackerMemory.PERSISTENT
    velocity: VelocityKnowledge = VelocityKnowledge.EXACT
    coast_s: NonNegative = 30.0


class MotionOptions(_Options):
    """Kinematics at the region's edge."""

    boundary: Boundary = Boundary.CLAMP


class ExperimentOptions(_Options):
    """Protocol P1 (SPEC 6(c))."""

    pairs: Annotated[int, Field(ge=1)] = 330
    seed: Annotated[int, Field(ge=0)] = 2023
