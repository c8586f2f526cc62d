"""Joint calibration against the study's figures (SPEC 6(d)), on Optuna.

The parts, each a small module:

- ``model``: the calibration file (TOML): targets, search space, budget; validated on load.
- ``space``: the search space: Optuna suggestions, scenario changes, derived parameters.
- ``distance``: the statistics a target may name and the documented distance to the study.
- ``evaluate``: one configuration evaluated on the Fig. 8 case and the paired experiment.
- ``search``: the Optuna study (SQLite, TPE, successive halving), resumable and shareable.
- ``finish``: the re-evaluation of the best trials, the sensitivity table, importances.
- ``results``: the report data (``calibration.json``) and the calibrated preset.
- ``runner``: the whole calibration into one directory; ``rerun``: the preset played again
  for the report.

Optuna is imported only by ``search`` and ``finish`` (the ``calibrate`` extra).
"""
