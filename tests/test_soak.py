"""The soak of ``benchmarks/soak.py`` on a few thousand episodes (the script runs 1e5)."""

from __future__ import annotations

import sys
from pathlib import Path

import pytest

sys.path.insert(0, str(Path(__file__).parents[1] / "benchmarks"))

from soak import PAIRINGS, soak  # noqa: E402


@pytest.mark.slow
def test_soak_finds_no_nan_nor_broken_limit():
    out = soak(episodes=3 * len(PAIRINGS) * 100, per_scenario=100, seed=1, say=lambda msg: None)
    assert out["failures"] == []
    assert out["episodes"] == 3 * len(PAIRINGS) * 100
