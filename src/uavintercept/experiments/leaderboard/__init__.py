"""A standard benchmark and leaderboard (docs/leaderboard.md): ``suite`` (the versioned task
lists in ``suites/``), ``play`` (every entry on every task, on the sweep's engines,
resumable), ``scores`` (scores, ranks, ``leaderboard.json`` and ``.md``), ``page``
(``leaderboard.html``)."""

from uavintercept.experiments.leaderboard.play import Plan, make_plan, play
from uavintercept.experiments.leaderboard.scores import write_board
from uavintercept.experiments.leaderboard.suite import (
    STANDARD,
    SuiteError,
    load_suite,
    suite_names,
)

__all__ = [
    "STANDARD",
    "Plan",
    "SuiteError",
    "load_suite",
    "make_plan",
    "play",
    "suite_names",
    "write_board",
]
