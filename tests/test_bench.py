"""``benchmarks/throughput.py``'s measurements and table (figures are not asserted: only what they
count and how they are reported). Slow: the benchmark's own baselines and proxies compile
kernels that nothing else uses."""

from __future__ import annotations

import sys
from pathlib import Path

sys.path.insert(0, str(Path(__file__).parents[1] / "benchmarks"))

import pytest  # noqa: E402
from throughput import format_table, measure_simulate, run_bench  # noqa: E402

pytestmark = pytest.mark.slow


def test_fused_and_loop_rows_count_the_same_agent_steps():
    fused = measure_simulate("seed-montecarlo", episodes=4, repeats=1)
    loop = measure_simulate("seed-montecarlo", episodes=4, repeats=1, fuse=False)
    assert fused["agent_steps"] == loop["agent_steps"] > 0


def test_table_has_every_row_and_the_targets():
    rows = run_bench(episodes=4, repeats=1, include_vmas=False)
    names = [r.name for r in rows]
    assert names[0] == "full stack (seed-montecarlo)"
    assert "full stack, Python step loop" in names
    proxy = next(r for r in rows if r.name.startswith("limit proxy"))
    assert proxy.ratio == 1.0
    for r in rows:
        assert r.agent_steps_per_s > 0 and r.wall_s > 0
        assert abs(r.ratio - r.agent_steps_per_s / proxy.agent_steps_per_s) < 1e-12
    table = format_table(rows)
    assert "target >= 0.3" in table and "target >= 1e+07" in table  # (issue 24: 0.3)
    assert "B = 4, median of 1" in table
