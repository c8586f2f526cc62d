"""The views strategies get (SPEC §5): what one side knows at time t, never the full state.

The defenders get a ``DefenderView`` (their own team plus their shared tracks of the
attackers), the attackers an ``AttackerView`` (their own team plus their known sets K_j). The
information limits are the types. A view holds the live batch arrays (B first), so the same
view value serves the Python loop and, row by row, a strategy's per-episode kernel.
"""

from __future__ import annotations

from typing import NamedTuple

import numpy as np

from uavintercept.state.game import TeamState
from uavintercept.state.world import World


class DefenderView(NamedTuple):
    """What the defenders know at time t.

    Attributes:
        own: the defenders' TeamState: pos (B, N, 2) km, heading (B, N) rad, active (B, N).
        heading_memo: (B, N, 3) their ``HeadingMemos`` rows (an exact cos/sin cache).
        time_s: (B,) time, s.
        done: (B,) bool, the episode has ended.
        tracked: (B, M) bool, the network holds a track of attacker j.
        target_pos: (B, M, 2) km, the tracks' positions (valid where tracked).
        target_heading: (B, M) rad, the tracks' headings (valid where tracked).
        first_detector: (B, M) int64, the defender that first detected j (-1: not yet).
        seen: (B, N, M) bool, this step's fan detections.
        own_tracked: (B, N, M) bool, defender i's own picture holds attacker j (SPEC 12.4).
        own_target_pos: (B, N, M, 2) km, its estimate of j's position (valid where held).
        own_target_vel: (B, N, M, 2) km/s, its estimate of j's velocity.
        own_target_cov: (B, N, M, 2, 2) km^2, the position estimate's covariance (zeros
            with the exact filter).
        pictures_shared: (B,) bool, every defender's picture is the network's this step
            (always with perfect links, SPEC 12.3): the network fields are each one's own.

    With limited links (``[comms]``) the network fields (``tracked``, ``target_pos``,
    ``target_heading``) are: tracked by some picture, at the estimate with the latest
    measurement (SPEC 12.4).
    """

    own: TeamState
    heading_memo: np.ndarray
    time_s: np.ndarray
    done: np.ndarray
    tracked: np.ndarray
    target_pos: np.ndarray
    target_heading: np.ndarray
    first_detector: np.ndarray
    seen: np.ndarray
    own_tracked: np.ndarray
    own_target_pos: np.ndarray
    own_target_vel: np.ndarray
    own_target_cov: np.ndarray
    pictures_shared: np.ndarray


class AttackerView(NamedTuple):
    """What the attackers know at time t.

    Attributes:
        own: the attackers' TeamState: pos (B, M, 2) km, heading (B, M) rad, active (B, M).
        heading_memo: (B, M, 3) their ``HeadingMemos`` rows (an exact cos/sin cache).
        time_s: (B,) time, s.
        done: (B,) bool, the episode has ended.
        known: (B, M, N) bool, defender i is in attacker j's known set K_j.
        threat_pos: (B, M, N, 2) km, j's estimates of the defenders' positions (valid
            where known).
        threat_heading: (B, M, N) rad, j's estimates of their headings (valid where known).
        threat_memo: (B, M, N, 3) ``HeadingMemos`` rows of the estimated headings.
        seen: (B, M, N) bool, this step's fan detections.
    """

    own: TeamState
    heading_memo: np.ndarray
    time_s: np.ndarray
    done: np.ndarray
    known: np.ndarray
    threat_pos: np.ndarray
    threat_heading: np.ndarray
    threat_memo: np.ndarray
    seen: np.ndarray


def defender_view(world: World) -> DefenderView:
    """The defenders' view at time t (the world's arrays, not copies)."""
    state, tracks, pics = world.state, world.tracks, world.pictures
    return DefenderView(
        state.defenders,
        world.memos.defenders,
        state.time_s,
        state.done,
        tracks.tracked,
        tracks.pos,
        tracks.heading,
        tracks.first_detector,
        world.seen.by_defenders,
        pics.known,
        pics.est[:, :, :, 0:2],
        pics.est[:, :, :, 2:4],
        pics.cov[:, :, :, 0:2, 0:2],
        pics.shared,
    )


def attacker_view(world: World) -> AttackerView:
    """The attackers' view at time t (the world's arrays, not copies)."""
    state, know = world.state, world.know
    return AttackerView(
        state.attackers,
        world.memos.attackers,
        state.time_s,
        state.done,
        know.known,
        know.pos,
        know.heading,
        know.memo,
        world.seen.by_attackers,
    )
