"""One recorded episode as the replay page reads it: packed arrays, and the overlays computed here.

Everything the page draws that is not a position, a heading or a fan is computed in Python at
export time, by the functions the figures use (``viz.overlays``): each attacker's Voronoi cell
per step while it is tracked (SPEC 2.1, 10.1), the collision cone of every threat while it
evades (SPEC 1.1), and the 2-sigma ellipse of each defender's estimate of each attacker (SPEC
12.2). The page only decodes the arrays and draws them (and finds the links of SPEC 12.3, a
distance test like the fans', from the recorded positions).

Arrays are packed as little-endian bytes in base64 (``pack``): time-major like the recording,
index [k, i] for step k and agent i. Positions and headings keep the recording's float32, so
what the page shows is what was recorded.
"""

from __future__ import annotations

import base64

import numpy as np

from uavintercept.config.scenario import Scenario
from uavintercept.records.trajectory import Trajectories
from uavintercept.viz.overlays import attacker_cell, sigma_ellipse, vo_cone

# recorded key -> (name in the page, dtype); keys a strategy did not record are left out
RECORDED = {
    "time_s": ("time_s", "<f8"),
    "def_pos": ("def_pos", "<f4"),
    "def_heading": ("def_heading", "<f4"),
    "def_active": ("def_active", "u1"),
    "att_pos": ("att_pos", "<f4"),
    "att_heading": ("att_heading", "<f4"),
    "att_active": ("att_active", "u1"),
    "seen_by_defenders": ("seen_by_defenders", "u1"),  # (T, N, M)
    "seen_by_attackers": ("seen_by_attackers", "u1"),  # (T, M, N)
    "tracked": ("tracked", "u1"),  # (T, M)
    "known": ("known", "u1"),  # (T, M, N)
    "track_known": ("track_known", "u1"),  # (T, N, M) each defender's picture, SPEC 12.4
    "defenders.role": ("role", "i1"),  # (T, N) RoleCode
    "defenders.target": ("target", "<i4"),  # (T, N) attacker index, -1 none
    "defenders.cell_area": ("cell_area", "<f4"),  # (T, M) km^2
    "attackers.case": ("case", "i1"),  # (T, M) VOCase, -1 not evading
    "attackers.threats": ("threats", "u1"),  # (T, M, N)
    "attackers.dplus": ("dplus", "<f4"),  # (T, M) rad
    "attackers.dminus": ("dminus", "<f4"),
    "attackers.desired": ("desired", "<f4"),  # (T, M) theta*, rad
}


def pack(array: np.ndarray, dtype: str) -> dict:
    """An array as the page decodes it: ``{"dtype", "shape", "b64"}`` (little-endian bytes)."""
    a = np.ascontiguousarray(np.asarray(array).astype(dtype, copy=False))
    return {
        "dtype": np.dtype(dtype).str.lstrip("<|"),
        "shape": list(a.shape),
        "b64": base64.b64encode(a.tobytes()).decode("ascii"),
    }


def episode_arrays(traj: Trajectories, scenario: Scenario, episode: int) -> dict[str, dict]:
    """The packed arrays of recorded episode ``episode``, its rows up to its end.

    Besides the recorded keys (``RECORDED``): ``cell_xy`` (P, 2) km and ``cell_start``
    (T * M + 1,) int32, the vertices of attacker j's cell at step k being
    ``cell_xy[cell_start[k * M + j] : cell_start[k * M + j + 1]]`` (empty while it is not
    tracked or has left the game); ``cone_phi`` and ``cone_gamma`` (T, M, N) rad, the
    line-of-sight bearing and the half-angle of defender i's collision cone seen from attacker
    j, meaningful where ``threats`` is set; and the estimates of the pictures (``_pictures``).
    """
    e, n = traj.column(episode), traj.steps(episode)
    data = {key: traj[key][:n, e] for key in RECORDED if key in traj.data}
    out = {name: pack(data[key], dtype) for key, (name, dtype) in RECORDED.items() if key in data}
    xy, start = _cells(traj, scenario, e, n)
    out["cell_xy"], out["cell_start"] = pack(xy, "<f4"), pack(start, "<i4")
    if "attackers.threats" in data:
        att, dfn = data["att_pos"].astype(float), data["def_pos"].astype(float)
        phi, gamma, _ = vo_cone(att[:, :, None, :], dfn[:, None, :, :], scenario.threat_radius_km)
        out["cone_phi"], out["cone_gamma"] = pack(phi, "<f4"), pack(gamma, "<f4")
    out.update(_pictures(traj, e, n))
    return out


def _pictures(traj: Trajectories, e: int, n: int) -> dict[str, dict]:
    """Each defender's estimates of the attackers (SPEC 12.2-12.4), beside ``track_known``.

    ``track_pos`` (T, N, M, 2) km as recorded, left out when every estimate the page would
    draw (held, of an attacker in the game) is the recorded true position (the exact filter
    with perfect links: the page then draws ``att_pos``, the same float32 numbers; the last
    row, a repeat of the last sensed one by ``Recorder.finish``, is not compared);
    ``track_ellipse`` (T, N, M, 3), the 2-sigma ellipse of each estimate (``sigma_ellipse``:
    semi-major and semi-minor axes, km, and the major axis's direction, rad), left out when
    every recorded covariance is zero (the exact filter). Runs recorded before the pictures
    have neither.
    """
    out = {}
    if "track_pos" in traj.data:
        est, truth = traj["track_pos"][: n - 1, e], traj["att_pos"][: n - 1, e]
        drawn = traj["track_known"][: n - 1, e] & traj["att_active"][: n - 1, e][:, None]
        if not np.array_equal(est[drawn], np.broadcast_to(truth[:, None], est.shape)[drawn]):
            out["track_pos"] = pack(traj["track_pos"][:n, e], "<f4")
    if "track_cov" in traj.data:
        cov = traj["track_cov"][:n, e]
        if cov.any():
            major, minor, theta = sigma_ellipse(cov[..., 0], cov[..., 1], cov[..., 2])
            out["track_ellipse"] = pack(np.stack([major, minor, theta], -1), "<f4")
    return out


def _cells(traj: Trajectories, scenario: Scenario, e: int, n: int):
    """Every attacker's Voronoi cell at every step where it is active and tracked (as the
    animation draws it): flat vertices (P, 2) and offsets (n * M + 1,)."""
    active = traj["att_active"][:n, e]
    tracked = traj["tracked"][:n, e] if "tracked" in traj.data else np.ones_like(active)
    M = active.shape[1]
    polygons, sizes = [], np.zeros(n * M, np.int64)
    for k, j in zip(*np.nonzero(active & tracked), strict=True):
        cell = attacker_cell(traj, scenario, e, int(k), int(j))
        if len(cell) >= 3:
            polygons.append(cell)
            sizes[k * M + j] = len(cell)
    xy = np.concatenate(polygons) if polygons else np.zeros((0, 2))
    return xy, np.concatenate([[0], np.cumsum(sizes)])
