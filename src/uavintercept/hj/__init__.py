"""Optimal one-on-one play from Hamilton-Jacobi reachability (extra ``uavintercept[hj]``).

One defender (the pursuer) against one attacker (the evader), both at constant speed with a
turn-rate limit (SPEC §0): the "game of two cars". In the pursuer's frame the relative state is
three-dimensional, and ``hj_reachability`` (JAX) solves its backward reachable tube: the set of
relative states from which the defender can force the attacker within the capture radius
within a horizon, whatever the attacker does.

Modules (only ``dynamics`` and ``solve`` import JAX; the rest is NumPy):

- ``spec``: the kinematics, grid and accuracy of a solve, and its cache key;
- ``dynamics``: the relative game as an ``hj_reachability`` ``Dynamics`` subclass;
- ``solve``: the solve itself, to a :class:`~uavintercept.hj.table.ValueTable`;
- ``table``: the value table, its gradients and their trilinear interpolation;
- ``cache``: solutions on disk, keyed by everything they depend on;
- ``slices``: capture-set slices at fixed relative headings, and their figure;
- ``decide``: the strategies' per-step decisions (a NumPy reference and Numba kernels);
- ``strategies``: ``hj-pursuit`` and ``hj-evasion``;
- ``crosscheck``: optimal play in uavintercept's own simulator against the value's sign.
"""

from __future__ import annotations

from uavintercept.config.scenario import ScenarioError


class HJError(ScenarioError):
    """The hj extra is missing, or no solution is cached for the kinematics asked for."""


INSTALL_HINT = "pip install 'uavintercept[hj]'"
