"""Fan sensors -> what each side knows (SPEC §5): tracks, known sets and the views strategies get.

Strategies never see the full ``GameState``: the defenders get a ``DefenderView`` (their own
team plus their shared tracks of the attackers), the attackers an ``AttackerView`` (their own
team plus their known sets K_j). The information limits are the types.
"""

from __future__ import annotations

from typing import NamedTuple

import numpy as np

from uavintercept.config.options import AttackerMemory, DefenderTracks, VelocityKnowledge
from uavintercept.config.params import GameParams
from uavintercept.game.state import GameState, TeamState
from uavintercept.rules.sensing import tracks as tk
from uavintercept.rules.sensing.fan import fan_detect_batch

DEFENDER_MODES = {
    DefenderTracks.PERSISTENT: tk.MEMORY_PERSISTENT,
    DefenderTracks.TRACK_LOSS: tk.MEMORY_TRACK_LOSS,
}
ATTACKER_MODES = {
    AttackerMemory.PERSISTENT: tk.MEMORY_PERSISTENT,
    AttackerMemory.LAST_SEEN: tk.MEMORY_LAST_SEEN,
    AttackerMemory.VISIBLE_ONLY: tk.MEMORY_VISIBLE_ONLY,
}
VELOCITY_MODES = {
    VelocityKnowledge.EXACT: tk.VELOCITY_EXACT,
    VelocityKnowledge.FINITE_DIFFERENCE: tk.VELOCITY_FINITE_DIFFERENCE,
}


class Detections(NamedTuple):
    """One step's fan detections: ``by_defenders`` (B, N, M), ``by_attackers`` (B, M, N)."""

    by_defenders: np.ndarray
    by_attackers: np.ndarray


class TrackState(NamedTuple):
    """The defenders' shared tracks (SPEC 5(b)); arrays (B, M, ...) unless noted."""

    tracked: np.ndarray
    pos: np.ndarray
    heading: np.ndarray
    last_seen_s: np.ndarray
    first_s: np.ndarray
    first_detector: np.ndarray
    pair_first_s: np.ndarray  # (B, N, M)

    @classmethod
    def empty(cls, B: int, N: int, M: int) -> TrackState:
        """No attacker detected yet."""
        nan = np.full((B, M), np.nan)
        return cls(
            np.zeros((B, M), np.bool_),
            np.zeros((B, M, 2)),
            np.zeros((B, M)),
            nan.copy(),
            nan.copy(),
            np.full((B, M), -1, np.int64),
            np.full((B, N, M), np.nan),
        )


class AttackerKnowledge(NamedTuple):
    """The attackers' known sets and estimates (SPEC 5(b)); arrays (B, M, N, ...)."""

    known: np.ndarray
    pos: np.ndarray
    heading: np.ndarray
    seen_pos: np.ndarray
    seen_heading: np.ndarray
    seen_s: np.ndarray
    pair_first_s: np.ndarray

    @classmethod
    def empty(cls, B: int, M: int, N: int) -> AttackerKnowledge:
        """No defender seen yet."""
        return cls(
            np.zeros((B, M, N), np.bool_),
            np.zeros((B, M, N, 2)),
            np.zeros((B, M, N)),
            np.zeros((B, M, N, 2)),
            np.zeros((B, M, N)),
            np.full((B, M, N), np.nan),
            np.full((B, M, N), np.nan),
        )


class DefenderView(NamedTuple):
    """What the defenders know at time t.

    Attributes:
        own: the defenders' TeamState (B, N, ...).
        time_s, done: (B,).
        tracked: (B, M) bool, the network holds a track of attacker j.
        target_pos, target_heading: (B, M, 2), (B, M): the tracks (valid where tracked).
        first_detector: (B, M) int64, the defender that first detected j (-1: not yet).
        seen: (B, N, M) bool, this step's fan detections.
    """

    own: TeamState
    time_s: np.ndarray
    done: np.ndarray
    tracked: np.ndarray
    target_pos: np.ndarray
    target_heading: np.ndarray
    first_detector: np.ndarray
    seen: np.ndarray


class AttackerView(NamedTuple):
    """What the attackers know at time t.

    Attributes:
        own: the attackers' TeamState (B, M, ...).
        time_s, done: (B,).
        known: (B, M, N) bool, defender i is in attacker j's known set K_j.
        threat_pos, threat_heading: (B, M, N, 2), (B, M, N): j's estimates (valid where known).
    """

    own: TeamState
    time_s: np.ndarray
    done: np.ndarray
    known: np.ndarray
    threat_pos: np.ndarray
    threat_heading: np.ndarray


def detect(params: GameParams, state: GameState) -> Detections:
    """Both sides' fan tests on the state at time t (SPEC 5(b) detection test)."""
    d, a = state.defenders, state.attackers
    pd, pa = params.defenders, params.attackers
    by_d = fan_detect_batch(
        d.pos,
        d.heading,
        d.active,
        pd.sensor_range,
        pd.sensor_half_angle,
        a.pos,
        a.active,
        state.done,
    )
    by_a = fan_detect_batch(
        a.pos,
        a.heading,
        a.active,
        pa.sensor_range,
        pa.sensor_half_angle,
        d.pos,
        d.active,
        state.done,
    )
    return Detections(by_d, by_a)


def update_knowledge(
    params: GameParams,
    state: GameState,
    det: Detections,
    tracks: TrackState,
    memory: AttackerKnowledge,
) -> None:
    """Fold one step's detections into both sides' knowledge (buffers updated in place)."""
    s = params.scenario
    a, d = state.attackers, state.defenders
    tk.update_defender_tracks(
        det.by_defenders,
        a.pos,
        a.heading,
        a.active,
        params.attackers.speed,
        d.pos,
        state.time_s,
        state.done,
        DEFENDER_MODES[s.tracking.defenders],
        s.tracking.coast_s,
        params.dt,
        *tracks,
    )
    tk.update_attacker_memory(
        det.by_attackers,
        d.pos,
        d.heading,
        params.defenders.speed,
        a.pos,
        state.time_s,
        state.done,
        ATTACKER_MODES[s.tracking.attacker_memory],
        VELOCITY_MODES[s.tracking.velocity],
        s.attackers.share_knowledge,
        *memory,
    )


def sense(
    params: GameParams,
    state: GameState,
    tracks: TrackState,
    memory: AttackerKnowledge,
) -> Detections:
    """:func:`detect`, then :func:`update_knowledge`, fused in one kernel (the loop's path).

    The same numbers as the two calls (``tests/test_perf_paths.py``), in one parallel pass
    over the episodes instead of four.
    """
    s = params.scenario
    d, a = state.defenders, state.attackers
    pd, pa = params.defenders, params.attackers
    by_d, by_a = tk.sense_batch(
        d.pos, d.heading, d.active, pd.sensor_range, pd.sensor_half_angle, pd.speed,
        a.pos, a.heading, a.active, pa.sensor_range, pa.sensor_half_angle, pa.speed,
        state.time_s, state.done, DEFENDER_MODES[s.tracking.defenders],
        s.tracking.coast_s, params.dt, ATTACKER_MODES[s.tracking.attacker_memory],
        VELOCITY_MODES[s.tracking.velocity], s.attackers.share_knowledge, *tracks, *memory,
    )  # fmt: skip
    return Detections(by_d, by_a)


def defender_view(state: GameState, tracks: TrackState, det: Detections) -> DefenderView:
    """The defenders' view at time t."""
    return DefenderView(
        state.defenders,
        state.time_s,
        state.done,
        tracks.tracked,
        tracks.pos,
        tracks.heading,
        tracks.first_detector,
        det.by_defenders,
    )


def attacker_view(state: GameState, memory: AttackerKnowledge) -> AttackerView:
    """The attackers' view at time t."""
    return AttackerView(
        state.attackers, state.time_s, state.done, memory.known, memory.pos, memory.heading
    )
