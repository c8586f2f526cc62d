"""The value table inside a strategy kernel: its interpolation and the optimal 1v1 turns.

Per-episode functions in the strategy kernel contract's style (``docs/writing-a-strategy.md``:
compiled with :data:`uavintercept.kernel`, no allocation, row ``b`` only). The table travels in
the strategies' kernel options as a :class:`TableArrays`; the interpolation's work arrays are an
:class:`HJScratch`. ``tests/reference/hj_decide.py`` is the NumPy oracle these are tested against
(``tests/test_hj_kernels.py``), built on ``ValueTable.interpolate``.

The relative state of attacker a against defender d is (x, y, psi): a's position in d's frame
(x along d's heading, y to its left, km) and psi = theta_a - theta_d (rad). With g the gradient
of the time to reach R inside the capture set (V <= 0) and of the value V outside it, the optimal
turns are bang-bang (``hj.dynamics``, docs/optimal-play.md):

    u_d = -omega_d sign(g_x y - g_y x - g_psi),    u_a = +omega_a sign(g_psi),

sent as the desired heading theta* = theta + sign(u) min(turn_step, pi) (the simulator's turn
limit, SPEC §0 step 3, then gives exactly that turn).
"""

from __future__ import annotations

import math
from typing import NamedTuple

import numpy as np

from uavintercept.compile.jit import kernel
from uavintercept.hj.table import ValueTable

MODE_IDLE, MODE_CHASE, MODE_OUTSIDE, MODE_INSIDE = 0, 1, 2, 3  # recorded ``hj_mode`` codes
FAR = 1e12  # score offset of a target outside the box (after every one inside it)
FIELDS = 8  # value, dV/dx, dV/dy, dV/dpsi, R, dR/dx, dR/dy, dR/dpsi (``table.FIELDS``)


class TableArrays(NamedTuple):
    """A :class:`~uavintercept.hj.table.ValueTable` as kernels read it.

    Attributes:
        flat: (nx * ny * npsi, 8) float32, the table's fields, node (ix, iy, ip) at row
            (ix * ny + iy) * npsi + ip.
        shape: (3,) int64 nodes along x, y, psi.
        geo: (4,) float64 (box_km, dx_km, dy_km, dpsi_rad).
    """

    flat: np.ndarray
    shape: np.ndarray
    geo: np.ndarray

    @classmethod
    def of(cls, table: ValueTable) -> TableArrays:
        """The arrays of ``table`` (a view of its data, no copy)."""
        g = table.spec.grid
        flat = np.ascontiguousarray(table.data.reshape(-1, table.data.shape[-1]))
        return cls(flat, np.array(g.shape, np.int64), np.array([g.box_km, *g.spacing], np.float64))


class HJScratch(NamedTuple):
    """The interpolation's work arrays: ``fields`` and ``best`` (8,) float64 each."""

    fields: np.ndarray
    best: np.ndarray

    @classmethod
    def empty(cls) -> HJScratch:
        """Fresh (uninitialised) arrays."""
        return cls(np.empty(FIELDS), np.empty(FIELDS))


@kernel
def interp(t, x, y, psi, out) -> bool:
    """Trilinear interpolation of every field of the table ``t`` (TableArrays) at (x km, y km,
    psi rad) into ``out`` (8,) float64, as ``ValueTable.interpolate``; returns whether (x, y)
    lies in the box (outside it the fields are those of the nearest edge)."""
    nx, ny, npsi = t.shape[0], t.shape[1], t.shape[2]
    box, dx, dy, dpsi = t.geo[0], t.geo[1], t.geo[2], t.geo[3]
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
        for c in range(2):
            wac = wa * (wy if c else 1.0 - wy)
            base = ((ix + a) * ny + iy + c) * npsi
            for e in range(2):
                w = wac * (wp if e else 1.0 - wp)
                row = base + (ip + e) % npsi
                for f in range(out.shape[0]):
                    out[f] += w * t.flat[row, f]
    return abs(x) <= box and abs(y) <= box


@kernel
def _sign(v: float) -> float:
    return 1.0 if v > 0.0 else (-1.0 if v < 0.0 else 0.0)


@kernel
def pursue_episode(
    b, t, own, tracked, target_pos, target_heading, turn_step, scratch, out, mode, target, value,
    grouped, assigned,
) -> float:  # fmt: skip
    """Episode ``b``'s active defenders: each plays the optimal 1v1 pursuit of its tracked
    attacker of lowest value V (attackers outside the box after those inside, nearest first,
    chased by pure pursuit); with ``grouped``, of the attacker it is ``assigned`` (SPEC 11.3).

    Args:
        b: the episode's row.
        t: the TableArrays.
        own: the defenders' TeamState (pos (B, N, 2) km, heading (B, N) rad, active (B, N)).
        tracked (B, M) bool, target_pos (B, M, 2) km, target_heading (B, M) rad: the tracks.
        turn_step: (N,) the defenders' turn per step, rad.
        scratch: HJScratch.
        out: (B, N) desired headings, rad, out (the current heading where nothing is pursued).
        mode: (B, N) int8 ``MODE_*`` out; target: (B, N) int64 attacker pursued (-1: none);
            value: (B, N) its V, km (nan: none, or outside the box).
        grouped: each defender pursues only ``assigned`` (B, N) int64 (-1: none).

    Returns:
        The lowest V of any defender against its target, km (inf: none in the box).
    """
    fields, best = scratch.fields, scratch.best
    lowest = math.inf
    for i in range(own.heading.shape[1]):
        mode[b, i] = MODE_IDLE
        target[b, i] = -1
        value[b, i] = np.nan
        h = own.heading[b, i]
        out[b, i] = h
        if not own.active[b, i]:
            continue
        cos_h, sin_h = math.cos(h), math.sin(h)
        score, bj, bx, by, bbox = math.inf, -1, 0.0, 0.0, False
        for j in range(tracked.shape[1]):
            if not tracked[b, j] or (grouped and assigned[b, i] != j):
                continue
            dx = target_pos[b, j, 0] - own.pos[b, i, 0]
            dy = target_pos[b, j, 1] - own.pos[b, i, 1]
            x, y = cos_h * dx + sin_h * dy, -sin_h * dx + cos_h * dy
            inb = interp(t, x, y, target_heading[b, j] - h, fields)
            sc = fields[0] if inb else FAR + math.hypot(x, y)
            if sc < score:
                score, bj, bx, by, bbox = sc, j, x, y, inb
                for f in range(FIELDS):
                    best[f] = fields[f]
        if bj < 0:
            continue
        target[b, i] = bj
        if not bbox:
            out[b, i] = h + math.atan2(by, bx)
            mode[b, i] = MODE_CHASE
            continue
        k = 5 if best[0] <= 0.0 else 1  # inside: the time to reach's gradient; else V's
        s_d = best[k] * by - best[k + 1] * bx - best[k + 2]
        out[b, i] = h - _sign(s_d) * min(turn_step[i], math.pi)
        mode[b, i] = MODE_INSIDE if k == 5 else MODE_OUTSIDE
        value[b, i] = best[0]
        lowest = min(lowest, best[0])
    return lowest


@kernel
def evade_episode(
    b, t, own, known, threat_pos, threat_heading, center, margin_km, turn_step, scratch, out,
    mode, threat, value,
) -> bool:  # fmt: skip
    """Episode ``b``'s attackers: each flies at O, or plays the optimal evasion of the known
    defender of lowest V when that V is below ``margin_km`` (a least-restrictive filter).

    Args:
        b: the episode's row.
        t: the TableArrays.
        own: the attackers' TeamState.
        known (B, M, N) bool, threat_pos (B, M, N, 2) km, threat_heading (B, M, N) rad: what
            each attacker knows of the defenders.
        center: (2,) O, km. margin_km: the filter's margin, km.
        turn_step: (M,) the attackers' turn per step, rad.
        scratch: HJScratch.
        out: (B, M) desired headings, rad, out.
        mode: (B, M) int8 ``MODE_*`` out; threat: (B, M) int64 the defender evaded (-1:
            none); value: (B, M) the lowest V of a known defender in the box, km (nan: none).

    Returns:
        Whether some attacker evades.
    """
    fields, best = scratch.fields, scratch.best
    evading = False
    for j in range(own.heading.shape[1]):
        h = own.heading[b, j]
        score, bi = math.inf, -1
        for i in range(known.shape[2]):
            if not known[b, j, i]:
                continue
            th = threat_heading[b, j, i]
            cos_t, sin_t = math.cos(th), math.sin(th)
            dx = own.pos[b, j, 0] - threat_pos[b, j, i, 0]
            dy = own.pos[b, j, 1] - threat_pos[b, j, i, 1]
            x, y = cos_t * dx + sin_t * dy, -sin_t * dx + cos_t * dy
            if interp(t, x, y, h - th, fields) and fields[0] < score:
                score, bi = fields[0], i
                for f in range(FIELDS):
                    best[f] = fields[f]
        value[b, j] = score if bi >= 0 else np.nan
        mode[b, j] = MODE_IDLE
        threat[b, j] = -1
        if bi >= 0 and score < margin_km and own.active[b, j]:
            k = 5 if best[0] <= 0.0 else 1
            out[b, j] = h + _sign(best[k + 2]) * min(turn_step[j], math.pi)
            mode[b, j] = MODE_INSIDE if k == 5 else MODE_OUTSIDE
            threat[b, j] = bi
            evading = True
        else:
            out[b, j] = math.atan2(center[1] - own.pos[b, j, 1], center[0] - own.pos[b, j, 0])
    return evading
