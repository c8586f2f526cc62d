"""The strategies' per-step decisions, twice: NumPy (the reference) and Numba (what they run).

``pursuit_numpy`` / ``evasion_numpy`` are the rules of ``strategies`` written over the batch
with ``ValueTable.interpolate``; ``pursuit_batch`` / ``evasion_batch`` are the same rules as
loops over the episodes (the interpolation inlined), some ten times faster on the study's
batch. ``tests/test_hj.py`` checks that both give the same headings, modes, choices and values.

Arguments shared by the kernels: ``flat`` (nx*ny*npsi, 8) float32, the table's data;
``shape`` (3,) int64 nodes; ``geo`` (4,) float64 = (box_km, dx_km, dy_km, dpsi_rad).
"""

from __future__ import annotations

import math

import numpy as np
from numba import njit, prange

from uavintercept.hj.table import ValueTable
from uavintercept.jit import PRANGE_ONLY

MODE_IDLE, MODE_CHASE, MODE_OUTSIDE, MODE_INSIDE = 0, 1, 2, 3  # (see ``strategies``)
FAR = 1e12  # score offset of a target outside the box (after every one inside it)


def kernel_args(table: ValueTable) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """(flat, shape, geo) of ``table`` for the kernels."""
    g = table.spec.grid
    flat = table.data.reshape(-1, table.data.shape[-1])
    return flat, np.array(g.shape, np.int64), np.array([g.box_km, *g.spacing], np.float64)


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
    """Defenders' optimal pursuit (B, N): heading, mode, target, value (see ``pursuit_batch``)."""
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
    """Attackers' filtered evasion (B, M): heading, mode, threat, value (see ``evasion_batch``)."""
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


@njit(cache=True, _nrt=False, forceinline=True)
def interp(flat, shape, geo, x, y, psi, out) -> bool:
    """``ValueTable.interpolate`` at one state into ``out`` (8,); returns in_box."""
    nx, ny, npsi = shape[0], shape[1], shape[2]
    box, dx, dy, dpsi = geo[0], geo[1], geo[2], geo[3]
    fx = min(max((x + box) / dx, 0.0), nx - 1.000001)
    fy = min(max((y + box) / dy, 0.0), ny - 1.000001)
    fp = ((psi + math.pi) % (2 * math.pi)) / dpsi
    ix, iy, ip = int(fx), int(fy), int(fp)
    wx, wy, wp = fx - ix, fy - iy, fp - ip
    ip = ip % npsi
    for f in range(out.shape[0]):
        out[f] = 0.0
    for a in range(2):
        wa = wx if a else 1.0 - wx
        for b in range(2):
            wab = wa * (wy if b else 1.0 - wy)
            base = ((ix + a) * ny + iy + b) * npsi
            for c in range(2):
                w = wab * (wp if c else 1.0 - wp)
                row = base + (ip + c) % npsi
                for f in range(out.shape[0]):
                    out[f] += w * flat[row, f]
    return abs(x) <= box and abs(y) <= box


@njit(cache=True, _nrt=False, forceinline=True)
def _sign(v: float) -> float:
    return 1.0 if v > 0.0 else (-1.0 if v < 0.0 else 0.0)


@njit(cache=True, parallel=PRANGE_ONLY)
def pursuit_batch(flat, shape, geo, pos, heading, play, target_pos, target_heading, tracked, turn):
    """Each playing defender's optimal 1v1 pursuit of its lowest-value tracked attacker.

    Args:
        flat, shape, geo: the table (module docstring).
        pos (B, N, 2) km, heading (B, N) rad, play (B, N) bool: the defenders; those not
            playing keep their heading.
        target_pos (B, M, 2), target_heading (B, M), tracked (B, M): the tracks.
        turn: (N,) turn step, rad.

    Returns:
        heading (B, N) rad: theta* (bang-bang in the box, pure pursuit outside it);
        mode (B, N) int8; target (B, N) int64 (-1: none); value (B, N) km (nan: none).
    """
    B, N = heading.shape
    M = tracked.shape[1]
    out = heading.copy()
    mode = np.zeros((B, N), np.int8)
    target = np.full((B, N), -1, np.int64)
    value = np.full((B, N), np.nan)
    for pb in prange(B):
        b = np.int64(pb)
        fields = np.empty(flat.shape[1])
        best = np.empty(flat.shape[1])
        for i in range(N):
            if not play[b, i]:
                continue
            h = heading[b, i]
            c, s = math.cos(h), math.sin(h)
            score, bj, bx, by, bbox = math.inf, -1, 0.0, 0.0, False
            for j in range(M):
                if not tracked[b, j]:
                    continue
                dx = target_pos[b, j, 0] - pos[b, i, 0]
                dy = target_pos[b, j, 1] - pos[b, i, 1]
                x, y = c * dx + s * dy, -s * dx + c * dy
                inb = interp(flat, shape, geo, x, y, target_heading[b, j] - h, fields)
                sc = fields[0] if inb else FAR + math.hypot(x, y)
                if sc < score:
                    score, bj, bx, by, bbox = sc, j, x, y, inb
                    best[:] = fields
            if bj < 0:
                continue
            target[b, i] = bj
            if not bbox:
                out[b, i] = h + math.atan2(by, bx)
                mode[b, i] = MODE_CHASE
                continue
            k = 5 if best[0] <= 0.0 else 1
            s_d = best[k] * by - best[k + 1] * bx - best[k + 2]
            out[b, i] = h - _sign(s_d) * min(turn[i], math.pi)
            mode[b, i] = MODE_INSIDE if k == 5 else MODE_OUTSIDE
            value[b, i] = best[0]
    return out, mode, target, value


@njit(cache=True, parallel=PRANGE_ONLY)
def evasion_batch(
    flat, shape, geo, pos, heading, active, threat_pos, threat_heading, known, center, margin,
    turn,
):  # fmt: skip
    """Each attacker at O, or evading the known defender of lowest value when it is < margin.

    Args:
        flat, shape, geo: the table (module docstring).
        pos (B, M, 2) km, heading (B, M) rad, active (B, M): the attackers.
        threat_pos (B, M, N, 2), threat_heading (B, M, N), known (B, M, N): what they know.
        center: (2,) O, km. margin: the filter's margin, km. turn: (M,) turn step, rad.

    Returns:
        heading (B, M) rad; mode (B, M) int8; threat (B, M) int64 (-1: not evading);
        value (B, M) km: the lowest V of a known defender in the box (nan: none).
    """
    B, M = heading.shape
    N = known.shape[2]
    out = np.empty((B, M))
    mode = np.zeros((B, M), np.int8)
    threat = np.full((B, M), -1, np.int64)
    value = np.full((B, M), np.nan)
    for pb in prange(B):
        b = np.int64(pb)
        fields = np.empty(flat.shape[1])
        best = np.empty(flat.shape[1])
        for j in range(M):
            h = heading[b, j]
            score, bi = math.inf, -1
            for i in range(N):
                if not known[b, j, i]:
                    continue
                th = threat_heading[b, j, i]
                c, s = math.cos(th), math.sin(th)
                dx = pos[b, j, 0] - threat_pos[b, j, i, 0]
                dy = pos[b, j, 1] - threat_pos[b, j, i, 1]
                x, y = c * dx + s * dy, -s * dx + c * dy
                if interp(flat, shape, geo, x, y, h - th, fields) and fields[0] < score:
                    score, bi = fields[0], i
                    best[:] = fields
            if bi >= 0:
                value[b, j] = score
            if bi >= 0 and score < margin and active[b, j]:
                k = 5 if best[0] <= 0.0 else 1
                out[b, j] = h + _sign(best[k + 2]) * min(turn[j], math.pi)
                mode[b, j] = MODE_INSIDE if k == 5 else MODE_OUTSIDE
                threat[b, j] = bi
            else:
                out[b, j] = math.atan2(center[1] - pos[b, j, 1], center[0] - pos[b, j, 0])
    return out, mode, threat, value
