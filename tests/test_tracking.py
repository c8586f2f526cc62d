"""Track keeping (SPEC 5(b)): persistent, track_loss, last_seen, visible_only, sharing."""

from __future__ import annotations

import math

import numpy as np
from numba import njit

from uavintercept.config.options import AttackerMemory, DefenderTracks, VelocityKnowledge
from uavintercept.config.params import TeamParams
from uavintercept.rules.sensing import tracks as tk
from uavintercept.state import AttackerKnowledge, GameState, TeamState, TrackState

from reference.batches import minimal_game

PERSISTENT, TRACK_LOSS = int(DefenderTracks.PERSISTENT), int(DefenderTracks.TRACK_LOSS)
LAST_SEEN, VISIBLE_ONLY = int(AttackerMemory.LAST_SEEN), int(AttackerMemory.VISIBLE_ONLY)
REMEMBERED = int(AttackerMemory.PERSISTENT)  # the attackers' mode (PERSISTENT is the defenders')
EXACT, FINITE_DIFFERENCE = int(VelocityKnowledge.EXACT), int(VelocityKnowledge.FINITE_DIFFERENCE)


def teams(N, M, speed=1.0):
    z = np.zeros(0)
    return (
        TeamParams(np.full(N, speed), z, z, z, z, z, z, np.zeros(N)),
        TeamParams(np.full(M, speed), z, z, z, z, z, z, np.zeros(M)),
    )


def state(def_pos, def_heading, att_pos, t):
    B, N = def_heading.shape
    M = att_pos.shape[1]
    return GameState(
        TeamState(def_pos, def_heading, np.ones((B, N), bool)),
        TeamState(att_pos, np.zeros((B, M)), np.ones((B, M), bool)),
        np.array([t]),
        np.zeros(B, bool),
        np.zeros(B, np.int8),
    )


@njit(cache=True)
def _defenders(game, st, seen, tracks):
    for b in range(seen.shape[0]):
        tk.defender_tracks_episode(b, game, st, seen, tracks)


@njit(cache=True)
def _attackers(game, st, seen, memo, know):
    for b in range(seen.shape[0]):
        tk.attacker_memory_episode(b, game, st, seen, memo, know, np.uint64(0), 0)


def defender_step(tracks, seen, att_pos, t, mode, coast=30.0):
    B, N, M = seen.shape
    d, a = teams(N, M)
    game = minimal_game(np.zeros((3, 2)))._replace(
        defender_tracks=mode, coast_s=coast, defenders=d, attackers=a
    )
    _defenders(game, state(np.zeros((B, N, 2)), np.zeros((B, N)), att_pos, t), seen, tracks)


def test_defender_tracks_persistent_and_loss():
    for mode, alive_after in ((PERSISTENT, True), (TRACK_LOSS, False)):
        tr = TrackState.empty(1, 2, 1)
        pos = np.array([[[5.0, 0.0]]])
        defender_step(tr, np.array([[[False], [True]]]), pos, 10.0, mode)
        assert tr.tracked[0, 0] and tr.first_s[0, 0] == 10.0 and tr.first_detector[0, 0] == 1
        for t in range(11, 50):
            defender_step(tr, np.zeros((1, 2, 1), bool), pos + t, float(t), mode)
            if t <= 40:
                assert tr.tracked[0, 0]
        assert tr.tracked[0, 0] == alive_after
        assert tr.pair_first_s[0, 1, 0] == 10.0 and math.isnan(tr.pair_first_s[0, 0, 0])


def test_coasting_extrapolates_at_constant_velocity():
    tr = TrackState.empty(1, 1, 1)
    defender_step(tr, np.ones((1, 1, 1), bool), np.array([[[0.0, 0.0]]]), 0.0, TRACK_LOSS)
    for t in (1.0, 2.0, 3.0):
        defender_step(tr, np.zeros((1, 1, 1), bool), np.array([[[50.0, 50.0]]]), t, TRACK_LOSS)
    np.testing.assert_allclose(tr.pos[0, 0], [3.0, 0.0])  # heading 0, speed 1 km/s


def attacker_step(mem, seen, def_pos, t, mode, share=True, velocity=EXACT):
    B, M, N = seen.shape
    d, a = teams(N, M)
    game = minimal_game(np.zeros((3, 2)))._replace(
        attacker_memory=mode, velocity=velocity, share_knowledge=share, defenders=d, attackers=a
    )
    st = state(def_pos, np.full((B, N), 0.5), np.zeros((B, M, 2)), t)
    _attackers(game, st, seen, np.full((B, N, 3), np.nan), mem)


def test_attacker_memory_modes():
    pos0 = np.array([[[10.0, 0.0]]])
    for mode in (REMEMBERED, LAST_SEEN, VISIBLE_ONLY):
        mem = AttackerKnowledge.empty(1, 1, 1)
        attacker_step(mem, np.ones((1, 1, 1), bool), pos0, 0.0, mode)
        attacker_step(mem, np.zeros((1, 1, 1), bool), pos0 + 7.0, 2.0, mode)
        if mode == VISIBLE_ONLY:
            assert not mem.known[0, 0, 0]
        elif mode == REMEMBERED:
            assert mem.known[0, 0, 0]
            np.testing.assert_allclose(mem.pos[0, 0, 0], [17.0, 7.0])
        else:  # last seen, extrapolated 2 s at 1 km/s along heading 0.5 rad
            np.testing.assert_allclose(
                mem.pos[0, 0, 0], [10 + 2 * math.cos(0.5), 2 * math.sin(0.5)]
            )
        assert mem.pair_first_s[0, 0, 0] == 0.0


def test_sharing_between_attackers():
    for share in (True, False):
        mem = AttackerKnowledge.empty(1, 2, 1)
        attacker_step(
            mem,
            np.array([[[True], [False]]]),
            np.array([[[1.0, 1.0]]]),
            0.0,
            REMEMBERED,
            share=share,
        )
        assert mem.known[0, 0, 0]
        assert mem.known[0, 1, 0] == share
        assert math.isnan(mem.pair_first_s[0, 1, 0])


def test_finite_difference_heading():
    mem = AttackerKnowledge.empty(1, 1, 1)
    attacker_step(
        mem,
        np.ones((1, 1, 1), bool),
        np.array([[[3.0, 4.0]]]),
        0.0,
        REMEMBERED,
        velocity=FINITE_DIFFERENCE,
    )
    # one observation: assumed to fly straight at the attacker at the origin
    assert math.isclose(mem.heading[0, 0, 0], math.atan2(-4, -3))
    attacker_step(
        mem,
        np.ones((1, 1, 1), bool),
        np.array([[[4.0, 5.0]]]),
        1.0,
        REMEMBERED,
        velocity=FINITE_DIFFERENCE,
    )
    assert math.isclose(mem.heading[0, 0, 0], math.pi / 4)
