"""The world of a batch of episodes: every array the step is played on (``game.step``)."""

from __future__ import annotations

from typing import TYPE_CHECKING, NamedTuple

import numpy as np

from uavintercept.state.game import GameState, HeadingMemos
from uavintercept.state.knowledge import AttackerKnowledge, Detections, TrackState
from uavintercept.state.log import EventLog
from uavintercept.state.pictures import Pictures

if TYPE_CHECKING:
    from uavintercept.config.params import GameParams


class World(NamedTuple):
    """Everything one batch of episodes is played on, (B, ...) arrays updated in place.

    Attributes:
        game: the compiled scenario.
        state: the game at the current time.
        memos: the agents' heading memos (each thread of the fused driver has its own).
        seen: this step's fan detections (an ended episode's are zeros).
        tracks: the defenders' tracks of the attackers.
        know: the attackers' known sets.
        log: the per-attacker event log.
        pictures: each defender's own picture of the attackers (SPEC 12.3).
        imperfect: None where sensing, tracking and links are all perfect (SPEC 5(b)), else
            True. A type, not a value, to the compiled step: with None the stages of SPEC
            12 (detection draws, Kalman filters, limited links) are not even compiled into
            a driver (``rules.sensing.tracks.sense_episode``).
    """

    game: GameParams
    state: GameState
    memos: HeadingMemos
    seen: Detections
    tracks: TrackState
    know: AttackerKnowledge
    log: EventLog
    pictures: Pictures
    imperfect: bool | None = None

    @classmethod
    def start(
        cls,
        game: GameParams,
        state: GameState,
        sense_key: np.ndarray | None = None,
        *,
        imperfect: bool,
    ) -> World:
        """The world of ``state`` (whose arrays it takes as they are) before anything was
        sensed: no memos, detections, tracks, sightings or events yet.

        Args:
            game: the compiled scenario.
            state: the game at t = 0 (B episodes).
            sense_key: (B,) uint64, each episode's sensing stream key
                (``game.initial.EpisodeRngs.sense_keys``); None: zeros.
            imperfect: some part of SPEC 12 is not perfect
                (``rules.sensing.detect.perfect_sensing``).
        """
        B, N = state.defenders.active.shape
        M = state.attackers.active.shape[1]
        return cls(
            game,
            state,
            HeadingMemos.empty(B, N, M),
            Detections.empty(B, N, M, sense_key),
            TrackState.empty(B, N, M),
            AttackerKnowledge.empty(B, M, N),
            EventLog.start(state.attackers.pos, game.center, game.radius),
            Pictures.empty(B, N, M, game.comms_delay + 1 if game.comms_limited else 0),
            True if imperfect else None,
        )

    def batched(self) -> tuple:
        """Every field but the game and the switch: the values with the episode axis first
        (``with_batched`` puts them back)."""
        return tuple(self)[1:-1]

    def with_batched(self, values: tuple) -> World:
        """This world with the values of :meth:`batched` replaced."""
        return self._make((self.game, *values, self.imperfect))
