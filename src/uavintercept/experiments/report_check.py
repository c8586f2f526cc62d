"""Is a reproduction report the code's? Rerun it with the settings it records and compare.

``uavintercept reproduce`` writes ``reproduction.md`` and ``reproduction.json``, whose
``settings`` are the arguments it was given (a report written before ``settings`` existed is
read from its ``episodes``, ``calibration_episodes`` and variant names). :func:`regenerate`
runs ``reproduce`` again with them into another directory, and :func:`differences` lists what
differs: every fact of the JSON (numbers to a relative 1e-9) and the Markdown, line by line.
``tests/test_report_is_current.py`` uses them on the committed ``docs/``.
"""

from __future__ import annotations

import difflib
import json
import math
from pathlib import Path

REL_TOL = 1e-9  # facts are recomputed bit for bit on one machine; this only forgives printing
MAX_LINES = 12  # differences listed at most (the rest are counted)


def recorded_settings(directory: Path) -> dict:
    """The ``reproduce`` arguments recorded in ``directory/reproduction.json``."""
    facts = json.loads((Path(directory) / "reproduction.json").read_text())
    if "settings" in facts:
        return dict(facts["settings"])
    names = [v["name"] for v in facts["variants"]]
    from uavintercept.experiments.variants import VARIANTS

    every = names == [v.name for v in VARIANTS]
    cal = facts["calibration_episodes"]
    return {
        "episodes": facts["episodes"],
        "variants": None if every else names,
        "calibration_episodes": None if cal == facts["episodes"] else cal,
    }


def regenerate(directory: Path, out: Path, work: Path) -> Path:
    """Rerun ``reproduce`` with ``directory``'s recorded settings into ``out`` (tables in
    ``work``), reading the joint calibration's data from ``directory/calibration.json`` when
    it has one (as the committed report does); returns the new report's path."""
    from uavintercept.experiments.reproduce import reproduce

    cal = Path(directory) / "calibration.json"
    return reproduce(
        **recorded_settings(directory),
        out=Path(out),
        work=Path(work),
        calibration=cal if cal.exists() else None,
    )


def differences(committed: Path, fresh: Path) -> list[str]:
    """What differs between two report directories: JSON facts first, then Markdown lines.

    Returns:
        One line per difference (``montecarlo.n_both_captured: 113 committed, 115 now``),
        empty when the reports agree.
    """
    committed, fresh = Path(committed), Path(fresh)
    found: list[str] = []
    old = json.loads((committed / "reproduction.json").read_text())
    new = json.loads((fresh / "reproduction.json").read_text())
    _compare(old, new, "", found)
    old_md = (committed / "reproduction.md").read_text().splitlines()
    new_md = (fresh / "reproduction.md").read_text().splitlines()
    for line in difflib.unified_diff(old_md, new_md, "committed", "now", n=0, lineterm=""):
        if line.startswith(("-", "+")) and not line.startswith(("---", "+++")):
            found.append(f"reproduction.md: {line}")
    if len(found) > MAX_LINES:
        found = found[:MAX_LINES] + [f"... and {len(found) - MAX_LINES} more"]
    return found


def _compare(old, new, where: str, found: list[str]) -> None:
    if isinstance(old, dict) and isinstance(new, dict):
        for key in sorted(set(old) | set(new), key=str):
            path = f"{where}.{key}" if where else str(key)
            if key not in new:
                found.append(f"{path}: in the committed report only")
            elif key not in old:
                found.append(f"{path}: new in the code's report")
            else:
                _compare(old[key], new[key], path, found)
    elif isinstance(old, list) and isinstance(new, list):
        if len(old) != len(new):
            found.append(f"{where}: {len(old)} values committed, {len(new)} now")
            return
        for n, (a, b) in enumerate(zip(old, new, strict=True)):
            _compare(a, b, f"{where}[{n}]", found)
    elif _number(old) and _number(new):
        if not (old == new or math.isclose(old, new, rel_tol=REL_TOL)):
            found.append(f"{where}: {old} committed, {new} now")
    elif old != new:
        found.append(f"{where}: {old!r} committed, {new!r} now")


def _number(x) -> bool:
    return isinstance(x, int | float) and not isinstance(x, bool)
