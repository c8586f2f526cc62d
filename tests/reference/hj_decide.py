"""The hj strategies' decisions in NumPy over the batch: the oracle their kernels are tested
against (``tests/test_hj_kernels.py``), built on ``ValueTable.interpolate`` (itself tested against
SciPy's ``RegularGridInterpolator``).

These are the rules of ``uavintercept.hj.strategies`` and ``hj.evasion`` (see their
docstrings), written with whole arrays: every defender-attacker pair interpolated at once,
the lowest value chosen with ``argmin``, the bang-bang turn from the switching function.
"""

from __future__ import annotations

import numpy as np

from uavintercept.hj.kernels import FAR, MODE_CHASE, MODE_IDLE, MODE_INSIDE, MODE_OUTSIDE


def relative_state(own_pos, own_heading, other_pos, other_heading):
    """(x, y, psi) of ``other`` in ``own``'s frame; arrays broadcast together (pos (..., 2))."""
    dx = other_pos[..., 0] - own_pos[..., 0]
    dy = other_pos[..., 1] - own_pos[..., 1]
    c, s = np.cos(own_heading), np.sin(own_heading)
    return c * dx + s * dy, -s * dx + c * dy, other_heading - own_heading


def switching(fields: np.ndarray, x: np.ndarray, y: np.ndarray):
    """Both sides' switching functions: u_d = -omega_d sign(s_d), u_a = +omega_a sign(s_a).

    Returns s_d, s_a and inside (V <= 0: the gradient of R was used, else that of V).
    """
    inside = fields[..., 0] <= 0.0
    g = np.where(inside[..., None], fields[..., 5:8], fields[..., 1:4])
    return g[..., 0] * y - g[..., 1] * x - g[..., 2], g[..., 2], inside


def pursuit_numpy(table, pos, heading, play, target_pos, target_heading, tracked, turn_step):
    """Defenders' optimal pursuit (B, N) of their tracked attacker of lowest value.

    Args:
        table: the ValueTable.
        pos (B, N, 2) km, heading (B, N) rad, play (B, N) bool: the defenders (those not
            playing keep their heading).
        target_pos (B, M, 2), target_heading (B, M), tracked (B, M): the tracks.
        turn_step: (N,) rad.

    Returns:
        heading (B, N) rad, mode (B, N) int8, target (B, N) int64 (-1), value (B, N) km (nan).
    """
    x, y, psi = relative_state(
        pos[:, :, None, :], heading[:, :, None], target_pos[:, None], target_heading[:, None]
    )
    fields, in_box = table.interpolate(x, y, psi)
    score = np.where(in_box, fields[..., 0], FAR + np.hypot(x, y))
    score = np.where(tracked[:, None, :], score, np.inf)
    j = np.argmin(score, axis=2)[..., None]
    pick = lambda a: np.take_along_axis(a, j, axis=2)[..., 0]  # noqa: E731
    f = np.take_along_axis(fields, j[..., None], axis=2)[:, :, 0]
    xs, ys, box = pick(x), pick(y), pick(in_box)
    s_d, _, inside = switching(f, xs, ys)
    optimal = heading - np.sign(s_d) * np.minimum(turn_step, np.pi)
    out = np.where(box, optimal, heading + np.arctan2(ys, xs))
    mode = np.where(box, np.where(inside, MODE_INSIDE, MODE_OUTSIDE), MODE_CHASE)
    return (
        np.where(play, out, heading),
        np.where(play, mode, MODE_IDLE).astype(np.int8),
        np.where(play, j[..., 0], -1),
        np.where(play & box, f[..., 0], np.nan),
    )


def evasion_numpy(
    table, pos, heading, active, threat_pos, threat_heading, known, center, margin, turn_step
):
    """Attackers' filtered evasion (B, M): at O, or the optimal evasion of the known defender
    of lowest value when it is below ``margin`` km.

    Returns:
        heading (B, M) rad, mode (B, M) int8, threat (B, M) int64 (-1), value (B, M) km: the
        lowest V of a known defender in the box (nan: none).
    """
    x, y, psi = relative_state(threat_pos, threat_heading, pos[:, :, None], heading[:, :, None])
    fields, in_box = table.interpolate(x, y, psi)
    score = np.where(in_box & known, fields[..., 0], np.inf)
    i = np.argmin(score, axis=2)[..., None]
    vmin = np.take_along_axis(score, i, axis=2)[..., 0]
    f = np.take_along_axis(fields, i[..., None], axis=2)[:, :, 0]
    pick = lambda a: np.take_along_axis(a, i, axis=2)[..., 0]  # noqa: E731
    _, s_a, inside = switching(f, pick(x), pick(y))
    evade = (vmin < margin) & active
    to_o = center - pos
    out = np.where(
        evade,
        heading + np.sign(s_a) * np.minimum(turn_step, np.pi),
        np.arctan2(to_o[..., 1], to_o[..., 0]),
    )
    mode = np.where(evade, np.where(inside, MODE_INSIDE, MODE_OUTSIDE), MODE_IDLE)
    return (
        out,
        mode.astype(np.int8),
        np.where(evade, i[..., 0], -1),
        np.where(np.isfinite(vmin), vmin, np.nan),
    )
