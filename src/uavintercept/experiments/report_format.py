"""Number formats shared by the report's sections (NaN and None print as n/a)."""

from __future__ import annotations

import math


def sec(x: float | None, digits: int = 1) -> str:
    """Seconds: ``12.3 s``."""
    return "n/a" if x is None or not math.isfinite(x) else f"{x:.{digits}f} s"


def pct(x: float | None) -> str:
    """A share as a percentage: ``12.3%``."""
    return "n/a" if x is None or not math.isfinite(x) else f"{100 * x:.1f}%"


def km(x: float | None, digits: int = 1) -> str:
    """Kilometres: ``12.3 km``."""
    return "n/a" if x is None or not math.isfinite(x) else f"{x:.{digits}f} km"
