"""Observations: egocentric and partial, one row per agent of the observing team (SPEC §5).

The environments (``envs``) and learned policies (``strategies.learned``) compute them here,
once: a policy played by ``simulate`` sees what it saw in ``InterceptEnv``.

Each agent observes, in its own body frame (x ahead, y to its left; lengths divided by the
region's bounding-box diagonal L):

- itself (:data:`OWN`): whether it is in play, the unit vector and distance to the centre O
  of the protected area, to the nearest point of the region's boundary, the fraction of the
  time limit elapsed, and its heading (cos, sin);
- each teammate (:data:`MATE`, in index order, itself left out): in play, unit vector,
  distance, relative heading (cos, sin);
- each opponent (:data:`OPPONENT`, in index order): whether the team holds it (the
  defenders' shared track, or the attacker's known set K_j), whether the agent's own fan
  sees it now, and where the team holds it, the unit vector, distance, relative heading and
  its clearance from the protected area (|x - O| - R_E) / L; all zero where it is not held.

The information limits are those of the views (``state.views``): an agent never
observes an opponent its team has not detected or no longer tracks, and sees the estimate
its team holds (coasting tracks, remembered or extrapolated defenders), not the truth. The
``"full-debug"`` mode replaces the held opponents by the true ones (every opponent in play,
at its true state): for debugging, never for a fair learner.
"""

from __future__ import annotations

import math

import numpy as np

from uavintercept.compile.jit import njit
from uavintercept.config.params import GameParams
from uavintercept.libm import arctan2
from uavintercept.state import GameState, TeamState

OWN = (
    "active",
    "center_x",
    "center_y",
    "center_distance",
    "boundary_x",
    "boundary_y",
    "boundary_distance",
    "time_fraction",
    "heading_cos",
    "heading_sin",
)
MATE = ("active", "bearing_x", "bearing_y", "distance", "heading_cos", "heading_sin")
OPPONENT = (
    "held",
    "seen",
    "bearing_x",
    "bearing_y",
    "distance",
    "heading_cos",
    "heading_sin",
    "clearance",
)
UNIT_FEATURES = {"center_x", "center_y", "boundary_x", "boundary_y", "bearing_x", "bearing_y"}
UNIT_FEATURES |= {"heading_cos", "heading_sin"}
FLAG_FEATURES = {"active", "held", "seen", "time_fraction"}
CLIP = 4.0  # lengths / L are clipped to [-CLIP, CLIP]: only estimates extrapolated far
# outside the region (whose points are at most L apart) reach it


def feature_names(own_count: int, opponent_count: int) -> list[str]:
    """The names of one agent's features, in order (e.g. ``mate1.distance``)."""
    names = [f"own.{n}" for n in OWN]
    names += [f"mate{k}.{n}" for k in range(own_count - 1) for n in MATE]
    names += [f"opponent{j}.{n}" for j in range(opponent_count) for n in OPPONENT]
    return names


def feature_count(own_count: int, opponent_count: int) -> int:
    """Features per agent."""
    return len(OWN) + (own_count - 1) * len(MATE) + opponent_count * len(OPPONENT)


@njit(cache=True)
def _unit(dx: float, dy: float, c: float, s: float, scale: float):
    """Body-frame unit vector (x ahead, y left) and distance / scale (clipped) of an offset."""
    d = math.sqrt(dx * dx + dy * dy)
    if d <= 1e-12:
        return 0.0, 0.0, 0.0
    return (c * dx + s * dy) / d, (c * dy - s * dx) / d, min(d / scale, CLIP)


@njit(cache=True)
def nearest_boundary(x: float, y: float, region: np.ndarray):
    """The nearest point of the region's boundary (vertices (K, 2), km) to (x, y), km."""
    K = region.shape[0]
    best, bx, by = math.inf, x, y
    for k in range(K):
        ax, ay = region[k, 0], region[k, 1]
        ex, ey = region[(k + 1) % K, 0] - ax, region[(k + 1) % K, 1] - ay
        t = ((x - ax) * ex + (y - ay) * ey) / (ex * ex + ey * ey)
        t = min(max(t, 0.0), 1.0)
        qx, qy = ax + t * ex, ay + t * ey
        d2 = (x - qx) ** 2 + (y - qy) ** 2
        if d2 < best:
            best, bx, by = d2, qx, qy
    return bx, by


@njit(cache=True)
def _observe_batch(
    pos, heading, active, time_s, held, held_pos, held_heading, seen, center, radius,
    region, t_max, scale, out,
):  # fmt: skip
    """The loop of :func:`observe` (``held*`` may have one row for the whole team)."""
    B, P = heading.shape
    Q = held.shape[2]
    n_own, n_mate = len(OWN), len(MATE)
    S = held.shape[1]
    cos_h, sin_h = np.empty(P), np.empty(P)
    cos_o, sin_o, clear = np.empty((S, Q)), np.empty((S, Q)), np.empty((S, Q))
    for b in range(B):
        for i in range(P):
            cos_h[i], sin_h[i] = math.cos(heading[b, i]), math.sin(heading[b, i])
        for src in range(S):  # what the team holds: once per holder, not per agent
            for j in range(Q):
                if held[b, src, j]:
                    cos_o[src, j] = math.cos(held_heading[b, src, j])
                    sin_o[src, j] = math.sin(held_heading[b, src, j])
                    ox, oy = held_pos[b, src, j, 0] - center[0], held_pos[b, src, j, 1] - center[1]
                    r = (math.sqrt(ox * ox + oy * oy) - radius) / scale
                    clear[src, j] = min(max(r, -CLIP), CLIP)
        for i in range(P):
            row = out[b, i]
            row[:] = 0.0
            if not active[b, i]:
                continue
            x, y = pos[b, i, 0], pos[b, i, 1]
            c, s = cos_h[i], sin_h[i]
            row[0] = 1.0
            row[1], row[2], row[3] = _unit(center[0] - x, center[1] - y, c, s, scale)
            qx, qy = nearest_boundary(x, y, region)
            row[4], row[5], row[6] = _unit(qx - x, qy - y, c, s, scale)
            row[7] = min(max(time_s[b] / t_max, 0.0), 1.0)
            row[8], row[9] = c, s
            col = n_own
            for k in range(P):
                if k == i:
                    continue
                if active[b, k]:
                    row[col] = 1.0
                    row[col + 1], row[col + 2], row[col + 3] = _unit(
                        pos[b, k, 0] - x, pos[b, k, 1] - y, c, s, scale
                    )
                    row[col + 4] = cos_h[k] * c + sin_h[k] * s  # cos(h_k - h)
                    row[col + 5] = sin_h[k] * c - cos_h[k] * s  # sin(h_k - h)
                col += n_mate
            src = i if S > 1 else 0
            for j in range(Q):
                if held[b, src, j]:
                    ox, oy = held_pos[b, src, j, 0], held_pos[b, src, j, 1]
                    row[col] = 1.0
                    row[col + 1] = 1.0 if seen[b, i, j] else 0.0
                    row[col + 2], row[col + 3], row[col + 4] = _unit(ox - x, oy - y, c, s, scale)
                    row[col + 5] = cos_o[src, j] * c + sin_o[src, j] * s  # cos(h_j - h)
                    row[col + 6] = sin_o[src, j] * c - cos_o[src, j] * s  # sin(h_j - h)
                    row[col + 7] = clear[src, j]
                col += len(OPPONENT)


def observe(
    game: GameParams,
    own: TeamState,
    time_s: np.ndarray,
    held: np.ndarray,
    held_pos: np.ndarray,
    held_heading: np.ndarray,
    seen: np.ndarray,
    scale_km: float,
) -> np.ndarray:
    """Every agent's observation of one team, (B, P, F) float32.

    Args:
        game: the compiled scenario.
        own: the observing team (pos (B, P, 2) km, heading (B, P) rad, active (B, P)).
        time_s: (B,) time, s.
        held: (B, P, Q) or (B, 1, Q) bool, agent i's team holds opponent j (track or known
            set); one row: the same for the whole team.
        held_pos, held_heading: (B, P or 1, Q, 2) km, (B, P or 1, Q) rad: the estimates.
        seen: (B, P, Q) bool, agent i's own fan sees opponent j now.
        scale_km: the length scale L, km.
    """
    B, P = own.heading.shape
    out = np.empty((B, P, feature_count(P, held.shape[2])), np.float32)
    _observe_batch(
        own.pos, own.heading, own.active, time_s, held, held_pos, held_heading, seen,
        game.center, game.radius, game.region, game.t_max, scale_km, out,
    )  # fmt: skip
    return out


def length_scale_km(region: np.ndarray) -> float:
    """The observation's length scale L: the diagonal of the region's bounding box, km
    (``region`` (K, 2) vertices, km)."""
    lo, hi = region.min(axis=0), region.max(axis=0)
    return float(np.hypot(*(hi - lo)))


def view_observation(game: GameParams, team: str, view, scale_km: float) -> np.ndarray:
    """(B, P, F) observations of ``team`` from its view (what the team knows): each
    defender's own picture (SPEC 12.4; the network's tracks where every picture is the
    network's), or each attacker's known set."""
    if team == "defenders":
        shared = view.pictures_shared[:, None, None]
        vel = view.own_target_vel
        held, held_pos, held_heading = (
            np.where(shared, view.tracked[:, None, :], view.own_tracked),
            np.where(shared[..., None], view.target_pos[:, None, :, :], view.own_target_pos),
            np.where(shared, view.target_heading[:, None, :], arctan2(vel[..., 1], vel[..., 0])),
        )
    elif team == "attackers":
        held, held_pos, held_heading = view.known, view.threat_pos, view.threat_heading
    else:
        raise ValueError(f"team must be 'defenders' or 'attackers' (got {team!r})")
    return observe(game, view.own, view.time_s, held, held_pos, held_heading, view.seen, scale_km)


def team_observation(
    game: GameParams,
    team: str,
    views: tuple,
    state: GameState,
    mode: str,
    scale_km: float,
) -> np.ndarray:
    """(B, P, F) observations of ``team`` from the views (``"partial"``) or, in
    ``"full-debug"`` mode, from the true state of the opponents."""
    d_view, a_view = views
    view = d_view if team == "defenders" else a_view
    if mode == "partial":
        return view_observation(game, team, view, scale_km)
    if mode != "full-debug":
        raise ValueError(f"observation mode must be 'partial' or 'full-debug' (got {mode!r})")
    other = state.attackers if team == "defenders" else state.defenders
    held, held_pos, held_heading = (
        other.active[:, None, :],
        other.pos[:, None, :, :],
        other.heading[:, None, :],
    )
    return observe(game, view.own, view.time_s, held, held_pos, held_heading, view.seen, scale_km)
