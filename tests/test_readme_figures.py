"""The README's table of figures is current: measured on these sources and rendered from
docs/performance.json (``benchmarks/readme_figures.py``; slow: rerunning it takes minutes, the
check itself does not, but it fails on every source edit until the figures are measured again).
"""

from __future__ import annotations

import sys
from pathlib import Path

import pytest

sys.path.insert(0, str(Path(__file__).parents[1] / "benchmarks"))

import readme_figures  # noqa: E402


@pytest.mark.slow
def test_the_readme_figures_are_the_current_codes():
    found = readme_figures.problems()
    assert not found, "rerun `python3 benchmarks/readme_figures.py`: " + "; ".join(found)


def test_the_table_renders_every_row_and_says_what_is_not_met():
    data = {
        "machine": "2 cores (x86_64)",
        "load_average": 1.0,
        "figures": {key: 1.0 for key, *_ in readme_figures.ROWS} | {"vector_env": None},
    }
    table = readme_figures.render(data)
    lines = table.splitlines()
    assert lines[0] == readme_figures.BEGIN and lines[-1] == readme_figures.END
    rows = [line for line in lines if line.startswith("| ") and "---" not in line][1:]
    assert len(rows) == len(readme_figures.ROWS)
    assert "| not measured | - |" in table  # the vector env without gymnasium
    assert "**no**" in table  # 1 agent-step/s misses its target
    text = f"before\n{readme_figures.BEGIN}\nold\n{readme_figures.END}\nafter\n"
    assert readme_figures.readme_with(table, text) == f"before\n{table}\nafter\n"


def test_the_sources_hash_follows_every_source_file(tmp_path):
    for name in ("src/uavintercept/a.py", "src/uavintercept/sub/b.py"):
        (tmp_path / name).parent.mkdir(parents=True, exist_ok=True)
        (tmp_path / name).write_text("x = 1\n")
    (tmp_path / "pyproject.toml").write_text("")
    (tmp_path / "constraints.txt").write_text("numba==0.68.1\n")
    (tmp_path / "src/uavintercept/sub/preset.toml").write_text("name = 'a'\n")
    before = readme_figures.sources_hash(tmp_path)
    (tmp_path / "src/uavintercept/sub/b.py").write_text("x = 2\n")
    assert readme_figures.sources_hash(tmp_path) != before
    edited = readme_figures.sources_hash(tmp_path)
    (tmp_path / "src/uavintercept/sub/preset.toml").write_text("name = 'b'\n")  # a preset too
    assert readme_figures.sources_hash(tmp_path) != edited
