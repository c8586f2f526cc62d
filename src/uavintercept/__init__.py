"""uavintercept: UAV swarm active interception in 2D.

The public surface: load a scenario, simulate it, run paired experiments, and the
one-geometry functions of the study's algorithms for use in other simulators.
"""

__version__ = "0.1.0"

from uavintercept.api import simulate
from uavintercept.evasion import VOCase, vo_explain, vo_heading
from uavintercept.experiment import run_experiment
from uavintercept.geometry import anchored_partition, sweep_path, voronoi_cell
from uavintercept.results import Results
from uavintercept.scenario import Scenario, ScenarioError, load_scenario, preset_names
from uavintercept.state import Outcome

__all__ = [
    "Outcome",
    "Results",
    "Scenario",
    "ScenarioError",
    "VOCase",
    "anchored_partition",
    "load_scenario",
    "preset_names",
    "run_experiment",
    "simulate",
    "sweep_path",
    "voronoi_cell",
    "vo_explain",
    "vo_heading",
]
