"""Optimal one-on-one play from Hamilton-Jacobi reachability (extra ``uavintercept[hj]``).

One defender (the pursuer) against one attacker (the evader), both at constant speed with a
turn-rate limit (SPEC §0): the "game of two cars". In the pursuer's frame the relative state is
three-dimensional, and ``hj_reachability`` (JAX) solves its backward reachable tube: the set of
relative states from which the defender can force the attacker within the capture radius
within a horizon, whatever the attacker does.

Modules (only ``dynamics`` and ``solve`` import JAX; the rest is NumPy and Numba):

- ``spec``: the kinematics, grid and accuracy of a solve, and its cache key;
- ``dynamics``: the relative game as an ``hj_reachability`` ``Dynamics`` subclass;
- ``solve``: the solve itself, to a :class:`~uavintercept.hj.table.ValueTable`;
- ``table``: the value table, its gradients and their trilinear interpolation (NumPy);
- ``cache``: solutions on disk (``<cache_dir>/hj``), keyed by everything they depend on;
- ``tables``: the table a strategy plays, or one line saying how to solve it;
- ``slices``: capture-set slices at fixed relative headings, and their figure;
- ``kernels``: the interpolation and the optimal turns inside strategy kernels;
- ``strategies``: ``hj-pursuit`` and ``hj-evasion``; ``finisher``: ``hj-voronoi``;
- ``names``: their entries in the strategy table (``strategies.registry``);
- ``crosscheck``: optimal play in uavintercept's own simulator against the value's sign.
"""

from __future__ import annotations

from uavintercept.config.scenario import ScenarioError


class HJError(ScenarioError):
    """The hj extra is missing, or no solution is cached for the kinematics asked for."""


INSTALL_HINT = 'pip install "uavintercept[hj]"'
