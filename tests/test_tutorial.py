"""The tutorial notebook runs from top to bottom (issue 29), and its stored outputs are current.

``examples/tutorial.ipynb`` is committed executed, with its figures, so the documentation site
renders them (mkdocs-jupyter, ``execute: false``). The slow test executes it with nbclient in a
fresh kernel (sweep and rl extras, a real Dask LocalCluster) and checks that every cell ran
without an error and that each plotting cell drew its figure. With
``UAVINTERCEPT_UPDATE_TUTORIAL=1`` it writes the executed notebook back over the committed
one, which is how the stored outputs are made:

    UAVINTERCEPT_UPDATE_TUTORIAL=1 python3 -m pytest -m slow tests/test_tutorial.py

The quick tests check the committed file without running it.
"""

from __future__ import annotations

import os
import time
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]
NOTEBOOK = ROOT / "examples" / "tutorial.ipynb"
LIMIT_S = 240  # the issue's bound for the whole notebook on this project's machine

nbformat = pytest.importorskip("nbformat")


def _figures(cell) -> int:
    return sum("image/png" in out.get("data", {}) for out in cell.get("outputs", []))


def _plots(cell) -> bool:
    return "plt.show()" in cell.source


def test_the_committed_notebook_is_executed_with_its_figures():
    nb = nbformat.read(NOTEBOOK, as_version=4)
    nbformat.validate(nb)
    code = [c for c in nb.cells if c.cell_type == "code"]
    assert code and all(c.execution_count for c in code), "store the notebook executed"
    numbers = [c.execution_count for c in code]
    assert numbers == list(range(1, len(code) + 1)), "executed from top to bottom, once"
    for cell in code:
        assert not [o for o in cell.outputs if o.output_type == "error"], cell.source[:80]
        if _plots(cell):
            assert _figures(cell) == 1, f"a plotting cell without its figure: {cell.source[:80]}"
    assert sum(_figures(c) for c in code) >= 5


def test_the_notebook_does_what_the_issue_lists():
    source = "\n".join(c.source for c in nbformat.read(NOTEBOOK, as_version=4).cells)
    for step in (
        "load_scenario(",
        "simulate(",
        "class ChaseNearest(StrategyBase)",
        "run_sweep(",
        'gym.make("uavintercept/Intercept-v0"',
        "env.step(",
        "env.render()",  # a figure module, then an inline figure (no backend switched)
    ):
        assert step in source, step


@pytest.mark.slow
def test_the_tutorial_runs_from_top_to_bottom(tmp_path):
    nbclient = pytest.importorskip("nbclient")
    pytest.importorskip("ipykernel")
    pytest.importorskip("gymnasium")
    pytest.importorskip("distributed")
    nb = nbformat.read(NOTEBOOK, as_version=4)
    path = os.pathsep.join([str(ROOT / "src"), os.environ.get("PYTHONPATH", "")])
    env = {**os.environ, "PYTHONPATH": path.strip(os.pathsep)}  # the kernel: this checkout's
    client = nbclient.NotebookClient(
        nb, timeout=LIMIT_S, kernel_name="python3", resources={"metadata": {"path": tmp_path}}
    )
    began = time.perf_counter()
    client.execute(env=env)  # raises CellExecutionError, naming the cell, if any cell fails
    took = time.perf_counter() - began
    code = [c for c in nb.cells if c.cell_type == "code"]
    for cell in code:
        if _plots(cell):
            assert _figures(cell) == 1, f"no figure from: {cell.source[:80]}"
    assert took < LIMIT_S, f"the tutorial took {took:.0f} s"
    print(f"tutorial executed in {took:.1f} s")
    if os.environ.get("UAVINTERCEPT_UPDATE_TUTORIAL") == "1":
        nbformat.write(nb, NOTEBOOK)
