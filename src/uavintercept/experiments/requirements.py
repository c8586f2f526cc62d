"""What the study's figures require physically (SPEC 6(a)-(b), 6(d)), computed, not typed.

``kinematic_requirements`` turns the study's figures (``stats.STUDY``) and the Fig. 8
scenario's kinematics into the quantities the report's account rests on: when and where the
first detection must happen, where a defender must have started to make it, how long a
head-on pass takes. ``first_pass`` measures, on a paired experiment's table, how many
captures come within one pass (the head-on closing plus one U-turn) and what Delta T is for
those pairs and for the others.
"""

from __future__ import annotations

import math

import numpy as np
import pandas as pd

from uavintercept.config.scenario import Scenario
from uavintercept.experiments.stats import STUDY, pair_arms
from uavintercept.rules.search.partition import chord_anchors


def kinematic_requirements(fig8: Scenario) -> dict:
    """The study's Fig. 8 figures turned into positions and times (km, s).

    Assumes what the study states: equal constant speeds, the attacker flying straight at O
    from its start until it first sees a defender (the study's Fig. 8(b) has both sides
    detect each other at once), the defenders' fan range ``R_s``.
    """
    d, a = fig8.defenders, fig8.attackers
    v_d = float(np.max(d.per_agent("speed_km_s")))
    v_a = float(np.max(a.per_agent("speed_km_s")))
    omega = float(np.min(d.per_agent("max_turn_rate_deg_s")))  # rad/s
    centre = np.asarray(fig8.protected_area.center_km, float)
    start = np.asarray(a.start_km[0], float)
    r0 = float(np.hypot(*(start - centre)))
    total = STUDY["total_s"]
    detect = total - STUDY["engagement_s"]
    range_at_detect = r0 - v_a * detect
    defender_from_o = range_at_detect - d.sensor.range_km
    lo, hi = a.approach_bearing_deg
    anchors = chord_anchors(centre, fig8.protected_area.radius_km, lo, hi, d.count)
    head_on = (d.sensor.range_km - fig8.capture_radius_km) / (v_d + v_a)
    u_turn = math.pi / omega if omega > 0 else 0.0
    return {
        "speed_km_s": v_d,
        "attacker_speed_km_s": v_a,
        "sensor_range_km": d.sensor.range_km,
        "capture_radius_km": fig8.capture_radius_km,
        "turn_rate_deg_s": math.degrees(omega),
        "attacker_start_range_km": r0,
        "total_s": total,
        "detection_s": detect,
        "attacker_flown_km": v_a * detect,
        "attacker_range_at_detection_km": range_at_detect,
        "detector_range_from_o_km": defender_from_o,
        "min_start_range_km": defender_from_o - v_d * detect,
        "chord_anchor_range_km": float(np.hypot(*(anchors - centre).T).max()),
        "protected_radius_km": fig8.protected_area.radius_km,
        "head_on_s": head_on,
        "turn_radius_km": v_d / omega if omega > 0 else 0.0,
        "u_turn_s": u_turn,
        "one_pass_s": head_on + u_turn,
        "engagement_beyond_head_on_s": STUDY["engagement_s"] - head_on,
        "tail_chase_closing_km_s": v_d - v_a,
    }


def first_pass(pairs: pd.DataFrame, one_pass_s: float) -> dict:
    """Captures within one pass, and Delta T for the pairs captured within one pass in both
    arms and for the other pairs captured in both arms.

    Args:
        pairs: ``evaluate.paired_tables``' columns (``outcome_<arm>``, ``end_time_s_<arm>``,
            ``engagement_time_s_<arm>``) for arms ``evasion`` and ``no_evasion``.
        one_pass_s: the bound, s (``kinematic_requirements``' ``one_pass_s``).
    """
    out: dict = {"one_pass_s": one_pass_s, "pairs": len(pairs)}
    quick = {}
    for arm in ("evasion", "no_evasion"):
        captured = pairs[f"outcome_{arm}"] == "captured"
        quick[arm] = captured & (pairs[f"engagement_time_s_{arm}"] <= one_pass_s)
        out[f"captured_{arm}"] = int(captured.sum())
        out[f"within_one_pass_{arm}"] = int(quick[arm].sum())
    both = (pairs.outcome_evasion == "captured") & (pairs.outcome_no_evasion == "captured")
    delta = pairs.end_time_s_evasion - pairs.end_time_s_no_evasion
    out["both_captured"] = int(both.sum())
    out["zero_delta_pairs"] = int((both & (delta == 0.0)).sum())  # evasion changed nothing
    for name, mask in (
        ("one_pass", both & quick["evasion"] & quick["no_evasion"]),
        ("longer", both & ~(quick["evasion"] & quick["no_evasion"])),
    ):
        vals = delta[mask].to_numpy()
        out[f"{name}_pairs"] = int(mask.sum())
        out[f"{name}_max_delta_s"] = float(vals.max()) if len(vals) else math.nan
        out[f"{name}_median_delta_s"] = float(np.median(vals)) if len(vals) else math.nan
    return out


def wide_pairs(episodes: pd.DataFrame) -> pd.DataFrame:
    """``run_experiment``'s long table (one row per episode and arm) in ``first_pass``' form."""
    columns = ("outcome", "end_time_s", "engagement_time_s")
    return pair_arms(episodes, ("evasion", "no_evasion"), columns)
