"""Run directories for the replay tests (real runs, written as ``uavintercept run`` writes them)."""

from __future__ import annotations

import base64
from pathlib import Path

import numpy as np

from uavintercept.config.loading import load_scenario
from uavintercept.game.simulate import simulate
from uavintercept.run_files import write_run

TWO_ATTACKERS = {
    "name": "two-attackers",
    "attackers.count": 2,
    "attackers.start_km": [[180.0, 80.0], [120.0, 180.0]],
    "t_max_s": 450.0,
}  # a1 is tracked and evades; a2 goes unseen and breaches at 444.8 s


def write_fig8(out: Path, strategies: dict | None = None, **changes) -> Path:
    """seed-fig8 (with ``changes``; ``strategies`` as simulate's ``defenders``/``attacker``),
    one episode, written to ``out``."""
    scenario = load_scenario("seed-fig8").replace(**changes)
    write_run(simulate(scenario, **(strategies or {})), out, snapshot=False)
    return out


def write_two_attackers(out: Path) -> Path:
    """seed-fig8 with a second attacker (``TWO_ATTACKERS``)."""
    return write_fig8(out, **TWO_ATTACKERS)


def unpack(packed: dict) -> np.ndarray:
    """An array as the replay page packs it (``viz.replay.episode.pack``), back in NumPy."""
    dtype = {"f8": "<f8", "f4": "<f4", "i4": "<i4", "i2": "<i2", "i1": "i1", "u1": "u1"}
    raw = np.frombuffer(base64.b64decode(packed["b64"]), dtype=dtype[packed["dtype"]])
    return raw.reshape(packed["shape"])
