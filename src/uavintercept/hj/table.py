"""A solved game as plain NumPy: the value, the time to reach, their gradients, interpolation.

Two functions of the relative state (x, y, psi) are kept on the grid (see ``spec``):

- ``value`` V(x): the backward reachable tube's value at the horizon T, km. V <= 0 is the
  capture set: the defender can force |r| <= r_c within T. Outside it, V is (about) the
  closest approach the attacker can hold the defender to, minus r_c.
- ``ttr`` R(x): the time to reach, s: the first stored time tau with V_tau(x) <= 0 (linear
  between slices). Inside the capture set the strategies use its gradient (the defender
  hurries, the attacker delays); outside it R is filled with T + V / (v_d + v_a), only so
  that differences next to the boundary stay finite.

Both are kept with their gradients (central differences, psi periodic) as one (nx, ny, npsi, 8)
float32 array, so that one gather per cell corner serves every quantity at once.
"""

from __future__ import annotations

import json
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from uavintercept.errors import DamagedFileError
from uavintercept.files import replacing
from uavintercept.hj.spec import SolveSpec

FIELDS = ("value", "dv_dx", "dv_dy", "dv_dpsi", "ttr", "dr_dx", "dr_dy", "dr_dpsi")


@dataclass(frozen=True)
class ValueTable:
    """A solved game.

    Attributes:
        spec: what was solved.
        versions: package versions that solved it.
        solve_s: wall time of the solve, s (JAX's compile included).
        cpu_s: CPU time of the solve, all threads, s.
        data: (nx, ny, npsi, 8) float32, the ``FIELDS`` at every node.
        area_km2: (S,) area of the capture set's psi-averaged slice at each stored time, km^2
            (its growth shows whether the tube has converged by T).
        times_s: (S,) the times of ``area_km2``, s.
        load_average: the machine's 1-minute load average when the solve started and ended
            (nan: not known), with ``cores``, its number of cores: wall times mean little
            without them on a shared machine.
    """

    spec: SolveSpec
    versions: dict
    solve_s: float
    data: np.ndarray
    area_km2: np.ndarray
    times_s: np.ndarray
    cpu_s: float = float("nan")
    load_average: tuple[float, float] = (float("nan"), float("nan"))
    cores: int = 0

    @classmethod
    def from_slices(
        cls,
        spec: SolveSpec,
        versions: dict,
        solve_s: float,
        slices: np.ndarray,
        cpu_s: float = float("nan"),
        load_average: tuple[float, float] = (float("nan"), float("nan")),
        cores: int = 0,
    ) -> ValueTable:
        """Build the table from the solver's value slices.

        Args:
            spec: the solve's spec.
            versions: package versions.
            solve_s: wall time, s.
            cpu_s: CPU time, s.
            load_average, cores: the machine's load when the solve started and ended.
            slices: (S, nx, ny, npsi) values at tau = 0, dt, ..., T (tube: non-increasing).
        """
        slices = np.asarray(slices, dtype=np.float64)
        times = np.linspace(0.0, spec.horizon_s, len(slices))
        value = slices[-1]
        k = spec.kinematics
        ttr = time_to_reach(slices, times)
        fill = spec.horizon_s + np.maximum(value, 0.0) / (
            k.defender_speed_km_s + k.attacker_speed_km_s
        )
        ttr = np.where(np.isfinite(ttr), ttr, fill)
        dx, dy, dpsi = spec.grid.spacing
        parts = [value, *gradient(value, dx, dy, dpsi), ttr, *gradient(ttr, dx, dy, dpsi)]
        data = np.stack(parts, axis=-1).astype(np.float32)
        area = (slices <= 0).mean(axis=3).sum(axis=(1, 2)) * dx * dy
        return cls(
            spec, dict(versions), float(solve_s), data, area, times, float(cpu_s),
            tuple(map(float, load_average)), int(cores),
        )  # fmt: skip

    @property
    def value(self) -> np.ndarray:
        """(nx, ny, npsi) V at the horizon, km."""
        return self.data[..., 0]

    @property
    def ttr(self) -> np.ndarray:
        """(nx, ny, npsi) time to reach, s (filled above T outside the capture set)."""
        return self.data[..., 4]

    def axes(self) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """Node coordinates along x (km), y (km) and psi (rad)."""
        (nx, ny, npsi), box = self.spec.grid.shape, self.spec.grid.box_km
        return (
            np.linspace(-box, box, nx),
            np.linspace(-box, box, ny),
            -np.pi + 2 * np.pi * np.arange(npsi) / npsi,
        )

    def interpolate(
        self, x: np.ndarray, y: np.ndarray, psi: np.ndarray
    ) -> tuple[np.ndarray, np.ndarray]:
        """Trilinear interpolation of every field at relative states (any common shape).

        Args:
            x, y: relative position in the defender's frame, km.
            psi: heading difference theta_a - theta_d, rad (any real).

        Returns:
            fields (..., 8) float64 in ``FIELDS`` order, and in_box (...) bool: whether (x, y)
            lies in the grid's box (outside it the fields are those of the nearest edge).
        """
        x, y, psi = np.broadcast_arrays(*(np.asarray(a, np.float64) for a in (x, y, psi)))
        nx, ny, npsi = self.spec.grid.shape
        box = self.spec.grid.box_km
        dx, dy, dpsi = self.spec.grid.spacing
        in_box = (np.abs(x) <= box) & (np.abs(y) <= box)
        fx = np.clip((x + box) / dx, 0.0, nx - 1.000001)
        fy = np.clip((y + box) / dy, 0.0, ny - 1.000001)
        fp = np.mod(psi + np.pi, 2 * np.pi) / dpsi
        ix, iy, ip = fx.astype(np.int64), fy.astype(np.int64), fp.astype(np.int64)
        wx, wy, wp = fx - ix, fy - iy, fp - ip
        ip = ip % npsi
        # the 8 corners: flat node indices and weights, (..., 2, 2, 2)
        cx = np.stack([ix, ix + 1], -1) * (ny * npsi)
        cy = np.stack([iy, iy + 1], -1) * npsi
        cp = np.stack([ip, (ip + 1) % npsi], -1)
        idx = cx[..., :, None, None] + cy[..., None, :, None] + cp[..., None, None, :]
        w = (
            np.stack([1 - wx, wx], -1)[..., :, None, None]
            * np.stack([1 - wy, wy], -1)[..., None, :, None]
        )
        w = w * np.stack([1 - wp, wp], -1)[..., None, None, :]
        flat = self.data.reshape(-1, self.data.shape[-1])
        corners = np.take(flat, idx.reshape(x.shape + (8,)), axis=0)  # (..., 8, F) float32
        out = np.matmul(w.reshape(x.shape + (1, 8)), corners)[..., 0, :]
        return out, in_box

    def save(self, path: Path) -> None:
        """Write the table to ``path`` (an ``.npz``), atomically."""
        meta = {
            "spec": self.spec.to_dict(),
            "versions": self.versions,
            "solve_s": self.solve_s,
            "cpu_s": self.cpu_s,
            "load_average": list(self.load_average),
            "cores": self.cores,
        }
        with replacing(path) as tmp, open(tmp, "wb") as fh:
            np.savez_compressed(
                fh,
                data=self.data,
                area_km2=self.area_km2,
                times_s=self.times_s,
                meta=np.array(json.dumps(meta)),
            )

    @classmethod
    def load(cls, path: Path) -> ValueTable:
        """Read a table written by :meth:`save`.

        Raises:
            DamagedFileError: not such a table (truncated, overwritten, arrays of the wrong
                shape); the message names the file.
        """
        import zipfile

        try:
            with np.load(path) as z:  # (allow_pickle stays False: no object arrays)
                meta = json.loads(str(z["meta"]))
                table = cls(
                    SolveSpec.from_dict(meta["spec"]),
                    meta["versions"],
                    float(meta["solve_s"]),
                    z["data"],
                    z["area_km2"],
                    z["times_s"],
                    float(meta.get("cpu_s", "nan")),
                    tuple(meta.get("load_average", (float("nan"),) * 2)),
                    int(meta.get("cores", 0)),
                )
        except FileNotFoundError:
            raise
        except (zipfile.BadZipFile, OSError, EOFError, ValueError, KeyError, TypeError) as err:
            raise DamagedFileError(
                f"{path}: not a solved HJ table ({type(err).__name__})"
            ) from None
        if table.data.shape != (*table.spec.grid.shape, len(FIELDS)):
            raise DamagedFileError(
                f"{path}: its values do not fit its grid {table.spec.grid.shape}"
            )
        return table


def time_to_reach(slices: np.ndarray, times: np.ndarray) -> np.ndarray:
    """First time each node's value reaches 0, linear between slices; inf if never.

    Args:
        slices: (S, ...) values at ``times`` (non-increasing along the first axis).
        times: (S,) s.
    """
    below = slices <= 0
    first = np.argmax(below, axis=0)
    hit = below.any(axis=0)
    k = np.maximum(first, 1)
    v_prev = np.take_along_axis(slices, (k - 1)[None], axis=0)[0]
    v_k = np.take_along_axis(slices, k[None], axis=0)[0]
    drop = np.where(v_prev > v_k, v_prev - v_k, 1.0)
    frac = np.clip(v_prev / drop, 0.0, 1.0)
    t = times[k - 1] + frac * (times[k] - times[k - 1])
    t = np.where(first == 0, 0.0, t)
    return np.where(hit, t, np.inf)


def gradient(f: np.ndarray, dx: float, dy: float, dpsi: float) -> list[np.ndarray]:
    """Central differences of f (nx, ny, npsi): d/dx, d/dy (one-sided at the box's edges) and
    d/dpsi (periodic)."""
    gx = np.gradient(f, dx, axis=0)
    gy = np.gradient(f, dy, axis=1)
    gp = (np.roll(f, -1, axis=2) - np.roll(f, 1, axis=2)) / (2 * dpsi)
    return [gx, gy, gp]
