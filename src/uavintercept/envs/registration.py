"""The Gymnasium ids of the environments (``gymnasium.make`` / ``gymnasium.make_vec``).

``gymnasium.make("uavintercept/Intercept-v0", scenario=..., opponent=..., ...)`` takes the
keyword arguments of :class:`~uavintercept.envs.single.InterceptEnv`;
``gymnasium.make_vec(id, num_envs=B, vectorization_mode="vector_entry_point", ...)`` builds
the batched :class:`~uavintercept.envs.vector.InterceptVectorEnv` with the same arguments.
``uavintercept/Evade-v0`` is the same environment with the learner attacking.
"""

from __future__ import annotations

import gymnasium as gym

IDS = {"uavintercept/Intercept-v0": "defenders", "uavintercept/Evade-v0": "attackers"}


def register_envs() -> None:
    """Register the ids (once; a second call changes nothing)."""
    for env_id, team in IDS.items():
        if env_id in gym.registry:
            continue
        gym.register(
            id=env_id,
            entry_point="uavintercept.envs.single:InterceptEnv",
            vector_entry_point="uavintercept.envs.vector:InterceptVectorEnv",
            kwargs={"team": team},
            disable_env_checker=False,
        )
