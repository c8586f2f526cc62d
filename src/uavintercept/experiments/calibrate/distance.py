"""The statistics a target may name, and the distance of a configuration to the study.

Distance (smaller is closer): ``D = sum_t w_t * g_t`` over the file's targets, with the gap
``g_t`` of statistic ``x`` to the study's value ``y``:

- ``relative``: ``|x - y| / y``;
- ``log``: ``|ln(max(x, y / 100) / y)|``: a factor away counts the same above and below, and
  a value at or under a hundredth of the study's (a maximum Delta T <= 0, say) counts as
  ``ln 100``; for a figure that can be off by orders of magnitude (max Delta T);
- ``absolute``: ``|x - y| / scale`` (scale 1 unless given).

A statistic that could not be computed (no pair captured in both arms, say) gives the gap
``MISSING_GAP``. Monte Carlo error is handled where the statistics are made, not here: a
trial is compared with others only at equal pairs (``search``), and the best are ranked by
their mean distance over several seeds (``finish``).
"""

from __future__ import annotations

import math

MISSING_GAP = 10.0
LOG_FLOOR = 0.01  # of the study's value

FIG8 = {
    "fig8.captured": "1 if the Fig. 8 case ends in capture, else 0",
    "fig8.end_time_s": "total time of the Fig. 8 case, s",
    "fig8.first_detection_s": "first detection by the defenders, s",
    "fig8.engagement_s": "end time minus first detection, s",
    "fig8.engagement_share": "engagement time over the total (the study's 22.5%)",
    "fig8.in_fan_share": "time inside a defender fan over the total",
    "fig8.attacker_range_at_detection_km": "attacker's distance from O at first detection, km",
}
PAIRED = {
    "paired.p_positive": "P(Delta T > 0) over the pairs captured in both arms",
    "paired.max": "max Delta T, s",
    "paired.median": "median Delta T, s",
    "paired.p92_4": "92.4th percentile of Delta T, s (reading R2)",
    "paired.p_le_5_84": "P(Delta T <= 5.84 s)",
    "paired.both_captured_share": "share of the pairs captured in both arms",
    "paired.capture_rate_evasion": "capture rate with evasion",
    "paired.capture_rate_no_evasion": "capture rate without evasion",
    "paired.breach_rate_evasion": "breach rate with evasion",
    "paired.breach_rate_no_evasion": "breach rate without evasion",
    "paired.undetected_breach_share": "share of the evasion arm breached undetected",
    "paired.median_engagement_s_evasion": "median engagement time of captures, evasion, s",
    "paired.median_engagement_s_no_evasion": "median engagement time of captures, none, s",
}
STATISTICS = {**FIG8, **PAIRED}


def gap(x: float | None, y: float, kind: str, scale: float | None = None) -> float:
    """The gap of statistic ``x`` to the study's ``y`` (module docstring)."""
    if x is None or not math.isfinite(x):
        return MISSING_GAP
    if kind == "relative":
        return abs(x - y) / y
    if kind == "log":
        return abs(math.log(max(x, LOG_FLOOR * y) / y))
    if kind == "absolute":
        return abs(x - y) / (scale or 1.0)
    raise ValueError(f"unknown gap kind {kind!r}")


def distance(stats: dict, targets: list) -> tuple[float, dict]:
    """The distance and each target's weighted gap (name -> gap).

    Args:
        stats: statistic name -> value (``evaluate.evaluate``).
        targets: the file's ``model.Target`` list.
    """
    gaps = {
        t.name: t.weight * gap(stats.get(t.statistic), t.value, t.gap, t.scale) for t in targets
    }
    return float(sum(gaps.values())), gaps
