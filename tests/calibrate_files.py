"""Tiny calibration files for the calibration tests: 2-3 trials of a few pairs, short games."""

from __future__ import annotations

from pathlib import Path

TINY = """
name = "tiny"
sampler_seed = 1

[fixed]
t_max_s = {t_max}
allow_capture_radius_above_threat = true

[budget]
trials = {trials}
rungs = [3, 6]
startup_trials = 2
final_top = 1
final_pairs = 4
final_seeds = [1, 2]

[[target]]
statistic = "fig8.engagement_share"
study = "engagement_share"

[[target]]
statistic = "paired.max"
study = "max_gain_s"
gap = "log"

[[target]]
statistic = "paired.both_captured_share"
study = 1.0
gap = "absolute"

[[target]]
statistic = "paired.p_positive"
study = "p_positive"
gap = "z"
range = [0.891, 0.948]

[[param]]
key = "capture_radius_km"
range = [0.5, 8.0]
log = true

[[param]]
key = "tracking.attacker_memory"
choices = ["persistent", "visible_only"]

[[param]]
name = "step"
choices = [{{ dt_s = 1.0 }}, {{ dt_s = 0.5 }}]
labels = ["dt 1 s", "dt 0.5 s"]

"""


def tiny_file(directory: Path, *, trials: int = 3, t_max: float = 400.0) -> Path:
    """Write the tiny calibration file into ``directory`` and return its path."""
    path = Path(directory) / "tiny.toml"
    path.write_text(TINY.format(trials=trials, t_max=t_max))
    return path
