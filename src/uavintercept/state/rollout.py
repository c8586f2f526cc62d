"""What one batch of episodes leaves behind when it has been played (``game`` makes it,
``records`` turns it into tables)."""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

from uavintercept.state.game import GameState
from uavintercept.state.knowledge import AttackerKnowledge, TrackState
from uavintercept.state.log import EventLog


@dataclass
class Rollout:
    """What one batch of episodes leaves behind.

    Attributes:
        final: the GameState when every episode had ended.
        log: per-attacker events (EventLog, (B, M) arrays).
        tracks: the defenders' tracks (first detections, first detectors).
        knowledge: the attackers' known sets (first sightings).
        defender_memory, attacker_memory: the strategies' final memories (each a NamedTuple
            of batched arrays, or ()).
        steps: number of steps played (the longest episode).
        fused: whether the fused driver played it.
    """

    final: GameState
    log: EventLog
    tracks: TrackState
    knowledge: AttackerKnowledge
    defender_memory: Any
    attacker_memory: Any
    steps: int
    fused: bool
