"""The hj strategies' names, for the strategy table (``strategies.registry``).

They are named like the built-in strategies wherever the package is installed; whether they
can play depends on the extra: ``origin`` says so in ``uavintercept strategies``, and building
one without the extra fails with one line naming ``pip install "uavintercept[hj]"``. Nothing
here imports JAX.
"""

from __future__ import annotations

from typing import Any

from uavintercept.hj import INSTALL_HINT
from uavintercept.hj.spec import extra_installed


def origin() -> str:
    """Where the hj strategies come from, and whether their extra is installed."""
    return "built-in (extra hj)" if extra_installed() else f"needs the hj extra: {INSTALL_HINT}"


def extra_strategies() -> list[tuple[str, str, str, Any]]:
    """(name, team, summary, factory) of each hj strategy."""
    from uavintercept.hj.finisher import HJVoronoiDefense
    from uavintercept.hj.strategies import HJEvasion, HJPursuit

    return [
        ("hj-pursuit", "defenders", "search, then each defender plays the optimal 1v1 pursuit "
         "of a solved Hamilton-Jacobi game", HJPursuit),
        ("hj-voronoi", "defenders", "voronoi-defense; a defender holding the attacker in its "
         "HJ capture set finishes it with the optimal pursuit", HJVoronoiDefense),
        ("hj-evasion", "attackers", "fly at the protected area; evade optimally near a known "
         "defender's HJ capture set", HJEvasion),
    ]  # fmt: skip
