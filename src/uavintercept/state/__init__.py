"""The types every layer passes: the game state, what each side knows, the event log, the
views strategies get, and a played batch's remains (SPEC §0, §5).

Batch first: every array has the episode axis B first (a single episode is B = 1). This
package imports NumPy only, none of the package's layers (``config``, ``rules``,
``strategies``, ``game``, ``records``, ...): they all import it.
"""

from uavintercept.state.game import GameState, HeadingMemos, Outcome, TeamState
from uavintercept.state.knowledge import AttackerKnowledge, Detections, TrackState
from uavintercept.state.log import EventLog
from uavintercept.state.pictures import Pictures
from uavintercept.state.rollout import Rollout
from uavintercept.state.views import AttackerView, DefenderView, attacker_view, defender_view
from uavintercept.state.world import World

__all__ = [
    "AttackerKnowledge",
    "AttackerView",
    "DefenderView",
    "Detections",
    "EventLog",
    "GameState",
    "HeadingMemos",
    "Outcome",
    "Pictures",
    "Rollout",
    "TeamState",
    "TrackState",
    "World",
    "attacker_view",
    "defender_view",
]
