"""After the search: the best trials re-evaluated, a sensitivity table, importances.

- **Re-evaluation.** The ``final_top`` complete trials of lowest distance are played again on
  ``final_pairs`` pairs at every seed of ``final_seeds``; they are ranked first by how many
  of their figures (one per seed and target with a ``range``) fall outside the study's
  precision, then by their mean distance over those seeds (the search's own value is one
  draw, and the smallest of many noisy draws is biased low: the re-evaluation removes that
  winner's curse). Without ranges, the mean distance alone ranks them.
- **Sensitivity.** Around the best, each parameter alone moves to its neighbours
  (``space.neighbours``: every other choice, or a step of the range down and up), played on
  ``final_pairs`` pairs at the first final seed: what each change does to the figures.
- **Importances.** Optuna's PED-ANOVA importances (its default evaluator, no extra
  dependency): how much each parameter's distribution differs between the best
  ``TOP_QUANTILE`` of the trials and all of them, for the distance on the first rung's pairs,
  over every trial that reached it (all trials at equal pairs).

Every evaluation is kept in the study's attributes as soon as it is made, so an interrupted
finish resumes without repeating one.
"""

from __future__ import annotations

import math
import warnings
from collections.abc import Callable
from inspect import signature

import numpy as np

from uavintercept.config.scenario import Scenario, ScenarioError
from uavintercept.experiments.calibrate import space
from uavintercept.experiments.calibrate.distance import distance, outside
from uavintercept.experiments.calibrate.evaluate import evaluate, spread
from uavintercept.experiments.calibrate.model import CalibrationFile
from uavintercept.experiments.calibrate.search import optuna_module
from uavintercept.records.results import to_json

TOP_QUANTILE = 0.1  # PED-ANOVA: the best tenth of the trials


def _clean(stats: dict) -> dict:
    """NaN as None: what the study's JSON attributes hold."""
    import json

    return json.loads(to_json(stats))


def _restore(stats: dict) -> dict:
    return {k: (math.nan if v is None else v) for k, v in stats.items()}


def cached(study, key: str, compute: Callable[[], dict]) -> dict:
    """The study attribute ``key``, computed and stored first if absent."""
    if key not in study.user_attrs:
        with warnings.catch_warnings():
            warnings.simplefilter("ignore", UserWarning)
            study.set_user_attr(key, _clean(compute()))
    return _restore(study.user_attrs[key])


def _scenarios(changes: dict, mc: Scenario, fig8: Scenario) -> tuple[Scenario, Scenario]:
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", UserWarning)  # the scenario's kinematics notes
        return (
            space.apply_changes(mc, changes, "best"),
            space.apply_changes(fig8, changes, "best"),
        )


def reevaluate(study, cal: CalibrationFile, mc: Scenario, fig8: Scenario, say) -> list[dict]:
    """The best complete trials on ``final_pairs`` x ``final_seeds``, best mean first."""
    optuna = optuna_module()
    complete = study.get_trials(deepcopy=False, states=(optuna.trial.TrialState.COMPLETE,))
    chosen = sorted(complete, key=lambda t: (t.value, t.number))[: cal.budget.final_top]
    rows = []
    for t in chosen:
        sc_mc, sc_f8 = _scenarios(t.user_attrs["changes"], mc, fig8)
        per_seed = []
        for seed in cal.budget.final_seeds:
            say(f"re-evaluating trial {t.number}, seed {seed}")
            per_seed.append(
                cached(
                    study,
                    f"final:{t.number}:{seed}",
                    lambda m=sc_mc, f=sc_f8, s=seed: evaluate(
                        m, f, pairs=cal.budget.final_pairs, seed=s, attacker_range=True
                    ),
                )
            )
        dists = [distance(s, cal.target) for s in per_seed]
        misses = [outside(cal.target, s) for s in per_seed]
        rows.append(
            {
                "trial": t.number,
                "params": t.params,
                "changes": t.user_attrs["changes"],
                "search_distance": t.value,
                "distances": [d for d, _ in dists],
                "mean_distance": float(np.mean([d for d, _ in dists])),
                "gaps": {k: float(np.mean([g[k] for _, g in dists])) for k in dists[0][1]},
                "outside": misses,
                "misses": sum(len(m) for m in misses),
                "seeds": cal.budget.final_seeds,
                "per_seed": per_seed,
                "spread": spread(per_seed),
            }
        )
    return sorted(rows, key=lambda r: (r["misses"], r["mean_distance"], r["trial"]))


def sensitivity(study, cal: CalibrationFile, mc: Scenario, fig8: Scenario, best: dict, say):
    """One-at-a-time changes around ``best`` (a row of ``reevaluate``)."""
    seed, pairs = cal.budget.final_seeds[0], cal.budget.final_pairs
    centre = best["per_seed"][0]
    rows = []
    for p in cal.param:
        for value in space.neighbours(p, best["params"][p.label], cal.budget.sensitivity_step):
            values = {**best["params"], p.label: value}
            row = {"param": p.label, "best_value": best["params"][p.label], "value": value}
            try:
                changes = space.trial_changes(values, cal.param, mc)
                sc_mc, sc_f8 = _scenarios(changes, mc, fig8)
            except ScenarioError as err:
                rows.append({**row, "invalid": str(err)})
                continue
            say(f"sensitivity: {p.label} = {value}")
            stats = cached(
                study,
                f"sens:{best['trial']}:{p.label}:{value!r}",
                lambda m=sc_mc, f=sc_f8: evaluate(m, f, pairs=pairs, seed=seed),
            )
            d, _ = distance(stats, cal.target)
            rows.append(
                {
                    **row,
                    "distance": d,
                    "stats": stats,
                    "delta_max_s": stats["paired.max"] - centre["paired.max"],
                    "delta_share": stats["fig8.engagement_share"] - centre["fig8.engagement_share"],
                }
            )
    return {"trial": best["trial"], "seed": seed, "pairs": pairs, "centre": centre, "rows": rows}


def importances(study, cal: CalibrationFile) -> dict:
    """PED-ANOVA importances for the first rung's distance (empty with under 3 trials)."""
    optuna = optuna_module()
    first = cal.budget.rungs[0]
    names = {p.label for p in cal.param}
    trials = [
        t
        for t in study.get_trials(deepcopy=False)
        if first in t.intermediate_values
        and math.isfinite(t.intermediate_values[first])
        and set(t.params) == names
    ]
    values = [t.intermediate_values[first] for t in trials]
    if len(trials) < 3 or max(values) == min(values):
        return {}
    tmp = optuna.create_study(direction="minimize")
    for t, v in zip(trials, values, strict=True):
        tmp.add_trial(
            optuna.trial.create_trial(params=t.params, distributions=t.distributions, value=v)
        )
    ped = optuna.importance.PedAnovaImportanceEvaluator
    # the quantile's name: baseline_quantile in Optuna 3.6, target_quantile from 4
    name = (
        "target_quantile" if "target_quantile" in signature(ped).parameters else "baseline_quantile"
    )
    evaluator = ped(**{name: TOP_QUANTILE})
    imp = optuna.importance.get_param_importances(tmp, evaluator=evaluator)
    return {
        "evaluator": "PED-ANOVA",
        "target_quantile": TOP_QUANTILE,
        "pairs": first,
        "trials": len(trials),
        "importances": dict(imp),
    }
