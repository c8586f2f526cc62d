"""uavintercept: UAV swarm active interception in 2D.

The public surface: load a scenario, simulate it, run paired experiments; the strategy
interface (``Strategy``, ``StrategyBase``, ``StrategyKernel``, the views, ``kernel``,
``register_strategy``) for strategies of one's own; and the one-geometry functions of the
study's algorithms for use in other simulators.

The names below are imported on first use (PEP 562), so ``import uavintercept`` and the
command line's start stay light until a name is needed.
"""

from __future__ import annotations

import importlib
from typing import TYPE_CHECKING

from uavintercept.version import __version__  # noqa: F401 (the public name)

_HOME = {
    "anchored_partition": "uavintercept.rules.checked_geometry",
    "AttackerView": "uavintercept.state",
    "DefenderView": "uavintercept.state",
    "GameParams": "uavintercept.config.params",
    "GameState": "uavintercept.state",
    "HeadingMemos": "uavintercept.state",
    "kernel": "uavintercept.compile.jit",
    "load_scenario": "uavintercept.config.loading",
    "Outcome": "uavintercept.state",
    "preset_names": "uavintercept.config.loading",
    "register_strategy": "uavintercept.strategies.registry",
    "Results": "uavintercept.records.results",
    "RoleCode": "uavintercept.config.options",
    "run_experiment": "uavintercept.experiments.paired",
    "Scenario": "uavintercept.config.scenario",
    "ScenarioError": "uavintercept.config.scenario",
    "run_sweep": "uavintercept.experiments.sweep",
    "simulate": "uavintercept.game.simulate",
    "Strategy": "uavintercept.strategies.base",
    "StrategyBase": "uavintercept.strategies.base",
    "StrategyKernel": "uavintercept.strategies.base",
    "sweep_path": "uavintercept.rules.checked_geometry",
    "TeamParams": "uavintercept.config.params",
    "TeamState": "uavintercept.state",
    "vo_explain": "uavintercept.rules.evasion.vo",
    "vo_heading": "uavintercept.rules.evasion.vo",
    "VOCase": "uavintercept.rules.evasion.cases",
    "voronoi_cell": "uavintercept.rules.checked_geometry",
    "write_run": "uavintercept.run_files",
}
__all__ = list(_HOME)

if TYPE_CHECKING:  # (for type checkers: the names of __all__, as they resolve)
    from uavintercept.compile.jit import kernel  # noqa: F401
    from uavintercept.config.loading import load_scenario, preset_names  # noqa: F401
    from uavintercept.config.options import RoleCode  # noqa: F401
    from uavintercept.config.params import GameParams, TeamParams  # noqa: F401
    from uavintercept.config.scenario import Scenario, ScenarioError  # noqa: F401
    from uavintercept.experiments.paired import run_experiment  # noqa: F401
    from uavintercept.experiments.sweep import run_sweep  # noqa: F401
    from uavintercept.game.simulate import simulate  # noqa: F401
    from uavintercept.records.results import Results  # noqa: F401
    from uavintercept.rules.checked_geometry import anchored_partition, sweep_path, voronoi_cell  # noqa: F401
    from uavintercept.rules.evasion.cases import VOCase  # noqa: F401
    from uavintercept.rules.evasion.vo import vo_explain, vo_heading  # noqa: F401
    from uavintercept.run_files import write_run  # noqa: F401
    from uavintercept.state import (  # noqa: F401  # noqa: F401
        AttackerView,
        DefenderView,
        GameState,
        HeadingMemos,
        Outcome,
        TeamState,
    )
    from uavintercept.strategies.base import Strategy, StrategyBase, StrategyKernel  # noqa: F401
    from uavintercept.strategies.registry import register_strategy  # noqa: F401


def __getattr__(name: str):
    home = _HOME.get(name)
    if home is None:
        raise AttributeError(f"module 'uavintercept' has no attribute {name!r}")
    value = getattr(importlib.import_module(home), name)
    globals()[name] = value  # the next lookup does not come here
    return value


def __dir__() -> list[str]:
    return sorted(set(globals()) | set(_HOME))
