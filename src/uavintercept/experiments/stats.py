"""Statistics of paired designs (SPEC 6(c)-4): Delta T over pairs captured in both arms."""

from __future__ import annotations

import math

import numpy as np
import pandas as pd

PERCENTILES = (5.0, 50.0, 92.4, 95.0)
# the study's figures (SPEC 6(a)): engagement 42 s = 22.5% of the total; 305/330 pairs with
# Delta T > 0; largest gain 5.84 s
STUDY = {
    "engagement_s": 42.0,
    "engagement_share": 0.225,
    "total_s": 42.0 / 0.225,
    "detection_s": 42.0 / 0.225 - 42.0,  # derived: the Fig. 8 case's first detection
    "p_positive": 305 / 330,
    "max_gain_s": 5.84,
    "pairs": 330,
}
SEED_MAX_GAIN_S = STUDY["max_gain_s"]  # the study's "maximum 5.84 s"
OUTCOMES = ("captured", "breached", "timeout")


def wilson_interval(successes: int, n: int, z: float = 1.959963984540054) -> tuple[float, float]:
    """Wilson score interval of a binomial proportion (95% by default)."""
    if n == 0:
        return (math.nan, math.nan)
    p = successes / n
    denom = 1 + z * z / n
    centre = (p + z * z / (2 * n)) / denom
    half = z * math.sqrt(p * (1 - p) / n + z * z / (4 * n * n)) / denom
    return (max(0.0, centre - half), min(1.0, centre + half))


def pair_arms(
    table: pd.DataFrame,
    arms: tuple[str, str],
    columns: tuple[str, ...] = ("outcome", "end_time_s"),
    shared: tuple[str, ...] = (),
) -> pd.DataFrame:
    """The table of pairs of a paired design: one row per episode, its two arms side by side.

    Args:
        table: one row per episode and arm, with ``episode``, ``arm`` and the columns named.
        arms: the two arm names, in the order of the columns made.
        columns: the per-arm columns, each made into ``<column>_<arm>`` for both arms.
        shared: columns that are the same in both arms (the start positions), kept once, as
            the first arm has them.

    Returns:
        ``episode``, then ``<column>_<arm>`` column by column (both arms of each), then the
        ``shared`` columns; rows in episode order: the ``pairs`` of
        :func:`paired_statistics`.
    """
    # (the columns chosen before pivoting: ``values=`` would make one object array of them all)
    wide = table[["episode", "arm", *columns, *shared]].pivot(index="episode", columns="arm")
    out = {"episode": wide.index.to_numpy()}
    out |= {f"{col}_{arm}": wide[(col, arm)].to_numpy() for col in columns for arm in arms}
    out |= {col: wide[(col, arms[0])].to_numpy() for col in shared}
    return pd.DataFrame(out)


def paired_statistics(pairs: pd.DataFrame, a: str, b: str) -> dict:
    """Delta T = T(a) - T(b) over pairs captured in both arms, and the 2x2 outcome table.

    Args:
        pairs: one row per episode with ``outcome_<arm>`` and ``end_time_s_<arm>``.
        a, b: arm names (``evasion``, ``no_evasion``).

    Returns:
        A JSON-ready dict: ``n_pairs``, ``n_both_captured``, ``delta_t_s`` (the values),
        ``p_positive`` with ``p_positive_wilson95``, ``max``, ``median``, ``mean``,
        ``percentiles`` (5, 50, 92.4, 95), ``p_le_5_84``, and ``outcome_table``
        (rows: arm b's outcome, columns: arm a's).
    """
    both = (pairs[f"outcome_{a}"] == "captured") & (pairs[f"outcome_{b}"] == "captured")
    delta = (pairs.loc[both, f"end_time_s_{a}"] - pairs.loc[both, f"end_time_s_{b}"]).to_numpy()
    n = len(delta)
    positive = int((delta > 0).sum())
    table = {
        ob: {
            oa: int(((pairs[f"outcome_{b}"] == ob) & (pairs[f"outcome_{a}"] == oa)).sum())
            for oa in OUTCOMES
        }
        for ob in OUTCOMES
    }
    out = {
        "arms": [a, b],
        "n_pairs": int(len(pairs)),
        "n_both_captured": n,
        "outcome_table": table,
        "capture_rate": {
            arm: float((pairs[f"outcome_{arm}"] == "captured").mean()) for arm in (a, b)
        },
        "breach_rate": {
            arm: float((pairs[f"outcome_{arm}"] == "breached").mean()) for arm in (a, b)
        },
        "delta_t_s": delta.tolist(),
    }
    if n == 0:
        return out
    out.update(
        {
            "p_positive": positive / n,
            "n_positive": positive,
            "p_positive_wilson95": list(wilson_interval(positive, n)),
            "max": float(delta.max()),
            "min": float(delta.min()),
            "median": float(np.median(delta)),
            "mean": float(delta.mean()),
            "percentiles": {f"{q:g}": float(np.percentile(delta, q)) for q in PERCENTILES},
            "p_le_5_84": float((delta <= SEED_MAX_GAIN_S).mean()),
        }
    )
    return out
