"""Turn-limited motion: the turn limit is never exceeded, agents never leave the region."""

from __future__ import annotations

import math

import numpy as np
from hypothesis import given, settings
from hypothesis import strategies as st

from uavintercept.config.options import Boundary
from uavintercept.rules.motion import turn_toward
from uavintercept.rules.primitives import point_in_convex, wrap_angle

from reference.batches import move_batch
from reference.voronoi_oracle import random_convex_region

BOUNDARY_CLAMP, BOUNDARY_FORBID = int(Boundary.CLAMP), int(Boundary.FORBID)


@settings(max_examples=60, deadline=None)
@given(
    seed=st.integers(0, 2**32 - 1),
    turn_deg=st.floats(0.5, 90),
    boundary=st.sampled_from([BOUNDARY_CLAMP, BOUNDARY_FORBID]),
)
def test_turn_limit_and_region(seed, turn_deg, boundary):
    rng = np.random.default_rng(seed)
    region = random_convex_region(rng)
    B, N = 8, 5
    # start inside: random convex combinations of the vertices
    w = rng.dirichlet(np.ones(len(region)), (B, N))
    pos = w @ region
    heading = rng.uniform(-np.pi, np.pi, (B, N))
    speed = rng.uniform(0.5, 8.0, N)
    step = np.full(N, math.radians(turn_deg))
    for _ in range(40):
        desired = rng.uniform(-np.pi, np.pi, (B, N))
        new_pos, new_heading = move_batch(
            pos,
            heading,
            np.ones((B, N), bool),
            desired,
            speed,
            step,
            1.0,
            region,
            boundary,
            np.zeros(B, bool),
        )
        turned = np.abs(
            [
                [wrap_angle(a - b) for a, b in zip(r1, r0, strict=True)]
                for r1, r0 in zip(new_heading, heading, strict=True)
            ]
        )
        assert (turned <= step[None, :] + 1e-12).all()
        for b in range(B):
            for i in range(N):
                assert point_in_convex(new_pos[b, i, 0], new_pos[b, i, 1], region, 1e-9)
        moved = np.linalg.norm(new_pos - pos, axis=-1)
        assert (moved <= speed[None, :] + 1e-9).all()
        pos, heading = new_pos, new_heading


def test_turn_toward_saturates_and_reaches():
    assert turn_toward(0.0, 0.05, 0.1) == 0.05
    assert math.isclose(turn_toward(0.0, 1.0, 0.1), 0.1)
    assert math.isclose(turn_toward(0.0, -1.0, 0.1), -0.1)
    # an error of exactly pi turns counter-clockwise, both ways round
    assert turn_toward(0.0, math.pi, 0.1) > 0
    assert turn_toward(0.0, -math.pi, 0.1) > 0
    assert turn_toward(1.0, 2.0, math.inf) == 2.0


def test_inactive_and_skipped_do_not_move():
    region = np.array([[0, 0], [10, 0], [10, 10], [0, 10.0]])
    pos = np.full((2, 2, 2), 5.0)
    heading = np.zeros((2, 2))
    active = np.array([[True, False], [True, True]])
    skip = np.array([False, True])
    new_pos, _ = move_batch(
        pos, heading, active, heading, np.ones(2), np.ones(2), 1.0, region, BOUNDARY_CLAMP, skip
    )
    assert new_pos[0, 0, 0] == 6.0
    assert (new_pos[0, 1] == 5.0).all() and (new_pos[1] == 5.0).all()


def _wrap_by_modulo(a: float) -> float:
    """SPEC §0 wrap written with Python's float modulo (the definition)."""
    if -math.pi < a <= math.pi:
        return a
    x = (a + math.pi) % (2.0 * math.pi)
    return math.pi if x == 0.0 else x - math.pi


def test_wrap_angle_is_the_modulo_definition_bit_for_bit():
    """The kernel subtracts or adds 2 pi where that is exactly the modulo: check edges too."""
    rng = np.random.default_rng(7)
    two_pi = 2.0 * math.pi
    edges = np.array([math.pi, 3 * math.pi, two_pi - math.pi, 2 * two_pi - math.pi, -two_pi])
    edges = np.concatenate([edges, -edges])
    near = np.concatenate([np.nextafter(edges, np.inf), np.nextafter(edges, -np.inf), edges])
    values = np.concatenate([rng.uniform(-30.0, 30.0, 20_000), near, [0.0, -0.0, 1e300, -1e300]])
    for a in values:
        assert wrap_angle(a) == _wrap_by_modulo(a), a
    assert math.isnan(wrap_angle(math.nan)) and math.isnan(wrap_angle(math.inf))


def test_farther_than_is_the_hypot_comparison():
    from uavintercept.rules.primitives import farther_than

    rng = np.random.default_rng(3)
    for limit in (1e-9, 0.5, 2.0, 17.3, 0.0, 1e-200):
        d = rng.normal(size=(4000, 2)) * limit * rng.uniform(0.0, 5.0, size=(4000, 1))
        on = np.array([[limit, 0.0], [0.0, -limit], [limit * 0.6, limit * 0.8]])
        for dx, dy in np.concatenate([d, on, np.nextafter(on, np.inf), np.nextafter(on, 0)]):
            assert farther_than(dx, dy, limit) == (math.hypot(dx, dy) > limit)
    assert farther_than(math.inf, 0.0, 1.0) and not farther_than(math.nan, 0.0, 1.0)


def test_cos_sin_memo_returns_the_libm_values_whatever_it_holds():
    from uavintercept.rules.primitives import cos_sin

    a = 0.7
    for memo in ([np.nan] * 3, [a, math.cos(a), math.sin(a)], [np.nextafter(a, 1.0), 5.0, 5.0]):
        assert cos_sin(a, np.array(memo)) == (math.cos(a), math.sin(a))
    assert cos_sin(a, np.array([a, 2.0, 3.0])) == (2.0, 3.0)  # (it trusts a matching angle)
