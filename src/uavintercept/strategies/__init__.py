"""Strategies: the interface (``base``), the name table and plug-ins (``registry``), and the
built-in strategies, each a thin adapter over the rules of ``uavintercept.rules``."""

from uavintercept.strategies.registry import (
    StrategyInfo,
    build_strategy,
    known_strategies,
    name_of,
    register_strategy,
    strategy_info,
)

__all__ = [
    "StrategyInfo",
    "build_strategy",
    "known_strategies",
    "name_of",
    "register_strategy",
    "strategy_info",
]
