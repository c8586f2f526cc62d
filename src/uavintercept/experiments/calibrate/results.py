"""The calibration's report data (``calibration.json``) and its best as a preset.

``calibration.json`` holds everything the report's joint-calibration section prints: the
file's targets and space, the trial counts and costs, the re-evaluated best trials (every
statistic per seed, with mean, min and max), the importances, the sensitivity table and the
joint-feasibility counts. ``seed-calibrated.toml`` is the paired experiment's scenario with
the best trial's changes, named ``seed-calibrated``.
"""

from __future__ import annotations

import itertools
from pathlib import Path

import numpy as np

from uavintercept.config.reading import flatten
from uavintercept.config.scenario import Scenario
from uavintercept.experiments.calibrate.distance import met as meets
from uavintercept.experiments.calibrate.distance import target_gap
from uavintercept.experiments.calibrate.model import CalibrationFile
from uavintercept.experiments.calibrate.search import finished, optuna_module
from uavintercept.experiments.calibrate.space import apply_changes
from uavintercept.files import write_atomically
from uavintercept.records.results import to_json
from uavintercept.version import __version__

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


def _last_rung_stats(study, cal: CalibrationFile) -> list[dict]:
    """The statistics of every complete trial on the last rung's pairs (with its changes)."""
    key = f"rung{len(cal.budget.rungs) - 1}"
    return [
        {**t.user_attrs[key]["stats"], "changes": t.user_attrs["changes"], "trial": t.number}
        for t in study.get_trials(deepcopy=False)
        if key in t.user_attrs
    ]


def feasibility(study, cal: CalibrationFile) -> dict:
    """How many complete trials (last rung) meet each target and check, alone and in pairs;
    and for each target, the closest value among the trials meeting every other target.

    Met: inside the target's ``range``, or without one a gap at most ``near``
    (``distance.met``). A pair that no trial meets together, while each is met alone, is a
    pair of the study's figures the searched space cannot reproduce at once. ``points``: every
    trial's target figures and which targets it meets (the report's trade-off figure).
    """
    stats = _last_rung_stats(study, cal)
    every = [*cal.target, *cal.check]
    gaps = {t.name: [target_gap(t, s) for s in stats] for t in every}
    met = {t.name: [meets(t, s) for s in stats] for t in every}
    together = {
        f"{a} & {b}": sum(x and y for x, y in zip(met[a], met[b], strict=True))
        for a, b in itertools.combinations(met, 2)
    }
    targets = [t.name for t in cal.target]
    closest = {}
    for t in cal.target:
        others = [i for i in range(len(stats)) if all(met[o][i] for o in targets if o != t.name)]
        if others:
            i = min(others, key=lambda k: gaps[t.name][k])
            closest[t.name] = {"trials": len(others), "value": stats[i].get(t.statistic)}
        else:
            closest[t.name] = {"trials": 0, "value": None}
    return {
        "pairs": cal.budget.rungs[-1],
        "trials": len(stats),
        "near": {t.name: t.near for t in every},
        "range": {t.name: t.range for t in every if t.range is not None},
        "checks": [t.name for t in cal.check],
        "alone": {k: sum(v) for k, v in met.items()},
        "together": together,
        "all_targets": sum(all(met[n][i] for n in targets) for i in range(len(stats))),
        "all": sum(all(col) for col in zip(*met.values(), strict=True)) if stats else 0,
        "closest_given_the_others": closest,
        "points": [
            {
                "trial": s["trial"],
                "values": {t.statistic: s.get(t.statistic) for t in cal.target},
                "met": [t.name for t in cal.target if met[t.name][i]],
            }
            for i, s in enumerate(stats)
        ],
    }


RATIO_EDGES = (0.0, 0.6, 0.8, 0.9, 0.95, 1.0, 1.05, 1.1, 1.6)  # capture over threat radius


def by_capture_ratio(study, cal: CalibrationFile, base: Scenario) -> list[dict]:
    """Complete trials (last rung) by capture radius over threat radius: how many, and the
    spread of their max Delta T and of their share of pairs captured in both arms."""
    rows = []
    stats = _last_rung_stats(study, cal)
    ratio = [
        s["changes"].get("capture_radius_km", base.capture_radius_km)
        / s["changes"].get("threat_radius_km", base.threat_radius_km)
        for s in stats
    ]
    for lo, hi in itertools.pairwise(RATIO_EDGES):
        inside = [s for s, r in zip(stats, ratio, strict=True) if lo <= r < hi]
        if not inside:
            continue
        mx = np.array([s["paired.max"] for s in inside], float)
        both = np.array([s["paired.both_captured_share"] for s in inside], float)
        rows.append(
            {
                "ratio": [lo, hi],
                "trials": len(inside),
                "min_max_delta_s": float(np.nanmin(mx)) if np.isfinite(mx).any() else None,
                "median_max_delta_s": float(np.nanmedian(mx)) if np.isfinite(mx).any() else None,
                "median_both_captured": float(np.median(both)),
            }
        )
    return rows


def build(
    study,
    cal: CalibrationFile,
    base: Scenario,
    *,
    file: str,
    command: str,
    best: list,
    sens,
    imp,
) -> dict:
    """The whole report data (``base``: the paired experiment's scenario of the trials)."""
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
                "se": t.se,
                "range": t.range,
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
        "checks": [
            {
                "name": t.name,
                "statistic": t.statistic,
                "study": t.value,
                "gap": t.gap,
                "near": t.near,
                "range": t.range,
            }
            for t in cal.check
        ],  # fmt: skip
        "feasibility": feasibility(study, cal),
        "by_capture_ratio": by_capture_ratio(study, cal, base),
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
    write_atomically(path, to_json(data))
    if preset is not None:
        best = data["best"][0]
        head = (
            "# The joint calibration's best configuration (docs/reproduction.md, joint\n"
            f"# calibration): trial {best['trial']} of `{data['command']}`,\n"
            f"# mean distance {best['mean_distance']:.3f} over seeds {best['seeds']}.\n"
        )
        write_atomically(Path(out) / f"{PRESET}.toml", head + preset.to_toml())
    return path
