"""Track keeping (SPEC 5(b)): persistent, track_loss, last_seen, visible_only, sharing."""

from __future__ import annotations

import math

import numpy as np

from uavintercept.rules.sensing import tracks as tk
from uavintercept.rules.sensing.views import AttackerKnowledge, TrackState


def defender_step(tracks, seen, att_pos, t, mode, coast=30.0):
    B, N, M = seen.shape
    tk.update_defender_tracks(
        seen,
        att_pos,
        np.zeros((B, M)),
        np.ones((B, M), bool),
        np.ones(M),
        np.zeros((B, N, 2)),
        np.array([t]),
        np.zeros(B, bool),
        mode,
        coast,
        1.0,
        *tracks,
    )


def test_defender_tracks_persistent_and_loss():
    for mode, alive_after in ((tk.MEMORY_PERSISTENT, True), (tk.MEMORY_TRACK_LOSS, False)):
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
    defender_step(tr, np.ones((1, 1, 1), bool), np.array([[[0.0, 0.0]]]), 0.0, tk.MEMORY_TRACK_LOSS)
    for t in (1.0, 2.0, 3.0):
        defender_step(
            tr, np.zeros((1, 1, 1), bool), np.array([[[50.0, 50.0]]]), t, tk.MEMORY_TRACK_LOSS
        )
    np.testing.assert_allclose(tr.pos[0, 0], [3.0, 0.0])  # heading 0, speed 1 km/s


def attacker_step(mem, seen, def_pos, t, mode, share=True, velocity=tk.VELOCITY_EXACT):
    B, M, N = seen.shape
    tk.update_attacker_memory(
        seen,
        def_pos,
        np.full((B, N), 0.5),
        np.ones(N),
        np.zeros((B, M, 2)),
        np.array([t]),
        np.zeros(B, bool),
        mode,
        velocity,
        share,
        *mem,
    )


def test_attacker_memory_modes():
    pos0 = np.array([[[10.0, 0.0]]])
    for mode in (tk.MEMORY_PERSISTENT, tk.MEMORY_LAST_SEEN, tk.MEMORY_VISIBLE_ONLY):
        mem = AttackerKnowledge.empty(1, 1, 1)
        attacker_step(mem, np.ones((1, 1, 1), bool), pos0, 0.0, mode)
        attacker_step(mem, np.zeros((1, 1, 1), bool), pos0 + 7.0, 2.0, mode)
        if mode == tk.MEMORY_VISIBLE_ONLY:
            assert not mem.known[0, 0, 0]
        elif mode == tk.MEMORY_PERSISTENT:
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
            tk.MEMORY_PERSISTENT,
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
        tk.MEMORY_PERSISTENT,
        velocity=tk.VELOCITY_FINITE_DIFFERENCE,
    )
    # one observation: assumed to fly straight at the attacker at the origin
    assert math.isclose(mem.heading[0, 0, 0], math.atan2(-4, -3))
    attacker_step(
        mem,
        np.ones((1, 1, 1), bool),
        np.array([[[4.0, 5.0]]]),
        1.0,
        tk.MEMORY_PERSISTENT,
        velocity=tk.VELOCITY_FINITE_DIFFERENCE,
    )
    assert math.isclose(mem.heading[0, 0, 0], math.pi / 4)
