"""uavintercept: UAV swarm active interception in 2D."""

__version__ = "0.1.0"

from uavintercept.api import simulate
from uavintercept.results import Results
from uavintercept.scenario import Scenario, ScenarioError, load_scenario, preset_names
from uavintercept.state import Outcome

__all__ = [
    "Outcome",
    "Results",
    "Scenario",
    "ScenarioError",
    "load_scenario",
    "preset_names",
    "simulate",
]
