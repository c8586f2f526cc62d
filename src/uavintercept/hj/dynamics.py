"""The relative game of two turn-limited vehicles as an ``hj_reachability`` ``Dynamics``.

State (x, y, psi): the attacker's position in the defender's frame (km; x along the
defender's heading, y to its left, headings counter-clockwise as in SPEC §0) and the heading
difference psi = theta_a - theta_d (rad). With turn rates u_d (the control, the defender
minimises the value) and u_a (the disturbance, the attacker maximises it),

    dx/dt   = v_a cos(psi) - v_d + u_d y
    dy/dt   = v_a sin(psi)       - u_d x
    dpsi/dt = u_a - u_d,         |u_d| <= omega_d, |u_a| <= omega_a.

This module imports JAX; import it only where a solve runs.
"""

from __future__ import annotations

import math

import hj_reachability as hj
import jax.numpy as jnp

from uavintercept.hj.spec import Kinematics


class RelativeDubinsGame(hj.ControlAndDisturbanceAffineDynamics):
    """The defender (control, ``min``) against the attacker (disturbance, ``max``).

    Args:
        kinematics: speeds (km/s), turn rates (deg/s) and r_c (km).
    """

    def __init__(self, kinematics: Kinematics):
        self.v_d = kinematics.defender_speed_km_s
        self.v_a = kinematics.attacker_speed_km_s
        w_d = math.radians(kinematics.defender_turn_rate_deg_s)
        w_a = math.radians(kinematics.attacker_turn_rate_deg_s)
        super().__init__(
            control_mode="min",
            disturbance_mode="max",
            control_space=hj.sets.Box(jnp.array([-w_d]), jnp.array([w_d])),
            disturbance_space=hj.sets.Box(jnp.array([-w_a]), jnp.array([w_a])),
        )

    def open_loop_dynamics(self, state, time):
        """f(x): the drift with both vehicles flying straight."""
        _, _, psi = state
        return jnp.array([self.v_a * jnp.cos(psi) - self.v_d, self.v_a * jnp.sin(psi), 0.0])

    def control_jacobian(self, state, time):
        """d f / d u_d: the defender's turn rotates its frame."""
        x, y, _ = state
        return jnp.array([[y], [-x], [-1.0]])

    def disturbance_jacobian(self, state, time):
        """d f / d u_a: the attacker's turn changes psi only."""
        return jnp.array([[0.0], [0.0], [1.0]])


def initial_values(grid, capture_radius_km: float):
    """l(x) = |(x, y)| - r_c on the grid: negative inside the capture disk."""
    return jnp.linalg.norm(grid.states[..., :2], axis=-1) - capture_radius_km
