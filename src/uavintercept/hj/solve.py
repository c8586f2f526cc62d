"""Solve the relative game's backward reachable tube with ``hj_reachability`` (JAX, CPU).

The tube is the zero sub-level set of V(x, -T), the viscosity solution of
dV/dt + min(0, H(x, grad V)) = 0 with V(x, 0) = |(x, y)| - r_c and the Hamiltonian
H = min_{u_d} max_{u_a} grad V . f(x, u_d, u_a) (``dynamics``); the controls enter f
separately, so the order of min and max does not matter. Values are kept every
``slice_s`` seconds to build the time to reach (``table``).
"""

from __future__ import annotations

import os
import time

import numpy as np

from uavintercept.hj.spec import SolveSpec, package_versions
from uavintercept.hj.table import ValueTable


def import_jax():
    """Import ``jax`` and ``hj_reachability`` on the CPU, or say how to install them.

    Raises:
        HJError: the hj extra is not installed.
    """
    package_versions()  # (raises HJError naming the missing package)
    os.environ.setdefault("JAX_PLATFORMS", "cpu")
    import hj_reachability as hj
    import jax

    return jax, hj


def solve(spec: SolveSpec) -> ValueTable:
    """Solve the game of ``spec`` and return its table (wall and CPU time of the solve
    included, JAX's compile with them, and the machine's load average at both ends).

    Raises:
        HJError: the hj extra is not installed.
    """
    versions = package_versions()
    jax, hj = import_jax()
    from uavintercept.hj.dynamics import RelativeDubinsGame, initial_values

    load_start = os.getloadavg()[0]
    started, cpu = time.perf_counter(), time.process_time()
    g = spec.grid
    lo = np.array([-g.box_km, -g.box_km, -np.pi])
    hi = np.array([g.box_km, g.box_km, np.pi])
    grid = hj.Grid.from_lattice_parameters_and_boundary_conditions(
        hj.sets.Box(lo, hi), g.shape, periodic_dims=2
    )
    settings = hj.SolverSettings.with_accuracy(
        spec.accuracy, hamiltonian_postprocessor=hj.solver.backwards_reachable_tube
    )
    times = np.linspace(0.0, -spec.horizon_s, spec.slices + 1)
    values = hj.solve(
        settings,
        RelativeDubinsGame(spec.kinematics),
        grid,
        times,
        initial_values(grid, spec.kinematics.capture_radius_km),
        progress_bar=False,
    )
    slices = np.asarray(jax.block_until_ready(values))
    solve_s = time.perf_counter() - started
    cpu_s = time.process_time() - cpu
    load = (load_start, os.getloadavg()[0])
    return ValueTable.from_slices(
        spec, versions, solve_s, slices, cpu_s=cpu_s, load_average=load, cores=os.cpu_count() or 0
    )
