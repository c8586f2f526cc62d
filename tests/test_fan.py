"""Fan detection against a plain double loop (SPEC 5(b))."""

from __future__ import annotations

import math

import numpy as np

from reference.batches import fan_detect_batch


def oracle(obs_pos, obs_heading, rng_km, half, tgt_pos):
    """Obviously correct: distance and absolute bearing difference, one pair at a time."""
    P, Q = len(obs_pos), len(tgt_pos)
    out = np.zeros((P, Q), bool)
    for p in range(P):
        for q in range(Q):
            dx, dy = tgt_pos[q] - obs_pos[p]
            dist = math.hypot(dx, dy)
            diff = (math.atan2(dy, dx) - obs_heading[p]) % (2 * math.pi)
            diff = min(diff, 2 * math.pi - diff)
            out[p, q] = dist <= rng_km[p] and (dist == 0 or diff <= half[p] + 1e-12)
    return out


def test_fan_matches_double_loop():
    rng = np.random.default_rng(1)
    B, P, Q = 200, 6, 5
    obs = rng.uniform(0, 60, (B, P, 2))
    tgt = rng.uniform(0, 60, (B, Q, 2))
    heading = rng.uniform(-np.pi, np.pi, (B, P))
    rng_km = rng.uniform(5, 30, P)
    half = np.radians(rng.uniform(10, 170, P))
    got = fan_detect_batch(
        obs,
        heading,
        np.ones((B, P), bool),
        rng_km,
        half,
        tgt,
        np.ones((B, Q), bool),
        np.zeros(B, bool),
    )
    for b in range(B):
        np.testing.assert_array_equal(got[b], oracle(obs[b], heading[b], rng_km, half, tgt[b]))
    assert got.any() and not got.all()


def test_fan_boundary_counts_and_masks():
    obs = np.array([[[0.0, 0.0]]])
    heading = np.array([[0.0]])
    on_range = np.array(
        [[[20.0, 0.0], [20.0001, 0.0], [10.0, 10.0 * math.tan(math.radians(59.999))]]]
    )
    got = fan_detect_batch(
        obs,
        heading,
        np.ones((1, 1), bool),
        np.array([20.0]),
        np.array([math.radians(60)]),
        on_range,
        np.ones((1, 3), bool),
        np.zeros(1, bool),
    )
    assert got[0, 0].tolist() == [True, False, True]
    masked = fan_detect_batch(
        obs,
        heading,
        np.zeros((1, 1), bool),
        np.array([20.0]),
        np.array([1.0]),
        on_range,
        np.ones((1, 3), bool),
        np.zeros(1, bool),
    )
    assert not masked.any()


def test_the_memo_fan_test_is_the_atan2_test_bit_for_bit():
    """The dot-product shortcut never disagrees with the atan2 test, fan edges included."""
    from uavintercept.rules.sensing.fan import in_fan

    rng = np.random.default_rng(5)
    no_memo = np.full(3, np.nan)  # the plain atan2 test
    checked = 0
    for _ in range(2000):
        ox, oy = rng.uniform(-50, 50, 2)
        heading = rng.uniform(-math.pi, math.pi)
        half = rng.choice(
            [math.radians(60.0), rng.uniform(0.0, math.pi), math.pi, math.pi / 2, 2.0, 3.1]
        )
        memo = np.array([heading, math.cos(heading), math.sin(heading)])
        cos_half = math.cos(half) if half < math.pi else math.nan  # (TeamParams.sensor_cos_half)
        bearings = list(rng.uniform(-math.pi, math.pi, 8)) + [heading + half, heading - half]
        bearings += [np.nextafter(heading + half, s * 10.0) for s in (1, -1)]
        # about where the cosine crosses the shortcut's margin, SURE_COS from cos(half)
        bearings += [heading + sign * (half + k * 1e-9) for sign in (1, -1) for k in (-2, -1, 1, 2)]
        for bearing in bearings:
            r = rng.uniform(0.0, 25.0)
            tx, ty = ox + r * math.cos(bearing), oy + r * math.sin(bearing)
            plain = in_fan(ox, oy, heading, 20.0, half, tx, ty, no_memo, math.nan)
            assert in_fan(ox, oy, heading, 20.0, half, tx, ty, memo, cos_half) == plain
            checked += 1
    assert checked > 20_000
