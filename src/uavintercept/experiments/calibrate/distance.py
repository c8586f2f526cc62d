"""The statistics a target may name, and the distance of a configuration to the study.

Distance (smaller is closer): ``D = sum_t w_t * g_t`` over the file's targets, with the gap
``g_t`` of statistic ``x`` to the study's value ``y``:

- ``relative``: ``|x - y| / y``;
- ``log``: ``|ln(max(x, y / 100) / y)|``: a factor away counts the same above and below, and
  a value at or under a hundredth of the study's (a maximum Delta T <= 0, say) counts as
  ``ln 100``; for a figure that can be off by orders of magnitude (max Delta T);
- ``absolute``: ``|x - y| / scale`` (scale 1 unless given);
- ``z``: ``|x - y| / se``, the gap in standard errors of the figure as this trial played it
  (``standard_error``): for a proportion of ``PROPORTIONS``, the binomial
  ``sqrt(y (1 - y) / n)`` at the study's value ``y`` over the ``n`` pairs it was counted on,
  never below the target's floor; for any other figure (the largest Delta T, the Fig. 8
  case's deterministic share), the floor alone. The floor is the target's ``se``, or a
  quarter of its ``range`` (the study's precision interval read as +-2 standard errors).

A statistic that could not be computed (no pair captured in both arms, say) gives the gap
``MISSING_GAP``. A target with a ``range`` is *met* when its figure lies inside it; one
without, when its gap is at most ``near`` (``met``). Beyond the ``z`` gap, Monte Carlo
error is handled where the statistics are made: a trial is compared with others only at
equal pairs (``search``), and the best are ranked by their figures over several seeds
(``finish``).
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
# the proportions, and what each is a share of: every pair played ("pairs"), or the pairs
# captured in both arms ("both"), the n of their binomial standard error
PROPORTIONS = {
    "paired.p_positive": "both",
    "paired.p_le_5_84": "both",
    "paired.both_captured_share": "pairs",
    "paired.capture_rate_evasion": "pairs",
    "paired.capture_rate_no_evasion": "pairs",
    "paired.breach_rate_evasion": "pairs",
    "paired.breach_rate_no_evasion": "pairs",
    "paired.undetected_breach_share": "pairs",
}
GAPS = ("relative", "log", "absolute", "z")


def sample_size(statistic: str, stats: dict) -> int | None:
    """The pairs a proportion of ``PROPORTIONS`` was counted on (None: not a proportion, or
    the pairs are not known)."""
    over = PROPORTIONS.get(statistic)
    pairs = stats.get("paired.pairs")
    if over is None or pairs is None or not math.isfinite(pairs):
        return None
    if over == "pairs":
        return int(round(pairs))
    share = stats.get("paired.both_captured_share")
    return None if share is None or not math.isfinite(share) else int(round(share * pairs))


def standard_error(target, stats: dict) -> float:
    """The standard error of ``target``'s figure as ``stats`` played it (module docstring):
    the binomial one of a proportion at the study's value, never below the target's floor."""
    floor = target.se_floor
    n = sample_size(target.statistic, stats)
    if not n:
        return floor
    y = target.value
    return max(floor, math.sqrt(y * (1.0 - y) / n))


def gap(
    x: float | None,
    y: float,
    kind: str,
    scale: float | None = None,
    se: float | None = None,
) -> float:
    """The gap of statistic ``x`` to the study's ``y`` (module docstring); ``se`` is the
    standard error of a ``z`` gap."""
    if x is None or not math.isfinite(x):
        return MISSING_GAP
    if kind == "relative":
        return abs(x - y) / y
    if kind == "log":
        return abs(math.log(max(x, LOG_FLOOR * y) / y))
    if kind == "absolute":
        return abs(x - y) / (scale or 1.0)
    if kind == "z":
        if not se or not se > 0:
            raise ValueError("a z gap needs a positive standard error")
        return abs(x - y) / se
    raise ValueError(f"unknown gap kind {kind!r}")


def target_gap(target, stats: dict) -> float:
    """The unweighted gap of ``target`` (a ``model.Target``) in ``stats``."""
    se = standard_error(target, stats) if target.gap == "z" else None
    return gap(stats.get(target.statistic), target.value, target.gap, target.scale, se)


def met(target, stats: dict) -> bool:
    """Whether ``stats`` meet ``target``: inside its ``range`` if it has one, else a gap at
    most ``near``."""
    if target.range is None:
        return target_gap(target, stats) <= target.near
    x = stats.get(target.statistic)
    lo, hi = target.range
    return x is not None and math.isfinite(x) and lo <= x <= hi


def outside(targets: list, stats: dict) -> list[str]:
    """The names of the targets with a ``range`` whose figure in ``stats`` falls outside it."""
    return [t.name for t in targets if t.range is not None and not met(t, stats)]


def distance(stats: dict, targets: list) -> tuple[float, dict]:
    """The distance and each target's weighted gap (name -> gap).

    Args:
        stats: statistic name -> value (``evaluate.evaluate``).
        targets: the file's ``model.Target`` list.
    """
    gaps = {t.name: t.weight * target_gap(t, stats) for t in targets}
    return float(sum(gaps.values())), gaps
