"""Optimal play in uavintercept's own simulator against the sign of the value.

On a grid of initial relative states (x, y, psi), one defender and one attacker play in
``uavintercept.simulate`` with everything but the 1v1 game taken away: a 6000 km square region
(no boundary effects), the protected area 2000 km ahead of the attacker with
``protected_area.on_breach = "ignore"`` (``hj-evasion`` flies at it while safe, so straight
on), sensors that see everything (so both sides know each other from the first step), and
``t_max_s`` = the table's horizon. The hj strategies play the very table whose value the
outcomes are compared with (``for_table``), not whichever table the cache prefers. A state
agrees when the episode ends in capture exactly where V <= 0. States whose |V| is within the
grid's resolution of zero are reported apart: there the discrete model (SPEC §0: the turn at
the start of a step, straight segments, capture on the segment) and the grid may both tip
the outcome.

The mirror image (y, psi) -> (-y, -psi) is the same game, so only y >= 0 is played.
"""

from __future__ import annotations

import math
from collections.abc import Callable
from dataclasses import dataclass

import numpy as np

from uavintercept.config.limits import MAX_HJ_STARTS
from uavintercept.config.scenario import Scenario
from uavintercept.hj import HJError
from uavintercept.hj.spec import Kinematics
from uavintercept.hj.table import ValueTable

REGION_KM = 3000.0  # half-width of the open region
AHEAD_KM = 2000.0  # the protected area's distance ahead of the attacker
SEE_ALL_KM = 1.0e4  # sensor range that sees everything


@dataclass(frozen=True)
class StartGrid:
    """Initial relative states: x by y by psi, y >= 0, outside the capture disk.

    The default covers the study's capture set (x in [-1, 8.5] km, |y| <= 4 km at the
    default grid) with 2 km to spare on every side but the mirror axis.

    Attributes:
        step_km: spacing of x and y, km.
        x_km: x from, x to, km.
        y_km: y from 0 to this, km.
        psi_count: relative headings, evenly spaced from -180 deg.
    """

    step_km: float = 0.5
    x_km: tuple[float, float] = (-4.0, 10.0)
    y_km: float = 6.0
    psi_count: int = 8

    def __post_init__(self) -> None:
        lo, hi = self.x_km
        if not (math.isfinite(self.step_km) and self.step_km > 0):
            raise HJError(f"--step: must be a positive number of km (got {self.step_km:g})")
        if not (math.isfinite(lo) and math.isfinite(hi) and lo < hi):
            raise HJError(f"--x-from, --x-to: finite km with x-from < x-to (got {lo:g}, {hi:g})")
        if not (math.isfinite(self.y_km) and self.y_km >= 0):
            raise HJError(f"--y-to: must be a number of km >= 0 (got {self.y_km:g})")
        if not 1 <= self.psi_count <= 360:
            raise HJError(f"--psi-count: must be from 1 to 360 (got {self.psi_count})")
        nx, ny = (hi - lo) / self.step_km + 1, self.y_km / self.step_km + 1  # (floats: inf)
        if nx * ny * self.psi_count > MAX_HJ_STARTS:
            raise HJError(
                f"--step {self.step_km:g}: {nx * ny * self.psi_count:,.3g} starts ({nx:,.0f} x "
                f"by {ny:,.0f} y by {self.psi_count} psi), each an episode; at most "
                f"{MAX_HJ_STARTS:,} (docs/model.md#limits): a larger --step, a smaller box of "
                "starts or fewer --psi-count"
            )

    def sizes(self) -> tuple[int, int]:
        """Starts along x and along y (before those inside the capture disk are left out)."""
        lo, hi = self.x_km
        return int(round((hi - lo) / self.step_km)) + 1, int(round(self.y_km / self.step_km)) + 1

    def count(self) -> int:
        """The starts of the grid, at most (x by y by psi)."""
        nx, ny = self.sizes()
        return nx * ny * self.psi_count

    def states(self, capture_radius_km: float) -> np.ndarray:
        """(S, 3) states (x km, y km, psi rad), those inside the capture disk left out."""
        lo, _ = self.x_km
        nx, ny = self.sizes()
        xs = lo + self.step_km * np.arange(nx)
        ys = self.step_km * np.arange(ny)
        ps = -math.pi + 2 * math.pi * np.arange(self.psi_count) / self.psi_count
        X, Y, P = np.meshgrid(xs, ys, ps, indexing="ij")
        s = np.stack([X.ravel(), Y.ravel(), P.ravel()], axis=1)
        return s[np.hypot(s[:, 0], s[:, 1]) > capture_radius_km * (1 + 1e-9)]


def open_field(base: Scenario, state: np.ndarray, defenders: str, attacker: str) -> Scenario:
    """``base`` reduced to the 1v1 game from ``state`` (x, y, psi): see the module's docstring.

    The defender starts at the origin heading +x (0 deg), the attacker at (x, y) heading psi.
    """
    x, y, psi = (float(v) for v in state)
    ahead = (x + AHEAD_KM * math.cos(psi), y + AHEAD_KM * math.sin(psi))
    box = [[-REGION_KM, -REGION_KM], [REGION_KM, -REGION_KM], [REGION_KM, REGION_KM]]
    return base.replace(
        **{
            "region.vertices_km": box + [[-REGION_KM, REGION_KM]],
            "protected_area.center_km": list(ahead),
            "protected_area.on_breach": "ignore",
            "defenders.count": 1,
            "defenders.start_km": [[0.0, 0.0]],
            "defenders.start_heading_deg": [0.0],
            "defenders.strategy": defenders,
            "defenders.sensor.range_km": SEE_ALL_KM,
            "defenders.sensor.half_angle_deg": 180.0,
            "attackers.count": 1,
            "attackers.start_km": [[x, y]],
            "attackers.start_heading_deg": [math.degrees(psi)],
            "attackers.strategy": attacker,
            "attackers.sensor.range_km": SEE_ALL_KM,
            "attackers.sensor.half_angle_deg": 180.0,
        }
    )


def game_scenario(base: Scenario, table: ValueTable) -> Scenario:
    """``base`` with the table's kinematics and ``t_max_s`` = its horizon.

    Raises:
        HJError: the base scenario's kinematics differ from the table's.
    """
    k = table.spec.kinematics
    s = base.replace(
        **{
            "t_max_s": table.spec.horizon_s,
            "capture_radius_km": k.capture_radius_km,
            "defenders.speed_km_s": k.defender_speed_km_s,
            "defenders.max_turn_rate_deg_s": k.defender_turn_rate_deg_s,
            "attackers.speed_km_s": k.attacker_speed_km_s,
            "attackers.max_turn_rate_deg_s": k.attacker_turn_rate_deg_s,
        }
    )
    if Kinematics.from_scenario(s) != k:
        raise HJError(f"{base.name}: kinematics {Kinematics.from_scenario(s)} != the table's {k}")
    return s


def strategy_for(name: str, team: str, scenario: Scenario, table: ValueTable):
    """The strategy ``name`` for ``scenario``: an hj strategy playing ``table``, any other
    built as its name says."""
    from uavintercept.hj.evasion import HJEvasion
    from uavintercept.hj.finisher import HJVoronoiDefense
    from uavintercept.hj.strategies import HJPursuit
    from uavintercept.strategies import build_strategy

    own = {"hj-pursuit": HJPursuit, "hj-voronoi": HJVoronoiDefense, "hj-evasion": HJEvasion}
    if name in own:
        return own[name].for_table(scenario, table)
    return build_strategy(name, team, scenario)


def play(
    base: Scenario,
    states: np.ndarray,
    defenders: str,
    attacker: str,
    table: ValueTable,
    on_state: Callable[[int, int], None] | None = None,
    fuse: bool = True,
) -> np.ndarray:
    """Whether each state's episode ended in capture (S,) bool.

    The strategies are built once, on the first start's field (the hj strategies on
    ``table``): the fields differ only in the attacker's start and the protected area's
    place, which a strategy reads from the game at every step, and in the search plans,
    which never fly, since both sides see each other from the first step (checked: every
    episode's first detections are at t = 0). ``fuse`` is ``simulate``'s.

    Raises:
        HJError: an episode whose sides did not see each other from the start.
    """
    from uavintercept.game.simulate import simulate

    out = np.zeros(len(states), np.bool_)
    if not len(states):
        return out
    first = open_field(base, states[0], defenders, attacker)
    sides = {
        "defenders": strategy_for(defenders, "defenders", first, table),
        "attacker": strategy_for(attacker, "attackers", first, table),
    }
    for k, st in enumerate(states):
        res = simulate(open_field(base, st, defenders, attacker), record=0, fuse=fuse, **sides)
        row = res.episodes.iloc[0]
        seen = (row["first_detection_by_defenders_s"], row["first_detection_by_attacker_s"])
        if seen != (0.0, 0.0):
            raise HJError(f"cross-check start {st.tolist()}: first detections at {seen} s, not 0")
        out[k] = row["outcome"] == "captured"
        if on_state is not None:
            on_state(k + 1, len(states))
    return out


@dataclass(frozen=True)
class Agreement:
    """One cross-check: outcomes against the sign of V.

    Attributes:
        states: (S, 3) the initial states (x km, y km, psi rad).
        value: (S,) V at each, km.
        captured: (S,) the simulator's outcome.
        resolution_km: the grid's resolution; |V| <= it is the 'near zero' band.
    """

    states: np.ndarray
    value: np.ndarray
    captured: np.ndarray
    resolution_km: float

    @property
    def clear(self) -> np.ndarray:
        """(S,) states whose |V| exceeds the resolution."""
        return np.abs(self.value) > self.resolution_km

    @property
    def agree(self) -> np.ndarray:
        """(S,) outcome == (V <= 0)."""
        return self.captured == (self.value <= 0)

    def rate(self) -> float:
        """Share of the clear states that agree."""
        return float(self.agree[self.clear].mean()) if self.clear.any() else float("nan")

    def counts(self) -> dict[str, int]:
        """States, clear states, clear captures/escapes predicted, disagreements by kind."""
        c, a, inside = self.clear, self.agree, self.value <= 0
        return {
            "states": len(self.value),
            "clear": int(c.sum()),
            "clear_inside": int((c & inside).sum()),
            "clear_outside": int((c & ~inside).sum()),
            "escaped_from_inside": int((c & inside & ~a).sum()),
            "captured_from_outside": int((c & ~inside & ~a).sum()),
            "near_zero": int((~c).sum()),
            "near_zero_agree": int((~c & a).sum()),
        }


def crosscheck(
    table: ValueTable,
    base: Scenario,
    grid: StartGrid,
    *,
    defenders: str = "hj-pursuit",
    attacker: str = "hj-evasion",
    on_state: Callable[[int, int], None] | None = None,
    only: str | None = None,
    band_km: float = math.inf,
    fuse: bool = True,
) -> Agreement:
    """Play every start of ``grid`` and compare with the sign of V.

    Args:
        table: the solved game (its kinematics and horizon set the games').
        base: a scenario for everything else (time step, tracking options).
        grid: the starts.
        defenders, attacker: the strategies played.
        on_state: progress callback (done, total).
        only: ``"outside"``: play only the clear states with V > 0; ``"inside"``: only
            those with V < 0 (for heuristic opponents); None: all.
        band_km: with ``only``, also leave out the states with |V| >= band_km.
        fuse: play the fused driver (as ``simulate``; the same numbers either way).
    """
    game = game_scenario(base, table)
    states = grid.states(table.spec.kinematics.capture_radius_km)
    fields, _ = table.interpolate(states[:, 0], states[:, 1], states[:, 2])
    value = fields[:, 0]
    res = table.spec.grid.resolution_km
    if only is not None:
        keep = (value > res) if only == "outside" else (value < -res)
        keep &= np.abs(value) < band_km
        states, value = states[keep], value[keep]
    captured = play(game, states, defenders, attacker, table, on_state, fuse)
    return Agreement(states, value, captured, res)


HEURISTIC_DEFENDERS = ("pure-pursuit", "pierson", "area-reduction", "voronoi-defense")
HEURISTIC_ATTACKERS = ("direct", "vo-evasion", "cell-centroid")


def heuristic_pairs() -> list[tuple[str, str]]:
    """(defenders, attacker) of the heuristics' check: each heuristic defender against
    ``hj-evasion``, each heuristic attacker against ``hj-pursuit``. From outside the capture
    set a heuristic defender should never capture; from inside it a heuristic attacker should
    never escape. The other side of each (a heuristic defender's captures from inside, a
    heuristic attacker's escapes from outside, where optimal play scores 100%) measures how
    far the heuristic is from optimal."""
    return [(d, "hj-evasion") for d in HEURISTIC_DEFENDERS] + [
        ("hj-pursuit", a) for a in HEURISTIC_ATTACKERS
    ]
