"""The calibration's report data (``calibration.json``) and its best as a preset.

``calibration.json`` holds everything the report's joint-calibration section prints: the
file's targets and space, the trial counts and costs, the re-evaluated best trials (every
statistic per seed, with mean, min and max), the importances, the sensitivity table and the
joint-feasibility counts. ``seed-calibrated.toml`` is the paired experiment's scenario with
the best trial's changes, named ``seed-calibrated``.
"""

from __future__ import annotations

import itertools
import os
from pathlib import Path

from uavintercept import __version__
from uavintercept.config.scenario import Scenario
from uavintercept.experiments.calibrate.distance import gap
from uavintercept.experiments.calibrate.model import CalibrationFile
from uavintercept.experiments.calibrate.search import finished, optuna_module
from uavintercept.experiments.calibrate.space import apply_changes, flatten
from uavintercept.records.results import to_json

PRESET = "seed-calibrated"


def trial_counts(study) -> dict:
    """Trials by state; ``invalid``: pruned because validation refused the point."""
    optuna = optuna_module()
    s = optuna.trial.TrialState
    trials = study.get_trials(deepcopy=False)
    count = {name: sum(t.state == st for t in trials) for name, st in (
        ("complete", s.COMPLETE), ("pruned", s.PRUNED), ("failed", s.FAIL),
        ("running", s.RUNNING),
    )}  # fmt: skip
    count["invalid"] = sum("invalid" in t.user_attrs for t in trials)
    count["finished"] = finished(study)
    return count


def costs(study) -> dict:
    """CPU and wall seconds: of the trials' evaluations, and of every process's session."""
    trials = study.get_trials(deepcopy=False)
    rung = [v for t in trials for k, v in t.user_attrs.items() if k.startswith("rung")]
    extra = [v for k, v in study.user_attrs.items() if k.startswith(("final:", "sens:"))]
    sessions = {k: v for k, v in study.user_attrs.items() if k.startswith("session:")}
    return {
        "trial_cpu_s": sum(r["stats"]["cpu_s"] for r in rung),
        "trial_wall_s": sum(r["stats"]["wall_s"] for r in rung),
        "finish_cpu_s": sum(v["cpu_s"] for v in extra),
        "finish_wall_s": sum(v["wall_s"] for v in extra),
        "sessions": sessions,
    }


def feasibility(study, cal: CalibrationFile) -> dict:
    """How many trials come near each target, and each pair of targets, at the first rung.

    Near: the target's gap at most ``target.near``. A pair that no trial meets together,
    while each is met alone, is a pair of the study's figures the searched space cannot
    reproduce at once.
    """
    first = cal.budget.rungs[0]
    stats = [
        t.user_attrs["rung0"]["stats"] for t in study.get_trials(deepcopy=False)
        if "rung0" in t.user_attrs
    ]  # fmt: skip
    near = {
        t.name: [gap(s.get(t.statistic), t.value, t.gap, t.scale) <= t.near for s in stats]
        for t in cal.target
    }
    pairs = {
        f"{a} & {b}": sum(x and y for x, y in zip(near[a], near[b], strict=True))
        for a, b in itertools.combinations(near, 2)
    }
    every = sum(all(col) for col in zip(*near.values(), strict=True)) if stats else 0
    return {
        "pairs": first,
        "trials": len(stats),
        "near": {t.name: t.near for t in cal.target},
        "alone": {k: sum(v) for k, v in near.items()},
        "together": pairs,
        "all": every,
    }


def build(study, cal: CalibrationFile, *, file: str, command: str, best: list, sens, imp) -> dict:
    """The whole report data."""
    return {
        "version": __version__,
        "name": cal.name,
        "file": file,
        "command": command,
        "scenario": cal.scenario,
        "fig8": cal.fig8,
        "fixed": flatten(dict(cal.fixed)),
        "targets": [
            {
                "name": t.name,
                "statistic": t.statistic,
                "study": t.value,
                "gap": t.gap,
                "weight": t.weight,
                "scale": t.scale,
                "near": t.near,
            }
            for t in cal.target
        ],  # fmt: skip
        "space": [p.model_dump(exclude_none=True) | {"name": p.label} for p in cal.param],
        "budget": cal.budget.model_dump(),
        "sampler": {"name": "TPESampler", "seed": cal.sampler_seed, "multivariate": True},
        "trials": trial_counts(study),
        "costs": costs(study),
        "best": best,
        "importances": imp,
        "sensitivity": sens,
        "feasibility": feasibility(study, cal),
        "preset": {"name": PRESET, "changes": {**flatten(dict(cal.fixed)), **best[0]["changes"]}}
        if best
        else None,
    }


def preset_scenario(base: Scenario, data: dict) -> Scenario:
    """The calibrated preset: ``base`` (the file's unmodified paired scenario) with the
    report data's preset changes, named ``seed-calibrated``."""
    changes = data["preset"]["changes"]
    return apply_changes(base, changes, "preset").replace(name=PRESET)


def write(out: Path, data: dict, preset: Scenario | None) -> Path:
    """Write ``calibration.json`` (and ``seed-calibrated.toml``) atomically into ``out``."""
    path = Path(out) / "calibration.json"
    _atomic(path, to_json(data))
    if preset is not None:
        best = data["best"][0]
        head = (
            "# The joint calibration's best configuration (docs/reproduction.md, joint\n"
            f"# calibration): trial {best['trial']} of `{data['command']}`,\n"
            f"# mean distance {best['mean_distance']:.3f} over seeds {best['seeds']}.\n"
        )
        _atomic(Path(out) / f"{PRESET}.toml", head + preset.to_toml())
    return path


def _atomic(path: Path, text: str) -> None:
    tmp = path.with_name(f".{path.name}.tmp")
    tmp.write_text(text)
    os.replace(tmp, path)
