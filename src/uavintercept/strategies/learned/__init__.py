"""Learned policies as strategies: what a policy observes (``observation``), how its actions
become headings (``actions``), the policy file (``policy``), and the strategy that plays a
file, ``learned:PATH`` (``strategy``). The environments (``envs``) compute their observations
and actions with the same functions."""

from uavintercept.strategies.learned.policy import Policy, load_policy, save_policy
from uavintercept.strategies.learned.strategy import PREFIX, LearnedStrategy, learned_factory

__all__ = ["PREFIX", "LearnedStrategy", "Policy", "learned_factory", "load_policy", "save_policy"]
