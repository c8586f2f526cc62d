"""Strict JSON of the project's results: non-finite numbers written as null."""

from __future__ import annotations

import math


def finite(value):
    """``value`` with every non-finite float (NaN, inf) turned into None, for strict JSON."""
    if isinstance(value, float) and not math.isfinite(value):
        return None
    if isinstance(value, dict):
        return {k: finite(v) for k, v in value.items()}
    if isinstance(value, list | tuple):
        return [finite(v) for v in value]
    return value
