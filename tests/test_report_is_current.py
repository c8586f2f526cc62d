"""The committed docs/reproduction.md is what the code produces (issue 13, item 4).

The slow test reruns ``uavintercept reproduce`` with the settings recorded in
docs/reproduction.json (330 pairs and eleven variants: about a minute with a warm Numba cache)
and fails on any fact or line that differs. The quick tests check the same machinery on a
small report: a rerun agrees with itself, and a changed number or line is caught.
"""

from __future__ import annotations

import json
import shutil
from pathlib import Path

import pytest
from blas_kernels import require_the_reports_kernels

from uavintercept.experiments.report_check import differences, recorded_settings, regenerate
from uavintercept.experiments.reproduce import reproduce

DOCS = Path(__file__).resolve().parents[1] / "docs"


@pytest.mark.slow
def test_committed_report_is_the_codes(tmp_path):
    require_the_reports_kernels()
    regenerate(DOCS, tmp_path / "docs", tmp_path / "work")
    found = differences(DOCS, tmp_path / "docs")
    command = json.loads((DOCS / "reproduction.json").read_text())["command"]
    assert not found, (
        "docs/reproduction.md is not what the code produces; regenerate it with "
        f"`{command}`:\n" + "\n".join(found)
    )


@pytest.fixture(scope="module")
def small(tmp_path_factory):
    root = tmp_path_factory.mktemp("small")
    reproduce(
        episodes=3, variants=["base"], calibration_episodes=2, out=root / "a", work=root / "wa"
    )
    return root


def test_a_rerun_with_the_recorded_settings_agrees(small, tmp_path):
    assert recorded_settings(small / "a") == {
        "episodes": 3,
        "variants": ["base"],
        "calibration_episodes": 2,
    }
    regenerate(small / "a", tmp_path / "b", tmp_path / "wb")
    assert differences(small / "a", tmp_path / "b") == []


def test_a_changed_number_or_line_is_caught(small, tmp_path):
    changed = tmp_path / "changed"
    shutil.copytree(small / "a", changed)
    facts = json.loads((changed / "reproduction.json").read_text())
    facts["montecarlo"]["n_both_captured"] += 1
    facts["fig8"]["end_time_s"] *= 1 + 1e-6
    (changed / "reproduction.json").write_text(json.dumps(facts))
    text = (changed / "reproduction.md").read_text()
    (changed / "reproduction.md").write_text(text.replace("## 2. Protocol P1", "## 2. Protocol"))
    found = differences(changed, small / "a")
    assert any(f.startswith("montecarlo.n_both_captured: ") for f in found), found
    assert any(f.startswith("fig8.end_time_s: ") for f in found), found
    assert any(f.startswith("reproduction.md: -## 2. Protocol:") for f in found), found


def test_settings_of_a_report_written_before_they_were_recorded(small, tmp_path):
    old = tmp_path / "old"
    shutil.copytree(small / "a", old)
    facts = json.loads((old / "reproduction.json").read_text())
    del facts["settings"]
    (old / "reproduction.json").write_text(json.dumps(facts))
    assert recorded_settings(old) == recorded_settings(small / "a")
    assert recorded_settings(DOCS)["episodes"] == 330  # (the committed report's)


def test_the_report_says_why_an_outcome_table_can_be_symmetric(small):
    text = (small / "a" / "reproduction.md").read_text()
    table = json.loads((small / "a" / "reproduction.json").read_text())["montecarlo"][
        "outcome_table"
    ]
    lost = sum(v for c, v in table["captured"].items() if c != "captured")
    won = sum(row["captured"] for r, row in table.items() if r != "captured")
    cap_none = sum(table["captured"].values())
    cap_evasion = sum(row["captured"] for row in table.values())
    assert lost - won == cap_none - cap_evasion  # the identity the sentence states
    assert f"{lost} − {won} = {cap_none} − {cap_evasion}" in text
    assert "Equal capture rates therefore force the two off-diagonal counts" in text
