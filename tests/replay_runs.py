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


SENSING = {
    "t_max_s": 300.0,
    "comms.range_km": 40.0,
    "tracking.filter": "kalman",
    "defenders.sensor.noise_km": 0.5,
}  # seed-montecarlo, seed 3: first detection at 169 s; from about 203 s to 243 s the defenders
# are two groups out of range of each other, and the pictures of the two groups differ
PICTURE_KEYS = ("track_known", "track_pos", "track_cov")  # each defender's picture, SPEC 12.4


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


def write_sensing(out: Path) -> Path:
    """seed-montecarlo with noisy Kalman tracks and 40 km links (``SENSING``), one episode."""
    scenario = load_scenario("seed-montecarlo").replace(**SENSING)
    write_run(simulate(scenario, episodes=1, seed=3), out, snapshot=False)
    return out


def write_without_pictures(out: Path, **changes) -> Path:
    """seed-fig8 (with ``changes``) as a run recorded before the pictures were: no
    ``PICTURE_KEYS`` in its trajectories."""
    results = simulate(load_scenario("seed-fig8").replace(**changes))
    for key in PICTURE_KEYS:
        del results.trajectories.data[key]
    write_run(results, out, snapshot=False)
    return out
