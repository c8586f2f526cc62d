"""uavintercept: UAV swarm active interception in 2D.

The public surface: load a scenario, simulate it, run paired experiments, and the
one-geometry functions of the study's algorithms for use in other simulators.

The names below are imported on first use (PEP 562), so ``import uavintercept`` and the
command line's start stay light until a name is needed.
"""

from __future__ import annotations

import importlib
from typing import TYPE_CHECKING

__version__ = "0.1.0"

_HOME = {
    "Outcome": "uavintercept.game.state",
    "Results": "uavintercept.records.results",
    "Scenario": "uavintercept.config.scenario",
    "ScenarioError": "uavintercept.config.scenario",
    "VOCase": "uavintercept.rules.evasion.vo",
    "anchored_partition": "uavintercept.rules.geometry",
    "load_scenario": "uavintercept.config.scenario",
    "preset_names": "uavintercept.config.scenario",
    "run_experiment": "uavintercept.experiments.paired",
    "run_sweep": "uavintercept.experiments.sweep",
    "simulate": "uavintercept.game.simulate",
    "sweep_path": "uavintercept.rules.geometry",
    "voronoi_cell": "uavintercept.rules.geometry",
    "vo_explain": "uavintercept.rules.evasion.vo",
    "vo_heading": "uavintercept.rules.evasion.vo",
}
__all__ = list(_HOME)

if TYPE_CHECKING:  # (for type checkers: the names of __all__, as they resolve)
    from uavintercept.config.scenario import Scenario, ScenarioError, load_scenario, preset_names  # noqa: F401
    from uavintercept.experiments.paired import run_experiment  # noqa: F401
    from uavintercept.experiments.sweep import run_sweep  # noqa: F401
    from uavintercept.game.simulate import simulate  # noqa: F401
    from uavintercept.game.state import Outcome  # noqa: F401
    from uavintercept.records.results import Results  # noqa: F401
    from uavintercept.rules.evasion.vo import VOCase, vo_explain, vo_heading  # noqa: F401
    from uavintercept.rules.geometry import anchored_partition, sweep_path, voronoi_cell  # noqa: F401


def __getattr__(name: str):
    home = _HOME.get(name)
    if home is None:
        raise AttributeError(f"module 'uavintercept' has no attribute {name!r}")
    value = getattr(importlib.import_module(home), name)
    globals()[name] = value  # the next lookup does not come here
    return value


def __dir__() -> list[str]:
    return sorted(set(globals()) | set(_HOME))
