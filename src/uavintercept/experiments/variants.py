"""The calibration variants of the report (SPEC 6(c)-5): each a name, what it changes, and
the scenario changes it plays on ``seed-montecarlo``.
"""

from __future__ import annotations

from dataclasses import dataclass, field

from uavintercept.config.scenario import ScenarioError


@dataclass(frozen=True)
class Variant:
    """A calibration variant: a name, what it changes, and the scenario changes."""

    name: str
    description: str
    changes: dict = field(default_factory=dict)


SEAM_FREE_SWATH_KM = 30.0  # SPEC 4.4's conservative swath (~13% overlap)
AGILE = {"defenders.max_turn_rate_deg_s": 25.0, "attackers.max_turn_rate_deg_s": 25.0}
VARIANTS = (  # SPEC 6(c)-5 and the grid
    Variant("base", "seed-montecarlo as shipped: 5 deg/s, dt 1 s, r_c 1 km, study roles"),
    Variant("dt-0.1", "time step 0.1 s at the same 5 deg/s (0.5 deg per step)", {"dt_s": 0.1}),
    Variant("agile-25", "turn rate 25 deg/s for both teams (5 deg per 0.2 s)", AGILE),
    Variant("rc-3", "capture radius 3 km", {"capture_radius_km": 3.0}),
    Variant(
        "simple-guard",
        "guard = defender nearest O at detection, always DR",
        {"defense.guard_rule": "nearest_center_at_detection", "defense.guard_mode": "dr_only"},
    ),
    Variant(
        "switching-guard",
        "guard switches AR / DR / overlap by clearance (Pan-style)",
        {"defense.guard_mode": "switching"},
    ),
    Variant(
        "hunter-pp",
        "hunter flies straight at the attacker (pure pursuit)",
        {"defense.roles.hunter": "PURE_PURSUIT"},
    ),
    Variant(
        "hunter-pp-agile",
        "pure-pursuit hunter at 25 deg/s",
        {"defense.roles.hunter": "PURE_PURSUIT", **AGILE},
    ),
    Variant(
        "cross-tracks",
        "search tracks across the threat axis",
        {"search.track_direction": "cross_threat_axis"},
    ),
    Variant(
        "visible-only",
        "the attacker counts only defenders it sees now",
        {"tracking.attacker_memory": "visible_only"},
    ),
    Variant(
        "track-loss",
        "defenders keep the track only while a fan holds it (+30 s)",
        {"tracking.defenders": "track_loss"},
    ),
    Variant(
        "swath-30",
        "search swath 30 km, SPEC 4.4's conservative option (no seam between pieces)",
        {"search.swath_km": SEAM_FREE_SWATH_KM},
    ),
)


def variant_by_name(names: list[str] | None) -> list[Variant]:
    """The named variants (all when None); unknown names raise ScenarioError."""
    if names is None:
        return list(VARIANTS)
    known = {v.name: v for v in VARIANTS}
    bad = [n for n in names if n not in known]
    if bad:
        raise ScenarioError(f"--variants: unknown {bad}; choose from {', '.join(known)}")
    return [known[n] for n in names]
