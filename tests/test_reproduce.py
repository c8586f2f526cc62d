"""`reproduce` end to end on a few episodes: the report is complete and its numbers are read
from the results tables."""

from __future__ import annotations

import json

import numpy as np
import pandas as pd
import pytest
from typer.testing import CliRunner

from uavintercept.cli import app


@pytest.fixture(scope="module")
def report(tmp_path_factory):
    root = tmp_path_factory.mktemp("rep")
    res = CliRunner().invoke(
        app,
        [
            "reproduce",
            "--episodes",
            "6",
            "--out",
            str(root / "docs"),
            "--work",
            str(root / "work"),
            "--variants",
            "base,rc-3",
        ],
    )
    assert res.exit_code == 0, res.output
    return root


def test_report_is_complete(report):
    docs = report / "docs"
    text = (docs / "reproduction.md").read_text()
    for heading in (
        "## 1. The Fig. 8 case",
        "## 2. Protocol P1",
        "## 3. Calibration",
        "**Verdict.**",
        "uavintercept reproduce --episodes 6",
    ):
        assert heading in text
    for fig in ("fig8-panels.png", "delta-t.png"):
        assert (docs / "figures" / fig).stat().st_size > 10_000
        assert f"figures/{fig}" in text
    assert "| base |" in text and "| rc-3 |" in text
    replay = (docs / "fig8-replay.html").read_text()
    assert replay.startswith("<!DOCTYPE html>") and "seed-fig8" in replay


def test_numbers_come_from_the_tables(report):
    text = (report / "docs" / "reproduction.md").read_text()
    pairs = pd.read_parquet(report / "work" / "montecarlo" / "pairs.parquet")
    both = (pairs.outcome_evasion == "captured") & (pairs.outcome_no_evasion == "captured")
    delta = (pairs.end_time_s_evasion - pairs.end_time_s_no_evasion)[both].to_numpy()
    assert f"| pairs captured in both arms | — | {both.sum()} |" in text
    assert len(delta) > 0  # (6 pairs of seed-montecarlo: some are captured in both arms)
    assert f"{100 * (delta > 0).mean():.1f}%" in text
    assert f"{delta.max():.2f} s" in text
    assert f"{np.median(delta):.2f} s" in text
    breach = (pairs.outcome_evasion == "breached").mean()
    assert f"{100 * breach:.1f}%" in text
    facts = json.loads((report / "docs" / "reproduction.json").read_text())
    f8 = facts["fig8"]
    assert f"{f8['engagement_time_s']:.1f} s" in text
    assert f"{100 * f8['engagement_time_s'] / f8['end_time_s']:.1f}%" in text


def test_unknown_variant_is_one_clear_line(tmp_path):
    res = CliRunner().invoke(
        app, ["reproduce", "--episodes", "1", "--out", str(tmp_path), "--variants", "nope"]
    )
    assert res.exit_code == 2 and "unknown ['nope']" in res.output


def test_calibrated_preset_is_the_joint_calibrations_best():
    from pathlib import Path

    from uavintercept.config.loading import load_scenario

    data = json.loads((Path(__file__).parents[1] / "docs" / "calibration.json").read_text())
    changes = data["preset"]["changes"]
    expected = load_scenario(data["scenario"]).replace(name="seed-calibrated", **changes)
    assert load_scenario("seed-calibrated") == expected
    assert data["best"][0]["changes"].items() <= changes.items()


@pytest.mark.slow  # quick cover: test_experiment's test_refuses_other_experiment_unless_forced
def test_force_redoes_experiments_run_with_other_settings(tmp_path):
    def run(episodes: int, *extra: str):
        args = ["reproduce", "--episodes", str(episodes), "--out", str(tmp_path / "docs")]
        args += ["--work", str(tmp_path / "work"), "--variants", "base", *extra]
        return CliRunner().invoke(app, args)

    first = run(2)
    assert first.exit_code == 0, first.output
    refused = run(3)
    assert refused.exit_code == 2 and "--force" in refused.output
    forced = run(3, "--force")
    assert forced.exit_code == 0, forced.output
    pairs = pd.read_parquet(tmp_path / "work" / "montecarlo" / "pairs.parquet")
    assert len(pairs) == 3
