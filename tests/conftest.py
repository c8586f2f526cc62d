"""Shared fixtures: the built-in scenarios."""

from __future__ import annotations

import pytest

from uavintercept.config.loading import load_scenario


@pytest.fixture
def fig8():
    """The seed-fig8 preset."""
    return load_scenario("seed-fig8")


@pytest.fixture
def montecarlo():
    """The seed-montecarlo preset."""
    return load_scenario("seed-montecarlo")
