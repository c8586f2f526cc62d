"""docs/sensing.md is what the code produces (issue 26), and its verdict follows its figures."""

from __future__ import annotations

import json
from pathlib import Path

import pytest
from blas_kernels import require_the_reports_kernels

from uavintercept.experiments import sensing_report

DOCS = Path(__file__).resolve().parents[1] / "docs"


@pytest.mark.slow
def test_committed_sensing_report_is_the_codes(tmp_path):
    require_the_reports_kernels()
    recorded = json.loads((DOCS / "sensing.json").read_text())
    sensing_report.write(tmp_path)
    again = json.loads((tmp_path / "sensing.json").read_text())
    assert again == recorded, f"docs/sensing.md is stale: rerun `{recorded['command']}`"
    assert (tmp_path / "sensing.md").read_text() == (DOCS / "sensing.md").read_text()


def _row(strategy, noise=0.0, p=1.0, reach=1000.0, share=0.9, lo=0.85, hi=0.95):
    return {
        "defenders.strategy": strategy, "defenders.sensor.noise_km": noise,
        "defenders.sensor.p_detect": p, "comms.range_km": reach, "capture_share": share,
        "capture_share_lo": lo, "capture_share_hi": hi,
    }  # fmt: skip


def test_what_breaks_first_is_the_first_value_below_the_perfect_interval():
    facts = {
        "cells": [
            _row("a"),
            _row("a", noise=1.0, share=0.86, lo=0.8, hi=0.9),  # overlaps: not broken
            _row("a", noise=2.0, share=0.5, lo=0.45, hi=0.55),
            _row("a", p=0.5, share=0.7, lo=0.65, hi=0.75),
            _row("a", reach=20.0),
        ]
    }
    (line,) = sensing_report.breaks_first(facts)
    assert "p_detect 0.5 (70% captured); noise σ (km) 2 (50% captured)" in line
    assert "link range (km): at no value of the sweep" in line
