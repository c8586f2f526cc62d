"""Observations: egocentric and partial, one row per agent of the observing team (SPEC §5).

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

The information limits are those of the views (``rules.sensing.views``): an agent never
observes an opponent its team has not detected or no longer tracks, and sees the estimate
its team holds (coasting tracks, remembered or extrapolated defenders), not the truth. The
``"full-debug"`` mode replaces the held opponents by the true ones (every opponent in play,
at its true state): for debugging, never for a fair learner.
"""

from __future__ import annotations

import numpy as np
from gymnasium import spaces

from uavintercept.config.params import GameParams
from uavintercept.game.state import GameState, TeamState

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
_UNIT = {"center_x", "center_y", "boundary_x", "boundary_y", "bearing_x", "bearing_y"}
_UNIT |= {"heading_cos", "heading_sin"}
_FLAGS = {"active", "held", "seen", "time_fraction"}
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


def observation_space(own_count: int, opponent_count: int, rows: int | None = None):
    """Box of one agent's features (rows None) or of ``rows`` agents' (rows, F), float32."""
    low, high = [], []
    for name in feature_names(own_count, opponent_count):
        leaf = name.split(".")[1]
        if leaf in _FLAGS:
            lo, hi = 0.0, 1.0
        elif leaf in _UNIT:
            lo, hi = -1.0, 1.0
        elif leaf == "clearance":
            lo, hi = -CLIP, CLIP
        else:  # distances
            lo, hi = 0.0, CLIP
        low.append(lo)
        high.append(hi)
    low, high = np.array(low, np.float32), np.array(high, np.float32)
    if rows is not None:
        low, high = np.tile(low, (rows, 1)), np.tile(high, (rows, 1))
    return spaces.Box(low, high, dtype=np.float32)


def _unit(dx: np.ndarray, dy: np.ndarray, c: np.ndarray, s: np.ndarray, scale: float):
    """Body-frame unit vector (x ahead, y left) and distance / scale of world offsets."""
    d = np.sqrt(dx * dx + dy * dy)
    safe = np.where(d > 1e-12, d, 1.0)
    bx = (c * dx + s * dy) / safe
    by = (c * dy - s * dx) / safe
    zero = d <= 1e-12
    return np.where(zero, 0.0, bx), np.where(zero, 0.0, by), np.minimum(d / scale, CLIP)


def nearest_boundary(pos: np.ndarray, region: np.ndarray) -> np.ndarray:
    """(..., 2) the nearest point of the region's boundary to each position (..., 2), km."""
    a = region
    e = np.roll(region, -1, axis=0) - a  # (K, 2) edges
    rel = pos[..., None, :] - a  # (..., K, 2)
    t = np.clip((rel * e).sum(-1) / (e * e).sum(-1), 0.0, 1.0)
    q = a + t[..., None] * e
    d2 = ((pos[..., None, :] - q) ** 2).sum(-1)
    k = np.argmin(d2, axis=-1)
    return np.take_along_axis(q, k[..., None, None], axis=-2)[..., 0, :]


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
        held: (B, P, Q) bool, agent i's team holds opponent j (track or known set).
        held_pos, held_heading: (B, P, Q, 2) km, (B, P, Q) rad: the held estimates.
        seen: (B, P, Q) bool, agent i's own fan sees opponent j now.
        scale_km: the length scale L, km.
    """
    pos, h, active = own.pos, own.heading, own.active
    B, P = h.shape
    Q = held.shape[2]
    c, s = np.cos(h), np.sin(h)
    out = np.zeros((B, P, feature_count(P, Q)))
    out[..., 0] = active
    dx, dy = game.center[0] - pos[..., 0], game.center[1] - pos[..., 1]
    out[..., 1], out[..., 2], out[..., 3] = _unit(dx, dy, c, s, scale_km)
    q = nearest_boundary(pos, game.region)
    out[..., 4], out[..., 5], out[..., 6] = _unit(
        q[..., 0] - pos[..., 0], q[..., 1] - pos[..., 1], c, s, scale_km
    )
    out[..., 7] = np.clip(time_s / game.t_max, 0.0, 1.0)[:, None]
    out[..., 8], out[..., 9] = c, s
    col = len(OWN)
    if P > 1:
        idx = np.array([[k for k in range(P) if k != i] for i in range(P)])  # (P, P-1)
        mate = np.zeros((B, P, P - 1, len(MATE)))
        on = active[:, idx]  # (B, P, P-1)
        mate[..., 0] = on
        rel = pos[:, idx] - pos[:, :, None]
        mate[..., 1], mate[..., 2], mate[..., 3] = _unit(
            rel[..., 0], rel[..., 1], c[..., None], s[..., None], scale_km
        )
        dh = h[:, idx] - h[:, :, None]
        mate[..., 4], mate[..., 5] = np.cos(dh), np.sin(dh)
        mate *= on[..., None]
        out[..., col : col + mate[0, 0].size] = mate.reshape(B, P, -1)
        col += mate[0, 0].size
    opp = np.zeros((B, P, Q, len(OPPONENT)))
    mask = held & active[..., None]
    opp[..., 0] = mask
    opp[..., 1] = seen & mask
    rel = held_pos - pos[:, :, None]
    opp[..., 2], opp[..., 3], opp[..., 4] = _unit(
        rel[..., 0], rel[..., 1], c[..., None], s[..., None], scale_km
    )
    dh = held_heading - h[..., None]
    opp[..., 5], opp[..., 6] = np.cos(dh), np.sin(dh)
    to_o = held_pos - game.center
    clearance = (np.sqrt((to_o * to_o).sum(-1)) - game.radius) / scale_km
    opp[..., 7] = np.clip(clearance, -CLIP, CLIP)
    opp *= mask[..., None]
    out[..., col:] = opp.reshape(B, P, -1)
    out[~active] = 0.0
    return out.astype(np.float32)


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
    own = view.own
    P = own.heading.shape[1]
    if mode == "full-debug":
        other = state.attackers if team == "defenders" else state.defenders
        Q = other.heading.shape[1]
        held = np.broadcast_to(other.active[:, None, :], (own.heading.shape[0], P, Q))
        held_pos = other.pos[:, None, :, :]
        held_heading = other.heading[:, None, :]
    elif team == "defenders":
        held = view.tracked[:, None, :]
        held_pos = view.target_pos[:, None, :, :]
        held_heading = view.target_heading[:, None, :]
    else:
        held, held_pos, held_heading = view.known, view.threat_pos, view.threat_heading
    B, Q = own.heading.shape[0], held.shape[-1]
    held = np.broadcast_to(held, (B, P, Q))
    return observe(game, own, view.time_s, held, held_pos, held_heading, view.seen, scale_km)
