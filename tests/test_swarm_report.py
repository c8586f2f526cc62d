"""docs/swarms.md is what the code produces (issue 25), and its sentences follow its figures."""

from __future__ import annotations

import json
from pathlib import Path

import pytest
from blas_kernels import require_the_reports_kernels

from uavintercept.experiments import swarm_report, swarm_verdict

DOCS = Path(__file__).resolve().parents[1] / "docs"


@pytest.mark.slow
def test_committed_swarm_report_is_the_codes():
    """A sample of the cells played again (``swarm_report.sample``) is the committed one, and
    the page is what the committed figures give."""
    require_the_reports_kernels()
    recorded = json.loads((DOCS / "swarms.json").read_text())
    stale = f"docs/swarms.md is stale: rerun `{recorded['command']} --out docs`"
    assert recorded["command"] == f"{swarm_report.COMMAND} --episodes {recorded['episodes']}"
    differ = swarm_report.check_sample(recorded)
    assert not differ, f"{stale} ({'; '.join(differ)})"
    page = swarm_report.render(swarm_report.ordered(recorded["cells"]), recorded["episodes"])
    assert page == (DOCS / "swarms.md").read_text(), stale


def test_the_sample_meets_every_method_with_both_attackers_each_in_every_layout():
    cells = swarm_report.sample()
    assert len(cells) == len(set(cells)) == 8
    assert {(a, m) for _, a, m in cells} == {
        (a, m) for a in swarm_report.ATTACKERS for m in swarm_report.METHODS
    }
    for attacker in swarm_report.ATTACKERS:
        assert sorted(n for n, a, _ in cells if a == attacker) == sorted(swarm_report.layouts())


def _cell(breached, ci, alone, paired=0.9, median=500.0, predicted=None, captured=None):
    c = {
        "breached_mean": breached,
        "breached_ci95": list(ci),
        "captured_mean": 4.0 - breached if captured is None else captured,
        "median_interception_s": median,
        "attackers": 4,
        "alone": alone,
        "paired": paired,
    }
    if predicted is not None:
        c["predicted_at_detection"], c["predicted_max"] = 1.0, predicted
    return c


def test_the_verdict_and_the_reasons_follow_the_figures():
    cells = {
        "roles": _cell(1.0, (0.8, 1.2), 0.0),
        "nearest": _cell(2.0, (1.8, 2.2), 0.1, median=400.0, predicted=2.0),
        "hungarian": _cell(1.1, (0.9, 1.3), 0.01, median=600.0, predicted=3.0),
        "matching": _cell(3.0, (2.8, 3.2), 0.2, predicted=3.9),
    }
    facts = {"a": {"vo-evasion": cells, "saturation": cells}}
    verdict = swarm_verdict.verdict(facts)
    assert verdict[0].startswith("- `a` against `vo-evasion`: `roles` breaches least (1.00 of 4)")
    assert "within the intervals of `hungarian`" in verdict[0] and "`matching` most" in verdict[0]
    why = "\n".join(swarm_verdict.why(facts))
    assert "gives attackers up" in why and "20% of its steps" in why  # matching alone > hungarian
    assert "above the number captured in `a` against `vo-evasion`" in why  # 3.9 > 1.0 + 0.5
    assert "travel decides" not in why  # nearest breaches more than hungarian here
    assert "the roles hold" in why
    cells["matching"]["alone"] = 0.0  # no longer true: the sentence goes
    assert "gives attackers up" not in "\n".join(swarm_verdict.why(facts))
