"""The search space: Optuna's suggestions and the scenario changes they stand for.

A parameter sets one or more scenario keys to one value (``key``), picks one of several
tables of changes (``choices`` of tables), or is a derived parameter of ``DERIVED`` that
computes several keys from one number. The string ``"none"`` as a choice stands for an
absent option (``None``, e.g. ``evasion.horizon_s``). Key parameters are applied first, then
derived ones in the file's order (a derived parameter reads the scenario so far, e.g. the
step ``dt_s``).
"""

from __future__ import annotations

import math
from collections.abc import Callable

from uavintercept.config.reading import flatten
from uavintercept.config.scenario import Scenario, ScenarioError
from uavintercept.experiments.calibrate.model import CalibrationError, Param
from uavintercept.rules.search import partition

NONE = "none"


def _anchor_radius(s: Scenario, radius_km: float) -> dict:
    """SPEC 4.1-4.2 with the chord moved out to ``radius_km`` from O: the defenders start on
    it, evenly spaced, and search the sector beyond it."""
    lo, hi = s.attackers.approach_bearing_deg
    center = s.protected_area.center_km
    polygon = partition.search_region(s.region.as_array(), center, radius_km, lo, hi)
    starts = partition.chord_anchors(center, radius_km, lo, hi, s.defenders.count)
    return {
        "search.region": "polygon",
        "search.polygon_km": polygon.tolist(),
        "search.anchors": "start",
        "defenders.start_km": starts.tolist(),
    }


def _turn_step(s: Scenario, step_deg: float) -> dict:
    """The study's "maximum heading variation" per step: both teams turn ``step_deg`` per
    ``dt_s`` (SPEC 6(b): 5 deg per 1 s step)."""
    rate = step_deg / s.dt_s
    return {"defenders.max_turn_rate_deg_s": rate, "attackers.max_turn_rate_deg_s": rate}


DERIVED: dict[str, Callable[[Scenario, float], dict]] = {
    "anchor_radius_km": _anchor_radius,
    "turn_step_deg": _turn_step,
}


def _label(choice: object) -> str:
    if isinstance(choice, dict):
        return ", ".join(f"{k}={v}" for k, v in flatten(choice).items())
    return str(choice)


def optuna_choices(p: Param) -> list:
    """The values Optuna picks among: the labels, the tables' labels, or the scalars."""
    if p.labels is not None:
        return list(p.labels)
    if any(isinstance(c, dict) for c in p.choices):
        return [_label(c) for c in p.choices]
    return list(p.choices)


def suggest(trial, params: list[Param]) -> dict:
    """One value per parameter (label -> Optuna's value) from an Optuna trial."""
    values = {}
    for p in params:
        if p.choices is not None:
            values[p.label] = trial.suggest_categorical(p.label, optuna_choices(p))
        elif p.integer:
            lo, hi = p.range
            values[p.label] = trial.suggest_int(p.label, int(lo), int(hi), log=p.log)
        else:
            values[p.label] = trial.suggest_float(p.label, *p.range, log=p.log)
    return values


def param_changes(p: Param, value: object, scenario: Scenario) -> dict:
    """The scenario changes of parameter ``p`` at Optuna's ``value``."""
    if p.choices is not None:
        value = p.choices[optuna_choices(p).index(value)]
        if isinstance(value, dict):
            return flatten(value)
        value = None if value == NONE else value
    if p.derived is not None:
        try:
            return DERIVED[p.derived](scenario, float(value))
        except ValueError as err:
            raise ScenarioError(f"{p.label} = {value}: {err}") from None
    return {k: value for k in p.keys}


def trial_changes(values: dict, params: list[Param], base: Scenario) -> dict:
    """All the scenario changes of one point of the space (key parameters, then derived)."""
    changes: dict = {}
    for p in params:
        if p.derived is None:
            changes.update(param_changes(p, values[p.label], base))
    for p in params:
        if p.derived is not None:
            so_far = apply_changes(base, changes, "space")
            changes.update(param_changes(p, values[p.label], so_far))
    return changes


def apply_changes(base: Scenario, changes: dict, where: str) -> Scenario:
    """``base.replace(**changes)``, with an unknown key or a refused value as one line."""
    changes = flatten(changes)
    data = base.model_dump(mode="python")
    for path in changes:
        node = data
        for part in path.split("."):
            if not isinstance(node, dict) or part not in node:
                raise CalibrationError(
                    f"{where}: unknown scenario key '{path}' (see `uavintercept scenario schema`)"
                )
            node = node[part]
    try:
        return base.replace(**changes)
    except ScenarioError as err:
        raise CalibrationError(f"{where}: {err}") from None


def endpoints(p: Param) -> list:
    """Values checked when the file loads: a range's ends, or every choice."""
    if p.choices is not None:
        return optuna_choices(p)
    lo, hi = p.range
    return [int(lo), int(hi)] if p.integer else [lo, hi]


def neighbours(p: Param, value: object, step: float) -> list:
    """One-at-a-time values around ``value``: every other choice, or a step of ``step`` of
    the range (a factor (hi/lo)**step on a log range) down and up, inside the range."""
    if p.choices is not None:
        return [c for c in optuna_choices(p) if c != value]
    lo, hi = p.range
    if p.log:
        factor = (hi / lo) ** step
        near = [value / factor, value * factor]
    else:
        near = [value - step * (hi - lo), value + step * (hi - lo)]
    near = [min(hi, max(lo, x)) for x in near]
    if p.integer:
        near = [int(round(x)) for x in near]
    out = []
    for x in near:
        if not math.isclose(x, value, rel_tol=1e-12) and x not in out:
            out.append(x)
    return out
