"""docs/leaderboard.md is what the leaderboard produces (issue 27)."""

from __future__ import annotations

import json
from pathlib import Path

import pytest
from blas_kernels import require_the_reports_kernels

from uavintercept.experiments import leaderboard_report

DOCS = Path(__file__).resolve().parents[1] / "docs"


@pytest.mark.slow
def test_committed_leaderboard_is_the_codes(tmp_path):
    """A sample of the cells played again (``leaderboard_report.sample``) is the committed
    one, and the page is what the committed figures give."""
    require_the_reports_kernels()
    recorded = json.loads((DOCS / "leaderboard.json").read_text())
    stale = f"docs/leaderboard.md is stale: rerun `{leaderboard_report.COMMAND}`"
    differ = leaderboard_report.check_sample(recorded, tmp_path)
    assert not differ, f"{stale} ({'; '.join(differ)})"
    assert leaderboard_report.page(recorded) == (DOCS / "leaderboard.md").read_text(), stale


def test_the_sample_plays_every_entry_of_both_sides():
    recorded = json.loads((DOCS / "leaderboard.json").read_text())
    cells = leaderboard_report.sample(recorded)
    for side in ("defenders", "attackers"):
        rows = recorded[side]["results"]
        mine = [(e, t) for s, e, t in cells if s == side]
        assert sorted(e for e, _ in mine) == sorted({r["entry"] for r in rows})
        assert all((e, t) in {(r["entry"], r["task"]) for r in rows} for e, t in mine)
    assert len({t for _, _, t in cells}) >= 7
