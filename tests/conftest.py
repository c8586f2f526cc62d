"""Shared fixtures: the built-in scenarios; Hypothesis's profiles.

``HYPOTHESIS_PROFILE=ci`` (``.ci/run`` sets it) draws the same examples on every run, so
that CI's verdict on a commit is the commit's; run without it, the property tests draw new
examples each time, which is how they find new cases (found ones are pinned with
``@example``).
"""

from __future__ import annotations

import os

import pytest
from hypothesis import settings

from uavintercept.config.loading import load_scenario

settings.register_profile("ci", derandomize=True)
settings.load_profile(os.environ.get("HYPOTHESIS_PROFILE", "default"))


@pytest.fixture
def fig8():
    """The seed-fig8 preset."""
    return load_scenario("seed-fig8")


@pytest.fixture
def montecarlo():
    """The seed-montecarlo preset."""
    return load_scenario("seed-montecarlo")
