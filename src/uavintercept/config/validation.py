"""Cross-field checks of a scenario: what the algorithms cannot handle is rejected here.

Each check raises ``ValueError`` whose text starts with the dotted field name, states the
value and says what is allowed.
"""

from __future__ import annotations

import math
import warnings
from typing import TYPE_CHECKING

import numpy as np

from uavintercept.config.options import AttackerMemory, SearchRegion, TrackFilter

if TYPE_CHECKING:
    from uavintercept.config.scenario import Scenario

INSIDE_TOL_KM = 1e-9


def edge_distances(vertices: np.ndarray, points: np.ndarray) -> np.ndarray:
    """Signed distances (km) of points (P, 2) to each edge line of a CCW polygon (K, 2).

    Returns:
        (P, K) array, positive inside.
    """
    a = vertices
    b = np.roll(vertices, -1, axis=0)
    e = b - a
    length = np.hypot(e[:, 0], e[:, 1])
    rel = points[:, None, :] - a[None, :, :]
    return (e[None, :, 0] * rel[..., 1] - e[None, :, 1] * rel[..., 0]) / length[None, :]


def attacker_start_arc(scenario: Scenario, samples: int = 721) -> np.ndarray:
    """Points of the attackers' start arc O + R0 e(beta), beta in the approach range (P, 2)."""
    lo, hi = np.radians(scenario.attackers.approach_bearing_deg)
    beta = np.linspace(lo, hi, samples)
    center = np.asarray(scenario.protected_area.center_km)
    r0 = scenario.attackers.start_radius_km
    return center + r0 * np.stack([np.cos(beta), np.sin(beta)], axis=1)


def check_geometry(s: Scenario) -> None:
    """Raise ValueError unless the region, protected area, starts and radii fit together."""
    region = s.region.as_array()
    center = np.asarray(s.protected_area.center_km, dtype=float)
    radius = s.protected_area.radius_km
    margin = edge_distances(region, center[None, :]).min()
    if margin < radius - INSIDE_TOL_KM:
        raise ValueError(
            f"protected_area: the disk at {list(s.protected_area.center_km)} with radius_km = "
            f"{radius} is not inside the region (its centre is {margin:.3f} km from the nearest "
            f"edge; it must be at least the radius)"
        )
    if s.threat_radius_km <= s.capture_radius_km:
        if not s.allow_capture_radius_above_threat:
            raise ValueError(
                f"threat_radius_km = {s.threat_radius_km} must be larger than capture_radius_km "
                f"= {s.capture_radius_km} (SPEC 6(b)): the evasion margin would be meaningless; "
                "set allow_capture_radius_above_threat = true to run it anyway"
            )
        warnings.warn(  # the opt-in: run it, but say what it means
            f"capture_radius_km = {s.capture_radius_km} >= threat_radius_km = "
            f"{s.threat_radius_km} (allow_capture_radius_above_threat): the velocity-obstacle "
            "escape keeps a miss distance the capture radius still reaches (SPEC 6(b))",
            UserWarning,
            stacklevel=3,
        )
    for team in ("defenders", "attackers"):
        cfg = getattr(s, team)
        if cfg.start_km is not None:
            _check_inside(region, np.asarray(cfg.start_km, dtype=float), f"{team}.start_km")
    lo, hi = s.attackers.approach_bearing_deg
    if s.defenders.start_km is None and not 0 < hi - lo < 180:
        raise ValueError(
            f"attackers.approach_bearing_deg = {[lo, hi]}: the defenders' start layout on the "
            "chord of the approach sector (SPEC 4.2, used when defenders.start_km is not given) "
            "needs 0 < high - low < 180 deg; give defenders.start_km or a narrower range"
        )
    if s.attackers.start_km is None:
        arc = attacker_start_arc(s)
        bad = edge_distances(region, arc).min(axis=1) < -INSIDE_TOL_KM
        if bad.any():
            raise ValueError(
                f"attackers.start_radius_km = {s.attackers.start_radius_km} with "
                f"approach_bearing_deg = {list(s.attackers.approach_bearing_deg)} puts starts "
                f"outside the region (e.g. at {np.round(arc[bad][0], 3).tolist()} km)"
            )
    if s.search.polygon_km is not None and s.search.region != SearchRegion.POLYGON:
        raise ValueError('search.polygon_km is given but search.region is not "polygon"')
    if s.search.region == SearchRegion.POLYGON and s.search.polygon_km is None:
        raise ValueError('search.region = "polygon" needs search.polygon_km')
    warn_on_kinematics(s)
    shares = s.search.area_shares
    if shares is not None and len(shares) != s.defenders.count:
        raise ValueError(
            f"search.area_shares lists {len(shares)} values but defenders.count = "
            f"{s.defenders.count}"
        )


def search_swaths(s: Scenario) -> np.ndarray:
    """(N,) swath W per defender, km: ``search.swath_km``, or 2 R_s sin(min(psi_s, 90 deg))
    (SPEC 4.4, 10.3)."""
    d = s.defenders
    if s.search.swath_km is not None:
        return np.full(d.count, s.search.swath_km)
    half = math.radians(min(d.sensor.half_angle_deg, 90.0))
    return np.full(d.count, 2.0 * d.sensor.range_km * math.sin(half))


def warn_on_kinematics(s: Scenario) -> None:
    """SPEC 10.2 warnings: slower defenders void the Voronoi guarantee; a turn radius of at
    least half the swath makes the lawnmower search miss strips."""
    v_d = s.defenders.per_agent("speed_km_s")
    v_a = s.attackers.per_agent("speed_km_s")
    if v_d.min() < v_a.max():
        warnings.warn(
            f"defenders.speed_km_s: a defender ({v_d.min():g} km/s) is slower than an attacker "
            f"({v_a.max():g} km/s); the Voronoi laws no longer guarantee dA/dt <= 0 or capture "
            "(SPEC 10.2)",
            UserWarning,
            stacklevel=3,
        )
    rate = s.defenders.per_agent("max_turn_rate_deg_s")
    turn_radius = np.where(np.isfinite(rate) & (rate > 0), v_d / rate, 0.0)
    swath = float(search_swaths(s).min())
    if turn_radius.max() >= swath / 2:
        warnings.warn(
            f"defenders: a turn radius of {turn_radius.max():.2f} km is at least half the search "
            f"swath ({swath:.2f} km); the sweep cannot turn between tracks (SPEC 4.4, 10.2)",
            UserWarning,
            stacklevel=3,
        )


def _check_inside(region: np.ndarray, points: np.ndarray, field: str) -> None:
    dist = edge_distances(region, points).min(axis=1)
    for k, d in enumerate(dist):
        if d < -INSIDE_TOL_KM:
            raise ValueError(
                f"{field}[{k}] = {points[k].tolist()} is outside the region by {-d:.3f} km; "
                f"agents must start inside region.vertices_km"
            )


def check_sensing(s: Scenario) -> None:
    """Raise ValueError where a measurement noise would have no meaning (SPEC 12.1-12.2).

    The exact filter knows a tracked attacker's true state, and a persistent known set the
    true state of a seen defender (SPEC 5(b)), so a noise there would be silently unused.
    """
    d_noise = s.defenders.sensor.per_agent("noise_km", s.defenders.count)
    if d_noise.max() > 0 and s.tracking.filter == TrackFilter.EXACT:
        raise ValueError(
            'defenders.sensor.noise_km > 0 needs tracking.filter = "kalman": the exact '
            "filter knows the true state (SPEC 12.2)"
        )
    a_noise = s.attackers.sensor.per_agent("noise_km", s.attackers.count)
    if a_noise.max() > 0 and s.tracking.attacker_memory == AttackerMemory.PERSISTENT:
        raise ValueError(
            'attackers.sensor.noise_km > 0 needs tracking.attacker_memory = "last_seen" '
            'or "visible_only": a persistent known set holds the true state (SPEC 5(b))'
        )
