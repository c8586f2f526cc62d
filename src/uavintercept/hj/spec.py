"""What an HJ solve depends on: the kinematics, the horizon, the grid and the accuracy.

The relative state (x, y, psi) is the attacker's position in the defender's frame (x along
the defender's heading, y to its left, km) and the attacker's heading minus the defender's
(psi, rad, periodic on [-pi, pi)). A solve is a pure function of a :class:`SolveSpec` and of
the versions of the packages that compute it; :func:`cache_key` hashes all of them.
"""

from __future__ import annotations

import hashlib
import json
import math
from dataclasses import asdict, dataclass, field
from functools import lru_cache
from importlib import metadata

from uavintercept.config.limits import MAX_HJ_BYTES
from uavintercept.config.scenario import Scenario
from uavintercept.hj import INSTALL_HINT, HJError

FORMAT_VERSION = 1  # bump when the solve or the table's layout changes
ACCURACIES = ("low", "medium", "high", "very_high")
DEFAULT_HORIZON_S = 60.0
DEFAULT_SHAPE = (61, 61, 36)
DEFAULT_BOX_KM = 10.0
DEFAULT_ACCURACY = "high"
DEFAULT_SLICE_S = 1.0
PACKAGES = ("hj-reachability", "jax", "jaxlib")
# a solve's memory, measured (peak RSS above JAX's own, grids of 0.24 and 0.97 million nodes,
# 6 to 41 slices): about 290 bytes a node (the solver's work arrays, the table and its
# gradients) and 13 a node and kept slice (float32, and the float64 copy the table is built
# from); the estimate rounds both up
SOLVE_BYTES_PER_NODE = 320
SOLVE_BYTES_PER_NODE_SLICE = 16


@dataclass(frozen=True)
class Kinematics:
    """Both vehicles of the 1v1 game and the capture radius (SPEC §0, 6(b)).

    Attributes:
        defender_speed_km_s, attacker_speed_km_s: constant speeds, km/s.
        defender_turn_rate_deg_s, attacker_turn_rate_deg_s: turn-rate limits, deg/s.
        capture_radius_km: r_c, km.
    """

    defender_speed_km_s: float
    attacker_speed_km_s: float
    defender_turn_rate_deg_s: float
    attacker_turn_rate_deg_s: float
    capture_radius_km: float

    @classmethod
    def from_scenario(cls, scenario: Scenario) -> Kinematics:
        """The scenario's team kinematics; every agent of a team must share them.

        Raises:
            HJError: per-agent values that differ, or an infinite turn rate.
        """
        values = {}
        for team in ("defenders", "attackers"):
            t = getattr(scenario, team)
            speed = t.per_agent("speed_km_s")
            rate = t.per_agent("max_turn_rate_deg_s")  # rad/s
            for name, arr in (("speed_km_s", speed), ("max_turn_rate_deg_s", rate)):
                if not (arr == arr[0]).all():
                    raise HJError(
                        f"{team}.{name}: the HJ game needs one value for the whole team "
                        f"(got {getattr(t, name)})"
                    )
            if not math.isfinite(rate[0]):
                raise HJError(
                    f"{team}.max_turn_rate_deg_s: the HJ game needs a finite turn rate "
                    f"(got {t.max_turn_rate_deg_s})"
                )
            values[team] = (float(speed[0]), round(math.degrees(float(rate[0])), 12))
        return cls(
            defender_speed_km_s=values["defenders"][0],
            attacker_speed_km_s=values["attackers"][0],
            defender_turn_rate_deg_s=values["defenders"][1],
            attacker_turn_rate_deg_s=values["attackers"][1],
            capture_radius_km=float(scenario.capture_radius_km),
        )

    def describe(self) -> str:
        """One line: speeds, turn rates and the capture radius."""
        return (
            f"defender {self.defender_speed_km_s:g} km/s, {self.defender_turn_rate_deg_s:g} deg/s; "
            f"attacker {self.attacker_speed_km_s:g} km/s, {self.attacker_turn_rate_deg_s:g} deg/s; "
            f"r_c {self.capture_radius_km:g} km"
        )


@dataclass(frozen=True)
class GridSpec:
    """The (x, y, psi) grid: x and y on [-box_km, box_km], psi on [-pi, pi) (periodic).

    Attributes:
        shape: nodes along x, y and psi.
        box_km: half-width of the square box of relative positions, km.
    """

    shape: tuple[int, int, int] = DEFAULT_SHAPE
    box_km: float = DEFAULT_BOX_KM

    def __post_init__(self) -> None:
        if len(self.shape) != 3 or min(self.shape) < 5:
            raise HJError(f"grid: three sizes of at least 5 nodes each (got {self.shape})")
        if not (math.isfinite(self.box_km) and self.box_km > 0):
            raise HJError(f"box_km: must be a positive number of km (got {self.box_km})")

    @property
    def spacing(self) -> tuple[float, float, float]:
        """Node spacing along x, y (km) and psi (rad)."""
        nx, ny, npsi = self.shape
        return (2 * self.box_km / (nx - 1), 2 * self.box_km / (ny - 1), 2 * math.pi / npsi)

    @property
    def resolution_km(self) -> float:
        """The coarser position spacing, km: the 'grid resolution' of the cross-check."""
        return max(self.spacing[:2])


@dataclass(frozen=True)
class SolveSpec:
    """Everything a solve depends on besides the package versions.

    Attributes:
        kinematics: the two vehicles and r_c.
        horizon_s: the tube's horizon T, s (capture within T).
        grid: the grid.
        accuracy: ``hj_reachability``'s accuracy (``low`` ... ``very_high``).
        slice_s: time between the value slices kept to build the time to reach, s.
    """

    kinematics: Kinematics
    horizon_s: float = DEFAULT_HORIZON_S
    grid: GridSpec = field(default_factory=GridSpec)
    accuracy: str = DEFAULT_ACCURACY
    slice_s: float = DEFAULT_SLICE_S

    def __post_init__(self) -> None:
        if not (math.isfinite(self.horizon_s) and self.horizon_s > 0):
            raise HJError(f"horizon_s: must be a positive number of seconds (got {self.horizon_s})")
        if self.accuracy not in ACCURACIES:
            raise HJError(f"accuracy: must be one of {', '.join(ACCURACIES)} (got {self.accuracy})")
        if not (self.slice_s > 0 and self.slice_s <= self.horizon_s):
            raise HJError(f"slice_s: must be in (0, horizon_s] (got {self.slice_s})")
        need = self.memory_bytes()
        if need > MAX_HJ_BYTES:
            nx, ny, npsi = self.grid.shape
            raise HJError(
                f"grid {nx:,}x{ny:,}x{npsi:,} with T = {self.horizon_s:g} s: the solve would need "
                f"about {need / 2**30:,.3g} GiB ({nx * ny * npsi:,} nodes x {self.slices + 1:,} "
                f"slices); at most {MAX_HJ_BYTES / 2**30:g} GiB (docs/model.md#limits): a "
                "coarser --grid or a shorter --horizon"
            )

    def memory_bytes(self) -> int:
        """The memory a solve of this spec needs, estimated (``SOLVE_BYTES_PER_NODE``)."""
        nodes = self.grid.shape[0] * self.grid.shape[1] * self.grid.shape[2]
        return nodes * (SOLVE_BYTES_PER_NODE + SOLVE_BYTES_PER_NODE_SLICE * (self.slices + 1))

    @property
    def slices(self) -> int:
        """Number of time slices after t = 0."""
        return max(1, round(self.horizon_s / self.slice_s))

    def to_dict(self) -> dict:
        """Plain values (JSON-ready)."""
        d = asdict(self)
        d["grid"]["shape"] = list(self.grid.shape)
        return d

    @classmethod
    def from_dict(cls, d: dict) -> SolveSpec:
        """Inverse of :meth:`to_dict`."""
        return cls(
            kinematics=Kinematics(**d["kinematics"]),
            horizon_s=d["horizon_s"],
            grid=GridSpec(shape=tuple(d["grid"]["shape"]), box_km=d["grid"]["box_km"]),
            accuracy=d["accuracy"],
            slice_s=d["slice_s"],
        )


def package_versions() -> dict[str, str]:
    """Installed versions of the packages a solve depends on (read once per process).

    Raises:
        HJError: the hj extra is not installed (says how to install it).
    """
    return dict(_versions())


@lru_cache(maxsize=1)
def _versions() -> tuple[tuple[str, str], ...]:
    out = {}
    for name in PACKAGES:
        try:
            out[name] = metadata.version(name)
        except metadata.PackageNotFoundError:
            raise HJError(f"needs the hj extra ({name} is not installed): {INSTALL_HINT}") from None
    return tuple(out.items())


def extra_installed() -> bool:
    """Whether the hj extra's packages are installed (read from their metadata: nothing is
    imported)."""
    try:
        package_versions()
    except HJError:
        return False
    return True


def cache_key(spec: SolveSpec, versions: dict[str, str]) -> str:
    """A hash of the spec, the package versions and the table format (hex, 20 characters)."""
    blob = json.dumps(
        {"spec": spec.to_dict(), "versions": versions, "format": FORMAT_VERSION},
        sort_keys=True,
    )
    return hashlib.sha256(blob.encode()).hexdigest()[:20]
