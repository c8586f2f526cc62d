"""The shipped ``seed-calibrated`` preset played again, for the report (``reproduce``).

The calibration's report data (``calibration.json``) stores the best trial's statistics per
seed; ``rerun_preset`` loads the preset, checks that it is the calibration's best (the base
scenario with the stored changes), plays it on the same pairs and seeds, and says whether
every statistic comes out as stored.
"""

from __future__ import annotations

import math
import warnings

import numpy as np

from uavintercept.config.loading import load_scenario
from uavintercept.experiments.calibrate.evaluate import (
    fig8_statistics,
    paired_summary,
    paired_tables,
)
from uavintercept.experiments.calibrate.results import PRESET
from uavintercept.experiments.requirements import first_pass


def _same(a: float | None, b: float | None) -> bool:
    a = math.nan if a is None else a
    b = math.nan if b is None else b
    return (math.isnan(a) and math.isnan(b)) or math.isclose(a, b, rel_tol=1e-9, abs_tol=1e-9)


def rerun_preset(data: dict, *, one_pass_s: float) -> dict:
    """Play ``seed-calibrated`` as the calibration evaluated its best.

    Args:
        data: the calibration's report data.
        one_pass_s: the first-pass bound for ``requirements.first_pass`` (s).

    Returns:
        ``matches_best`` (the preset is the stored best), ``per_seed`` (statistics),
        ``fig8``, ``reproduces`` (every statistic as stored), ``first_pass`` (first seed).
    """
    changes = data["preset"]["changes"]
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", UserWarning)
        preset = load_scenario(PRESET)
        expected = load_scenario(data["scenario"]).replace(name=PRESET, **changes)
        fig8 = load_scenario(data["fig8"]).replace(**changes)
        pairs, seeds = data["budget"]["final_pairs"], data["budget"]["final_seeds"]
        f8 = fig8_statistics(fig8, attacker_range=True)
        per_seed, tables = [], []
        for seed in seeds:
            table = paired_tables(preset, pairs=pairs, seed=seed)
            tables.append(table)
            per_seed.append({**f8, **paired_summary(table)})
    stored = data["best"][0]["per_seed"]
    reproduces = all(
        _same(mine[k], theirs.get(k))
        for mine, theirs in zip(per_seed, stored, strict=True)
        for k in mine
    )
    centre = np.asarray(preset.protected_area.center_km)
    starts = np.asarray(preset.defenders.start_km or [centre], float)
    return {
        "start_range_km": float(np.hypot(*(starts - centre).T).min()),
        "matches_best": preset == expected,
        "seeds": seeds,
        "pairs": pairs,
        "per_seed": per_seed,
        "fig8": f8,
        "reproduces": reproduces,
        "first_pass": first_pass(tables[0], one_pass_s),
    }
