"""A calibration's size, bounded before any trial runs (docs/model.md#limits).

Each field of the file's budget has a limit of its own (``model``: trials, rungs, final
stage); here the whole is counted. A trial plays at most every rung's pairs (fresh pairs at
each rung, two episodes a pair, plus the Fig. 8 episode); the final stage re-evaluates
``final_top`` trials on ``final_pairs`` at every final seed, and the sensitivity plays every
parameter's neighbours once more at the first seed. A calibration whose episodes could exceed
``MAX_CALIBRATION_EPISODES`` is refused in one line naming the counts; a large one warns with
its estimate of the work, as ``run`` does.
"""

from __future__ import annotations

from uavintercept.config import limits
from uavintercept.config.scenario import Scenario
from uavintercept.experiments.calibrate.model import CalibrationError, CalibrationFile


def neighbour_count(param) -> int:
    """At most how many values the sensitivity plays for ``param`` (``space.neighbours``:
    one down and one up on a range; every other choice)."""
    return 2 if param.choices is None else len(param.choices) - 1


def episodes_bound(cal: CalibrationFile, trials: int) -> dict[str, int]:
    """The most episodes each stage of a calibration of ``trials`` trials may play."""
    b = cal.budget
    per_trial = 2 * sum(b.rungs) + len(b.rungs)
    final = 2 * b.final_pairs + 1
    stages = {
        "search": trials * per_trial,
        "final": min(b.final_top, trials) * len(b.final_seeds) * final,
        "sensitivity": (sum(neighbour_count(p) for p in cal.param) * final if b.sensitivity else 0),
    }
    stages["total"] = sum(stages.values())
    return stages


def check_size(cal: CalibrationFile, trials: int, mc: Scenario, source: str) -> int:
    """Refuse a calibration that may play more than ``MAX_CALIBRATION_EPISODES`` episodes;
    warn when its work is large (``limits.warn_if_large``); returns the bound.

    Raises:
        CalibrationError: ``<file>: up to <n> episodes (...); at most <limit> ...``.
    """
    limits.check_int(trials, "--trials", 1, limits.MAX_TRIALS)
    e = episodes_bound(cal, trials)
    if e["total"] > limits.MAX_CALIBRATION_EPISODES:
        raise CalibrationError(
            f"{source}: up to {e['total']:,} episodes ({trials:,} trials x up to "
            f"{2 * sum(cal.budget.rungs) + len(cal.budget.rungs):,} episodes each over "
            f"budget.rungs = {cal.budget.rungs}, then {e['final'] + e['sensitivity']:,} in the "
            f"final stage); at most {limits.MAX_CALIBRATION_EPISODES:,} episodes a "
            "calibration: fewer trials (--trials, budget.trials) or smaller budget.rungs"
        )
    limits.warn_if_large(
        episodes=e["total"],
        steps=mc.steps,
        agents=mc.defenders.count + mc.attackers.count,
        what="this calibration",
    )
    return e["total"]
