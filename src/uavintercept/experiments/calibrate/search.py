"""The Optuna study: TPE over the file's space, successive halving over its rungs.

The study lives in ``DIR/study.db`` (Optuna's SQLite storage), so a calibration killed at any
moment resumes where it was, and several processes can work on one study at once. Each trial:

1. samples a point of the space (TPE with the file's seed, multivariate, a constant liar for
   concurrent workers; ``startup_trials`` random trials first);
2. plays the Fig. 8 case and the paired experiment on the first rung's pairs, reports its
   distance (``distance.distance``) at that step, and goes on to the next rung's pairs only
   while the ``RungPruner`` keeps it; a completed trial's value is its distance on the last
   rung's pairs;
3. a point that validation refuses (a combination of values, or a search plan that cannot
   be laid) is pruned at once, with the reason in its ``invalid`` attribute.

Trials are compared only at equal pairs, so the Monte Carlo error of each rung is shared by
every trial it ranks; the survivors get more pairs (fresh draws: a rung's bearings are
stratified over its own pair count). ``--trials N`` is the number of finished (complete or
pruned) trials the study should hold: a rerun or another worker adds trials until it does. A
killed process's trial stays RUNNING until its heartbeat is ``GRACE_S`` old, then is failed.
"""

from __future__ import annotations

import errno
import math
import os
import time
import warnings
from collections.abc import Callable, Iterator
from contextlib import contextmanager
from pathlib import Path

from uavintercept.config.scenario import Scenario, ScenarioError
from uavintercept.errors import DamagedFileError, PlaceError
from uavintercept.experiments.calibrate import space
from uavintercept.experiments.calibrate.distance import distance
from uavintercept.experiments.calibrate.evaluate import evaluate
from uavintercept.experiments.calibrate.model import CalibrationFile

HEARTBEAT_S = 5
GRACE_S = 20
DB = "study.db"


def optuna_module():
    """Optuna, imported on demand with its experimental-feature warnings silenced."""
    from uavintercept.experiments.calibrate.model import CalibrationError

    try:
        import optuna
    except ImportError:
        raise CalibrationError(
            "calibrate needs Optuna: pip install 'uavintercept[calibrate]'"
        ) from None
    warnings.filterwarnings("ignore", category=optuna.exceptions.ExperimentalWarning)
    optuna.logging.set_verbosity(optuna.logging.WARNING)
    return optuna


class RungPruner:
    """Successive halving at the file's rungs: after reporting its distance at a rung's
    pairs, a trial goes on only if it is within the best ``max(1, n // eta)`` of the ``n``
    trials that have reported at that rung so far (ties kept). Asynchronous, as ASHA."""

    def __init__(self, rungs: list[int], reduction_factor: int):
        self.rungs, self.eta = list(rungs), reduction_factor

    def prune(self, study, trial) -> bool:
        """Optuna's pruner interface."""
        step = trial.last_step
        if step is None or step not in self.rungs[:-1]:
            return False
        mine = trial.intermediate_values[step]
        values = [
            t.intermediate_values[step]
            for t in study.get_trials(deepcopy=False)
            if step in t.intermediate_values and math.isfinite(t.intermediate_values[step])
        ]
        better = sum(v < mine for v in values)
        return not better < max(1, len(values) // self.eta)


@contextmanager
def study_errors(out: Path) -> Iterator[None]:
    """The study's database refusing as one line naming ``out/study.db``: a file that is not
    a readable SQLite database (truncated, overwritten, of another program) is a damaged file
    (``DamagedFileError``, exit status 2); one the system will not open, lock or write
    (``OperationalError``: permissions, a read-only or full disk) a ``PlaceError``."""
    optuna_module()  # (says how to install Optuna, and so SQLAlchemy, when it is missing)
    from sqlalchemy.exc import DatabaseError, OperationalError

    path = Path(out) / DB
    try:
        yield
    except OperationalError as err:
        if path.exists() and not path.is_file():  # (a path of the wrong kind: the input)
            raise DamagedFileError(
                f"{path}: is not a file (the calibration's study); move it away"
            ) from None
        cause = str(getattr(err, "orig", None) or err).splitlines()[0]
        message = f"the calibration's study cannot be used: {cause}"
        raise PlaceError(errno.EIO, message, str(path)) from None
    except DatabaseError as err:
        cause = str(getattr(err, "orig", None) or err).splitlines()[0]
        raise DamagedFileError(
            f"{path}: not a readable Optuna study ({cause}); move it away to start the "
            "calibration afresh (its trials are lost), or give another --out"
        ) from None


def open_study(cal: CalibrationFile, out: Path):
    """Create or load the file's study in ``out/study.db``."""
    optuna = optuna_module()
    from sqlalchemy.exc import SQLAlchemyError

    for attempt in range(3):  # two workers making the tables at once: one of them waits
        try:
            storage = optuna.storages.RDBStorage(
                f"sqlite:///{Path(out).absolute() / DB}",
                engine_kwargs={"connect_args": {"timeout": 120}},
                heartbeat_interval=HEARTBEAT_S,
                grace_period=GRACE_S,
            )
            break
        except SQLAlchemyError:
            if attempt == 2:
                raise
            time.sleep(1.0)
    sampler = optuna.samplers.TPESampler(
        seed=cal.sampler_seed,
        n_startup_trials=cal.budget.startup_trials,
        multivariate=True,
        constant_liar=True,
    )

    class Pruner(RungPruner, optuna.pruners.BasePruner):
        pass

    return optuna.create_study(
        study_name=cal.name,
        storage=storage,
        sampler=sampler,
        pruner=Pruner(cal.budget.rungs, cal.budget.reduction_factor),
        direction="minimize",
        load_if_exists=True,
    )


def finished(study) -> int:
    """Trials that count toward ``--trials``: complete or pruned."""
    optuna = optuna_module()
    states = (optuna.trial.TrialState.COMPLETE, optuna.trial.TrialState.PRUNED)
    return len(study.get_trials(deepcopy=False, states=states))


def objective(cal: CalibrationFile, mc: Scenario, fig8: Scenario) -> Callable:
    """The trial function of the module docstring."""
    optuna = optuna_module()

    def run(trial) -> float:
        with warnings.catch_warnings():
            warnings.simplefilter("ignore", UserWarning)  # the scenario's kinematics notes
            return play(trial)

    def play(trial) -> float:
        values = space.suggest(trial, cal.param)
        try:
            changes = space.trial_changes(values, cal.param, mc)
            sc_mc = space.apply_changes(mc, changes, "trial")
            sc_f8 = space.apply_changes(fig8, changes, "trial")
        except ScenarioError as err:
            trial.set_user_attr("invalid", str(err))
            raise optuna.TrialPruned() from None
        trial.set_user_attr("changes", changes)
        seed = mc.experiment.seed
        d = math.nan
        for i, pairs in enumerate(cal.budget.rungs):
            try:
                stats = evaluate(sc_mc, sc_f8, pairs=pairs, seed=seed)
            except ScenarioError as err:  # refused when the strategies are built (the plan)
                trial.set_user_attr("invalid", str(err))
                raise optuna.TrialPruned() from None
            d, gaps = distance(stats, cal.target)
            trial.set_user_attr(f"rung{i}", {"pairs": pairs, "distance": d, "stats": stats})
            trial.report(d, step=pairs)
            if i + 1 < len(cal.budget.rungs) and trial.should_prune():
                raise optuna.TrialPruned()
        return d

    return run


def run_search(
    cal: CalibrationFile,
    mc: Scenario,
    fig8: Scenario,
    out: Path,
    *,
    trials: int,
    on_trial: Callable[[object, int], None] | None = None,
) -> object:
    """Add trials to the study until it holds ``trials`` finished ones; return the study."""
    optuna = optuna_module()
    study = open_study(cal, out)
    optuna.storages.fail_stale_trials(study)  # a killed process's trial, once its beat is old
    done_before = finished(study)
    started, cpu = time.perf_counter(), time.process_time()

    def progress(st, frozen) -> None:
        if on_trial is not None:
            on_trial(frozen, finished(st))

    states = (optuna.trial.TrialState.COMPLETE, optuna.trial.TrialState.PRUNED)
    try:
        if done_before < trials:
            study.optimize(
                objective(cal, mc, fig8),
                n_trials=trials - done_before,
                callbacks=[optuna.study.MaxTrialsCallback(trials, states=states), progress],
                gc_after_trial=False,
            )
    finally:
        optuna.storages.fail_stale_trials(study)
        key = f"session:{time.strftime('%Y%m%dT%H%M%S')}:{os.getpid()}"
        study.set_user_attr(
            key,
            {
                "trials": finished(study) - done_before,
                "wall_s": time.perf_counter() - started,
                "cpu_s": time.process_time() - cpu,
            },
        )
    return study
