"""Launches (SPEC 11.1): an attacker is not in play before its launch time.

Until then it does not move, is no Voronoi generator, cannot be seen, captured or breach,
and no strategy sees it (it is inactive, ``TeamState.active``, with its log still RUNNING);
at the first step with t >= its launch time it enters at its start position and heading.
An episode whose launched attackers have all left the game but that still has attackers
to launch is not over (``rules.capture.resolve``).
"""

from __future__ import annotations

import numpy as np

from uavintercept.compile.jit import kernel
from uavintercept.state import Outcome

RUNNING = int(Outcome.RUNNING)


def launched_at_start(launch_s: np.ndarray, time_tol: float) -> np.ndarray:
    """(M,) bool: the attackers in play at t = 0 (launch times ``launch_s`` (M,) s)."""
    return launch_s <= time_tol


@kernel
def launch_episode(b: int, world) -> None:
    """Episode ``b``'s attackers whose launch time has come enter play (in place)."""
    a, log, game = world.state.attackers, world.log, world.game
    t = world.state.time_s[b]
    for j in range(a.active.shape[1]):
        due = t >= game.launch_s[j] - game.time_tol
        if due and not a.active[b, j] and log.outcome[b, j] == RUNNING:
            a.active[b, j] = True
