"""The option tables of a scenario (SPEC §0.5): evasion, defence, saturation, search,
tracking, motion and the experiment, each a frozen model of switches (``config.options``)
and numbers."""

from __future__ import annotations

from typing import Annotated

from pydantic import Field

from uavintercept.config.base import Finite, Frozen, NonNegative, Positive
from uavintercept.config.options import (
    AnchorSource,
    Assignment,
    AttackerMemory,
    Boundary,
    DefenderTracks,
    GuardMode,
    GuardRule,
    MultiThreat,
    RoleCode,
    SearchRegion,
    ThreatTest,
    TrackDirection,
    TrackFilter,
    VelocityKnowledge,
)


class EvasionOptions(Frozen):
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


class Roles(Frozen):
    """The role map of SPEC 2.6: the behaviour of the hunter, the guard and the others."""

    hunter: RoleCode = RoleCode.AREA_REDUCTION
    guard: RoleCode = RoleCode.DISTANCE_REDUCTION
    others: RoleCode = RoleCode.PURSUIT


class DefenseOptions(Frozen):
    """Voronoi defence and the baseline defenders' settings (SPEC §2, 2.6)."""

    roles: Roles = Roles()
    guard_rule: GuardRule = GuardRule.NEAREST_CRITICAL_POINT
    guard_mode: GuardMode = GuardMode.DR_OVERLAP
    guard_band_km: Positive = 10.0
    guard_hysteresis_km: NonNegative = 5.0
    min_edge_km: Positive = 1e-6  # Voronoi neighbour test (SPEC 2.1, geometry.min_edge_km)
    loiter_offset_km: Positive = 30.0  # pure-pursuit baseline: station beyond the protected area
    assignment: Assignment = Assignment.ROLES  # SPEC 11.3
    reassign_s: Positive | None = None  # recompute the assignment this often, s (None: every step)
    reassign_margin: NonNegative = 0.1  # hysteresis: a new one must cost this fraction less


class SaturationOptions(Frozen):
    """The ``saturation`` attackers' dogleg (SPEC 11.4)."""

    leg_s: Positive = 60.0  # the dogleg switches sides this often, s
    max_offset_deg: Annotated[float, Field(gt=0, lt=90)] = 60.0  # the largest dogleg offset


class SearchOptions(Frozen):
    """Anchored division and parallel search (SPEC §4)."""

    region: SearchRegion = SearchRegion.SECTOR
    polygon_km: list[tuple[Finite, Finite]] | None = None  # with region = "polygon"
    anchors: AnchorSource = AnchorSource.CHORD
    area_shares: list[Positive] | None = None  # km^2 per piece, adding up to |S|; default ∝ v W
    swath_km: Positive | None = None  # default 2 R_s sin(psi_s) per defender
    track_direction: TrackDirection = TrackDirection.MIN_WIDTH
    randomize_phase: bool = False  # P1's optional second factor (SPEC 6(c)-1)


class TrackingOptions(Frozen):
    """Information model (SPEC §5(b)) and the defenders' track filter (SPEC 12.2)."""

    defenders: DefenderTracks = DefenderTracks.PERSISTENT
    attacker_memory: AttackerMemory = AttackerMemory.PERSISTENT
    velocity: VelocityKnowledge = VelocityKnowledge.EXACT
    coast_s: NonNegative = 30.0
    filter: TrackFilter = TrackFilter.EXACT  # SPEC 12.2
    process_noise: NonNegative = 1e-4  # q of the Kalman filter's Q, km^2/s^3 (SPEC 12.2)


class MotionOptions(Frozen):
    """Kinematics at the region's edge."""

    boundary: Boundary = Boundary.CLAMP


class ExperimentOptions(Frozen):
    """Protocol P1 (SPEC 6(c))."""

    pairs: Annotated[int, Field(ge=1)] = 330
    seed: Annotated[int, Field(ge=0)] = 2023
