"""One configuration evaluated: the Fig. 8 case and the paired experiment (SPEC 6(c)).

The paired experiment is protocol P1's evasion design (``paired.DESIGNS["evasion"]``) played
in memory, without files: every episode k twice, from the same state and random stream. Its
statistics are ``stats.paired_statistics``'; ``evaluate_seeds`` repeats it over several design
seeds and gives each statistic's mean, minimum and maximum, the Monte Carlo spread the report
shows beside the figures.
"""

from __future__ import annotations

import math
import time

import numpy as np
import pandas as pd

from uavintercept.config.scenario import Scenario
from uavintercept.experiments.paired import DESIGNS
from uavintercept.experiments.stats import pair_arms, paired_statistics
from uavintercept.game.simulate import simulate


def fig8_statistics(scenario: Scenario, *, attacker_range: bool = True) -> dict:
    """The ``fig8.*`` statistics of one episode of ``scenario``.

    Args:
        scenario: the Fig. 8 case (fixed starts).
        attacker_range: also find the attacker's distance from O at the first detection
            (records the episode's trajectory).
    """
    res = simulate(scenario, episodes=1, record=1 if attacker_range else 0)
    row = res.episodes.iloc[0]
    total = float(row["end_time_s"])
    detect = float(row["first_detection_by_defenders_s"])
    out = {
        "fig8.captured": float(row["outcome"] == "captured"),
        "fig8.end_time_s": total,
        "fig8.first_detection_s": detect,
        "fig8.engagement_s": float(row["engagement_time_s"]),
        "fig8.engagement_share": float(row["engagement_time_s"]) / total,
        "fig8.in_fan_share": float(row["in_fan_time_s"]) / total,
        "fig8.attacker_range_at_detection_km": math.nan,
    }
    if attacker_range and math.isfinite(detect):
        traj = res.trajectories
        k = int(np.argmin(np.abs(traj["time_s"][:, 0] - detect)))
        gap = traj["att_pos"][k, 0, 0] - np.asarray(scenario.protected_area.center_km)
        out["fig8.attacker_range_at_detection_km"] = float(np.hypot(*gap))
    return out


def paired_tables(scenario: Scenario, *, pairs: int, seed: int) -> pd.DataFrame:
    """Both arms of the evasion design, one row per episode (``outcome_<arm>``, ...)."""
    arms = DESIGNS["evasion"]
    table = pd.concat(
        simulate(
            scenario.replace(**arm.changes), episodes=pairs, seed=seed, record=0
        ).episodes.assign(arm=arm.name)
        for arm in arms
    )
    names = (arms[0].name, arms[1].name)
    per_arm = ("outcome", "end_time_s", "engagement_time_s", "first_detection_by_defenders_s")
    out = pair_arms(table, names, per_arm, shared=("attacker_start_bearing_deg",))
    for arm in names:
        out[f"detected_{arm}"] = out.pop(f"first_detection_by_defenders_s_{arm}").notna()
    return out


def paired_summary(pairs: pd.DataFrame) -> dict:
    """The ``paired.*`` statistics of a table of ``paired_tables``."""
    st = paired_statistics(pairs, "evasion", "no_evasion")
    n = st["n_pairs"]
    out = {
        "paired.pairs": float(n),
        "paired.both_captured_share": st["n_both_captured"] / n,
        "paired.undetected_breach_share": float(
            ((pairs.outcome_evasion == "breached") & ~pairs.detected_evasion).mean()
        ),
    }
    for arm in ("evasion", "no_evasion"):
        out[f"paired.capture_rate_{arm}"] = st["capture_rate"][arm]
        out[f"paired.breach_rate_{arm}"] = st["breach_rate"][arm]
        captured = pairs[f"outcome_{arm}"] == "captured"
        eng = pairs.loc[captured, f"engagement_time_s_{arm}"]
        out[f"paired.median_engagement_s_{arm}"] = float(eng.median()) if len(eng) else math.nan
    for key, name in (("p_positive", "p_positive"), ("max", "max"), ("median", "median")):
        out[f"paired.{name}"] = float(st.get(key, math.nan))
    out["paired.p92_4"] = float(st.get("percentiles", {}).get("92.4", math.nan))
    out["paired.p_le_5_84"] = float(st.get("p_le_5_84", math.nan))
    return out


def evaluate(
    mc: Scenario, fig8: Scenario, *, pairs: int, seed: int, attacker_range: bool = False
) -> dict:
    """All statistics of one configuration, plus its cost (``cpu_s``, ``wall_s``).

    Args:
        mc: the paired experiment's scenario (protocol P1 starts).
        fig8: the Fig. 8 case with the same changes.
        pairs: pairs of the paired experiment.
        seed: its design seed.
        attacker_range: also compute ``fig8.attacker_range_at_detection_km``.
    """
    wall, cpu = time.perf_counter(), time.process_time()
    stats = fig8_statistics(fig8, attacker_range=attacker_range)
    stats.update(paired_summary(paired_tables(mc, pairs=pairs, seed=seed)))
    stats["cpu_s"] = time.process_time() - cpu
    stats["wall_s"] = time.perf_counter() - wall
    return stats


def spread(per_seed: list[dict]) -> dict:
    """Mean, min and max of every statistic over seeds (non-finite values left out)."""
    out = {}
    for key in per_seed[0]:
        vals = np.array([s[key] for s in per_seed], float)
        vals = vals[np.isfinite(vals)]
        out[key] = (
            {"mean": float(vals.mean()), "min": float(vals.min()), "max": float(vals.max())}
            if len(vals)
            else {"mean": math.nan, "min": math.nan, "max": math.nan}
        )
    return out
