"""The defenders' search plan (SPEC §4): search region, anchors, anchored division, sweeps.

Built once per scenario; the per-step waypoint follower is ``rules.search.follow``.
"""

from __future__ import annotations

import functools
import math
from dataclasses import dataclass

import numpy as np

from uavintercept.config.options import AnchorSource, SearchRegion
from uavintercept.config.polygons import check_convex_polygon
from uavintercept.config.scenario import Scenario, ScenarioError
from uavintercept.config.validation import search_swaths
from uavintercept.rules.search import partition, sweep

ANCHOR_SNAP_KM = 0.01  # an anchor this close to the search boundary counts as on it (snapped)
AREA_RTOL = 1e-6  # given piece areas must add up to the search region's area to this
MAX_TRACKS = 2000  # a swath this narrow is a configuration mistake, not a search plan
PASS_TURN_DIAMETERS = 2.0  # a waypoint behind the defender within this many turn radii is passed
PLAN_CACHE_SIZE = 8
_NOT_IN_PLAN = {"name", "seed", "evasion", "experiment"}  # scenario parts a plan never reads
_PLANS: dict[str, SearchPlan] = {}  # scenario JSON -> plan, least recently used first


@dataclass(frozen=True)
class SearchPlan:
    """Pieces, anchors and waypoint lists of every defender.

    Attributes:
        region: (K, 2) the searched convex polygon S, km.
        anchors: (N, 2) the partition anchors, km.
        pieces: N convex pieces (K_i, 2), km, piece i anchored at anchor i.
        swath_km: (N,) swath widths W, km.
        waypoints: (N, W_max, 2) padded waypoint lists, km.
        counts: (N,) waypoint counts.
    """

    region: np.ndarray
    anchors: np.ndarray
    pieces: list[np.ndarray]
    swath_km: np.ndarray
    waypoints: np.ndarray
    counts: np.ndarray

    @classmethod
    def from_scenario(cls, s: Scenario) -> SearchPlan:
        """Divide the search region and lay the sweeps; raise ScenarioError naming the field.

        Plans are kept per scenario (the last ``PLAN_CACHE_SIZE``): a chunked experiment
        builds the same plan for every chunk and both arms. The arrays are shared; nothing
        writes to them.
        """
        key = s.model_dump_json(exclude=_NOT_IN_PLAN)
        plan = _PLANS.pop(key, None)
        if plan is None:
            try:
                plan = cls._build(s)
            except ValueError as err:
                if isinstance(err, ScenarioError):
                    raise
                raise ScenarioError(f"{s.name}: search: {err}") from None
        _PLANS[key] = plan  # most recent last
        while len(_PLANS) > PLAN_CACHE_SIZE:
            _PLANS.pop(next(iter(_PLANS)))
        return plan

    @classmethod
    def _build(cls, s: Scenario) -> SearchPlan:
        opt = s.search
        region = search_polygon(s)
        anchors = _anchors(s, region)
        swath = search_swaths(s)
        span = float(np.max(np.linalg.norm(region[:, None] - region[None], axis=-1)))
        if span / swath.min() > MAX_TRACKS:
            raise ScenarioError(
                f"search: a swath of {swath.min():.4g} km (from the defenders' sensor, or "
                f"search.swath_km) needs over {MAX_TRACKS} sweep tracks across a {span:.0f} km "
                f"search region; set search.swath_km or use other defender strategies"
            )
        areas = _areas(s, region, swath)
        pieces = partition.anchored_partition(region, anchors, areas)
        center = s.protected_area.center_km
        paths = [
            sweep.piece_sweep(p, a, float(w), opt.track_direction, center_xy=center)
            for p, a, w in zip(pieces, np.asarray(anchors, float), swath, strict=True)
        ]
        counts = np.array([len(p) for p in paths], np.int64)
        wps = np.zeros((len(paths), counts.max(), 2))
        for i, p in enumerate(paths):
            wps[i, : len(p)] = p
        return cls(region, anchors, pieces, swath, wps, counts)

    @functools.cached_property
    def coverage(self) -> np.ndarray:
        """(N,) fraction of each piece within W/2 of its path (one cycle), on a grid of
        sqrt(|S|)/200 km (at least 0.5 km), finer for a piece that grid misses (a sliver:
        sqrt(area)/20 km). Computed when first asked for (it is a figure of the plan, not
        used by the game)."""
        grid = max(0.5, math.sqrt(partition.polygon_area(self.region)) / 200)
        out = np.empty(len(self.pieces))
        for i, (piece, sw) in enumerate(zip(self.pieces, self.swath_km, strict=True)):
            path = self.waypoints[i, : self.counts[i]]
            fine = min(grid, math.sqrt(partition.polygon_area(piece)) / 20)
            for step in (grid, fine):
                try:
                    out[i] = sweep.piece_coverage(piece, path, float(sw), step)
                    break
                except ValueError:  # no grid point in the piece: the finer grid
                    out[i] = np.nan
        return out


def _areas(s: Scenario, region: np.ndarray, swath: np.ndarray) -> np.ndarray:
    """Piece areas (N,), km^2: given (they must add up to |S|), else proportional to v W."""
    total = partition.polygon_area(region)
    given = s.search.area_shares
    if given is None:  # SPEC 4.2, 10.2: shares proportional to v W
        weight = s.defenders.per_agent("speed_km_s") * swath
        return weight / weight.sum() * total
    areas = np.asarray(given, float)
    if abs(areas.sum() - total) > AREA_RTOL * total:
        raise ScenarioError(
            f"search.area_shares add up to {areas.sum():.6g} km^2 but the search region "
            f"({s.search.region}) has {total:.6g} km^2; give areas in km^2 that add up to it"
        )
    return areas * (total / areas.sum())  # absorb the rounding the tolerance allowed


def search_polygon(s: Scenario) -> np.ndarray:
    """The searched region S of ``search.region`` (SPEC 4.1, 4(c)-1)."""
    opt = s.search
    if opt.region == SearchRegion.SECTOR:
        lo, hi = s.attackers.approach_bearing_deg
        return partition.search_region(
            s.region.as_array(), s.protected_area.center_km, s.protected_area.radius_km, lo, hi
        )
    if opt.region == SearchRegion.WHOLE:
        return s.region.as_array()
    if opt.region == SearchRegion.POLYGON:
        return check_convex_polygon(opt.polygon_km, "search.polygon_km")
    raise ScenarioError(f"search.region = {opt.region!r} is not handled")


def _anchors(s: Scenario, region: np.ndarray) -> np.ndarray:
    """SPEC 4.2: chord points, or the defenders' starts (projected if the user asked)."""
    opt, d = s.search, s.defenders
    if opt.anchors == AnchorSource.CHORD:
        lo, hi = s.attackers.approach_bearing_deg
        chord = partition.chord_anchors(
            s.protected_area.center_km, s.protected_area.radius_km, lo, hi, d.count
        )
        return _on_boundary(region, chord, 'the chord anchors (search.anchors = "chord")', s)
    if d.start_km is None:
        raise ScenarioError(f'search.anchors = "{opt.anchors}" needs defenders.start_km')
    starts = np.asarray(d.start_km, float)
    if opt.anchors == AnchorSource.START_PROJECTED:
        return partition.project_to_boundary(region, starts)
    if opt.anchors == AnchorSource.START:
        return _on_boundary(region, starts, 'defenders.start_km (search.anchors = "start")', s)
    raise ScenarioError(f"search.anchors = {opt.anchors!r} is not handled")


def _on_boundary(region: np.ndarray, anchors: np.ndarray, what: str, s: Scenario) -> np.ndarray:
    """The anchors snapped onto the boundary of S if each lies within ANCHOR_SNAP_KM of it;
    else a ScenarioError naming the first that does not."""
    snapped = partition.project_to_boundary(region, anchors)
    gap = np.linalg.norm(snapped - anchors, axis=1)
    bad = np.flatnonzero(gap > ANCHOR_SNAP_KM)
    if len(bad):
        k = int(bad[0])
        raise ScenarioError(
            f"{what}: anchor {k} at {np.round(anchors[k], 3).tolist()} km is {gap[k]:.3f} km "
            f"from the boundary of the search region ({s.search.region}); the anchored "
            f'division needs anchors on it. Set search.anchors = "start_projected" to project '
            f"the defenders' starts onto it"
        )
    return snapped


def pass_radius_km(s: Scenario) -> np.ndarray:
    """(N,) the follower's 'waypoint passed' radius: PASS_TURN_DIAMETERS turn radii, >= 1 km."""
    d = s.defenders
    rate = d.per_agent("max_turn_rate_deg_s")
    radius = np.where(np.isfinite(rate), d.per_agent("speed_km_s") / rate, 0.0)
    return np.maximum(1.0, PASS_TURN_DIAMETERS * radius)
