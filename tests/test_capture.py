"""Segment capture: never misses a crossing a 1,000-substep check finds; times agree."""

from __future__ import annotations

import numpy as np
from hypothesis import example, given, settings
from hypothesis import strategies as st

from uavintercept.rules.capture.segment import first_contact

from reference.step_events import step_events_batch

SUB = 1000


def substep_first(r0, dr, radius):
    s = np.linspace(0.0, 1.0, SUB + 1)
    p = r0[None, :] + s[:, None] * dr[None, :]
    # squares, as the rule compares them: a norm that rounds to the radius is not a contact
    # when the squared distance exceeds the squared radius (x = 4, y = 6e-8, r = 4)
    hit = np.flatnonzero((p * p).sum(axis=1) <= radius * radius)
    return s[hit[0]] if len(hit) else np.inf


coord = st.floats(-10, 10, allow_nan=False)


def closest_squared(r0, dr) -> float:
    """The smallest squared distance over the substeps, km^2."""
    p = r0[None, :] + np.linspace(0.0, 1.0, SUB + 1)[:, None] * dr[None, :]
    return float((p * p).sum(axis=1).min())


@example(x=4.0, y=5.960464477539063e-08, dx=0.0, dy=0.0, r=4.0)
@example(x=0.1, y=0.1, dx=0.0, dy=-25.0, r=0.1)  # tangent: closest exactly at r
@settings(max_examples=400, deadline=None)
@given(x=coord, y=coord, dx=st.floats(-25, 25), dy=st.floats(-25, 25), r=st.floats(0.1, 5))
def test_segment_never_misses_substep_crossing(x, y, dx, dy, r):
    r0, dr = np.array([x, y]), np.array([dx, dy])
    exact = first_contact(x, y, dx, dy, r)
    sampled = substep_first(r0, dr, r)
    # a segment that only grazes the circle (closest within rounding of r) is a contact or
    # not by the last bit of each side's arithmetic: the rule's discriminant may round below
    # zero where a substep's squared distance rounds to r^2 exactly
    graze = closest_squared(r0, dr) >= r * r * (1.0 - 1e-12)
    if np.isfinite(sampled) and not graze:
        assert np.isfinite(exact)
        assert exact <= sampled + 1e-6  # rounding at a start exactly on the circle
        assert sampled - exact <= 1.0 / SUB + 1e-12
    if np.isfinite(exact):
        at = np.linalg.norm(r0 + exact * dr)
        assert at <= r + 1e-9
        assert exact == 0.0 or abs(at - r) < 1e-7


def test_head_on_pass_through_is_caught():
    # two agents 0.3 km/s each, 10 km apart, pass through each other inside one 60 s step
    assert np.isclose(first_contact(10.0, 0.0, -36.0, 0.0, 1.0), 0.25)


def test_batch_events_pick_first_and_breach():
    att0 = np.array([[[30.0, 0.0]]])
    att1 = np.array([[[20.0, 0.0]]])
    d0 = np.array([[[22.0, 0.5], [24.0, -0.6]]])
    d1 = d0.copy()
    cap, who, breach = step_events_batch(
        att0,
        att1,
        np.ones((1, 1), bool),
        d0,
        d1,
        np.ones((1, 2), bool),
        1.0,
        np.zeros(2),
        21.0,
        np.zeros(1, bool),
    )
    # defender 1 reaches 1 km at x = 24.8 (s = 0.52), before defender 0 at x = 22.87
    assert who[0, 0] == 1
    assert np.isclose(cap[0, 0], 0.52)
    assert np.isclose(breach[0, 0], 0.9)
