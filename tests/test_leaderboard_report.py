"""docs/leaderboard.md is what the leaderboard produces (issue 27)."""

from __future__ import annotations

import json
from pathlib import Path

import pytest

from uavintercept.experiments import leaderboard_report

DOCS = Path(__file__).resolve().parents[1] / "docs"


@pytest.mark.slow
def test_committed_leaderboard_is_the_codes(tmp_path):
    recorded = json.loads((DOCS / "leaderboard.json").read_text())
    leaderboard_report.write(tmp_path)
    again = json.loads((tmp_path / "leaderboard.json").read_text())
    assert again == recorded, f"docs/leaderboard.md is stale: rerun `{leaderboard_report.COMMAND}`"
    assert (tmp_path / "leaderboard.md").read_text() == (DOCS / "leaderboard.md").read_text()
