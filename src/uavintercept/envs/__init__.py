"""Learning environments over the game (``docs/environments.md``).

- :class:`InterceptEnv`: Gymnasium ``Env``, a learner plays one team against a strategy;
- :class:`InterceptParallelEnv`: PettingZoo ``ParallelEnv``, one agent per defender and per
  attacker of the learning team(s);
- :class:`InterceptVectorEnv`: Gymnasium ``VectorEnv``, B episodes stepped together by the
  batch kernels, with autoreset.

Importing this package registers the Gymnasium ids ``uavintercept/Intercept-v0`` (the
learner defends) and ``uavintercept/Evade-v0`` (the learner attacks), for ``gymnasium.make``
and ``gymnasium.make_vec``. It needs the ``rl`` extra: ``pip install "uavintercept[rl]"``.
"""

from __future__ import annotations

try:
    import gymnasium  # noqa: F401
except ImportError as err:  # pragma: no cover - depends on the installation
    raise ImportError(
        "uavintercept.envs needs Gymnasium and PettingZoo: pip install 'uavintercept[rl]'"
    ) from err

from uavintercept.envs.registration import IDS, register_envs
from uavintercept.envs.rewards import DefaultReward, StepEvents
from uavintercept.envs.single import InterceptEnv
from uavintercept.envs.vector import InterceptVectorEnv

__all__ = [
    "IDS",
    "DefaultReward",
    "InterceptEnv",
    "InterceptParallelEnv",
    "InterceptVectorEnv",
    "StepEvents",
    "register_envs",
]


def __getattr__(name: str):
    if name == "InterceptParallelEnv":  # (PettingZoo is imported only when asked for)
        from uavintercept.envs.parallel import InterceptParallelEnv

        return InterceptParallelEnv
    raise AttributeError(f"module 'uavintercept.envs' has no attribute {name!r}")


register_envs()
