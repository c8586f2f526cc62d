"""Sweeps: the file format, the design, tasks and resume, the tables and figures.

Quick tests run in this process (``workers=1``) or on a threaded ``LocalCluster`` (a real
Dask scheduler and workers, without starting processes); ``test_sweep_cluster.py`` has the
process-based clusters and the kill tests (slow).
"""

from __future__ import annotations

import json
import logging
import subprocess
import sys
from pathlib import Path

import numpy as np
import pandas as pd
import pytest
from typer.testing import CliRunner

from uavintercept import load_scenario, run_sweep, simulate
from uavintercept.cli import app
from uavintercept.experiments.stats import paired_statistics
from uavintercept.experiments.sweep import SweepError, load_design, parse_sweep
from uavintercept.experiments.sweep.design import cell_seed
from uavintercept.records.output import OutputError
from uavintercept.run_files import write_run

runner = CliRunner()

GRID = """
[sweep]
scenario = "seed-montecarlo"
episodes = 5
seed = 7
block = 2
set = {{ t_max_s = 700.0 }}
{extra}
[[sweep.axis]]
key = "defenders.max_turn_rate_deg_s"
values = [5, 25]

[[sweep.axis]]
key = "capture_radius_km"
linspace = [1.0, 3.0, 2]
"""


def write(tmp_path, text: str, name: str = "s.toml"):
    path = tmp_path / name
    path.write_text(text)
    return path


@pytest.fixture
def grid_file(tmp_path):
    return write(tmp_path, GRID.format(extra=""))


def test_cells_are_the_product_with_seeds_from_their_values(grid_file):
    design, _ = load_design(grid_file)
    values = [c.values for c in design.cells]
    assert values == [
        {"defenders.max_turn_rate_deg_s": 5, "capture_radius_km": 1.0},
        {"defenders.max_turn_rate_deg_s": 5, "capture_radius_km": 3.0},
        {"defenders.max_turn_rate_deg_s": 25, "capture_radius_km": 1.0},
        {"defenders.max_turn_rate_deg_s": 25, "capture_radius_km": 3.0},
    ]
    sc = dict(design.cells[3].arms)["run"]
    assert sc.defenders.max_turn_rate_deg_s == 25 and sc.capture_radius_km == 3.0
    assert sc.t_max_s == 700.0  # sweep.set applies to every cell
    # the seed depends on the sweep's seed and the cell's values, not its place
    assert design.cells[1].seed == cell_seed(7, values[1]) != cell_seed(8, values[1])
    assert len({c.seed for c in design.cells}) == 4


def test_zip_logspace_and_samples():
    sw = parse_sweep(
        """
[sweep]
scenario = "seed-montecarlo"
episodes = 1
[[sweep.axis]]
key = "defenders.max_turn_rate_deg_s"
values = [5.0, 25.0]
zip = "agile"
[[sweep.axis]]
key = "attackers.max_turn_rate_deg_s"
logspace = [5.0, 25.0, 2]
zip = "agile"
[sweep.sample]
method = "latin-hypercube"
count = 8
seed = 3
[[sweep.sample.axis]]
key = "capture_radius_km"
range = [0.5, 4.0]
scale = "log"
[[sweep.sample.axis]]
key = "defenders.count"
range = [2, 6]
integer = true
"""
    ).sweep
    from uavintercept.experiments.sweep.design import grid_points, sample_points

    assert grid_points(sw) == [
        {"defenders.max_turn_rate_deg_s": 5.0, "attackers.max_turn_rate_deg_s": 5.0},
        {"defenders.max_turn_rate_deg_s": 25.0, "attackers.max_turn_rate_deg_s": 25.0},
    ]
    pts = sample_points(sw)
    assert pts == sample_points(sw) and len(pts) == 8  # the same draw every time
    radii = np.array([p["capture_radius_km"] for p in pts])
    assert ((radii >= 0.5) & (radii < 4.0)).all()
    # a Latin hypercube puts one point in each of 8 equal bins (here of log radius)
    bins = np.floor(np.log(radii / 0.5) / np.log(8.0) * 8).astype(int)
    assert sorted(bins) == list(range(8))
    counts = [p["defenders.count"] for p in pts]
    assert all(isinstance(c, int) and 2 <= c <= 6 for c in counts)
    for method in ("sobol", "random"):
        other = sw.sample.model_copy(update={"method": method})
        u = other.unit_points()
        assert u.shape == (8, 2) and ((u >= 0) & (u < 1)).all()


@pytest.mark.parametrize(
    ("extra", "message"),
    [
        ("colour = 1", "unknown key 'sweep.colour'"),
        ("episodes = 0", "sweep.episodes: Input should be greater than or equal to 1 (got 0)"),
        ('paired = "speed"', "sweep.paired: unknown design 'speed'; choose from evasion"),
    ],
)
def test_bad_sweep_file_is_one_line_naming_the_field(tmp_path, extra, message):
    text = GRID.format(extra="").replace("[sweep]\n", f"[sweep]\n{extra}\n", 1)
    if extra.startswith("episodes"):
        text = text.replace("episodes = 5\n", "")
    path = write(tmp_path, text)
    res = runner.invoke(app, ["sweep", str(path), "--out", str(tmp_path / "o")])
    assert res.exit_code == 2
    lines = res.stderr.strip().splitlines()
    assert len(lines) == 1 and lines[0].startswith(f"error: {path}: "), res.stderr
    assert message in lines[0]
    assert not (tmp_path / "o").exists()


@pytest.mark.parametrize(
    ("axis", "message"),
    [
        (
            'key = "defenders.max_turn_rat"\nvalues = [1]',
            "'defenders.max_turn_rat' is not a scenario key",
        ),
        (
            'key = "x"\nvalues = [1]\nlinspace = [1, 2, 3]',
            "exactly one of values, linspace, logspace",
        ),
        ('key = "capture_radius_km"\nvalues = [2.0, 6.0]', "cell 1 ("),
        ('key = "attacker_start.x_km"\nvalues = [1.0]', "sweep both x_km and y_km"),
    ],
)
def test_bad_axis_or_invalid_cell_is_refused_before_running(tmp_path, axis, message):
    text = GRID.format(extra="").replace(
        'key = "capture_radius_km"\nlinspace = [1.0, 3.0, 2]', axis
    )
    path = write(tmp_path, text)
    with pytest.raises(SweepError, match="^" + str(path)) as err:
        run_sweep(path, out=tmp_path / "o", workers=1)
    assert message in str(err.value)
    assert "\n" not in str(err.value)
    if message.startswith("cell"):  # the cell's values and the field
        assert "capture_radius_km = 6.0" in str(err.value)
        assert "threat_radius_km = 5.0 must be larger than capture_radius_km" in str(err.value)
    assert not (tmp_path / "o").exists()


def test_tasks_equal_simulate_of_the_whole_cell(grid_file, tmp_path):
    res = run_sweep(grid_file, out=tmp_path / "o", workers=1, figures=False)
    episodes = res.episodes()
    assert len(episodes) == 4 * 5 and res.tasks_run == 4 * 3
    cell = res.design.cells[2]
    whole = simulate(dict(cell.arms)["run"], episodes=5, seed=cell.seed, record=0).episodes
    mine = episodes[episodes.cell == 2].drop(columns=["cell", "arm"]).reset_index(drop=True)
    pd.testing.assert_frame_equal(mine, whole)
    row = res.cells.set_index("cell").loc[2]
    captured = (whole.outcome == "captured").sum()
    assert row["episodes"] == 5 and row["capture_share"] == captured / 5
    assert row["capture_share_lo"] <= row["capture_share"] <= row["capture_share_hi"]
    times = whole.end_time_s[whole.outcome == "captured"]
    if len(times):
        assert row["interception_time_median_s"] == np.median(times)
    # cut into tasks of another size: the same tables
    other = run_sweep(
        write(tmp_path, grid_file.read_text().replace("block = 2", "block = 5"), "b.toml"),
        out=tmp_path / "b",
        workers=1,
        figures=False,
    )
    pd.testing.assert_frame_equal(other.cells, res.cells)


def test_interrupted_sweep_resumes_skipping_finished_tasks(grid_file, tmp_path):
    whole = run_sweep(grid_file, out=tmp_path / "whole", workers=1, figures=False)

    def stop_after_three(p):
        if p.tasks_done == 3:
            raise KeyboardInterrupt

    out = tmp_path / "part"
    with pytest.raises(KeyboardInterrupt):
        run_sweep(grid_file, out=out, workers=1, on_progress=stop_after_three)
    files = sorted(p.relative_to(out).as_posix() for p in out.rglob("*.parquet"))
    assert files == [
        "episodes/cell=0/run-000000.parquet",
        "episodes/cell=0/run-000002.parquet",
        "episodes/cell=0/run-000004.parquet",
    ]
    stamps = {p: p.stat().st_mtime_ns for p in out.rglob("*.parquet")}
    seen = []
    resumed = run_sweep(grid_file, out=out, workers=1, figures=False, on_progress=seen.append)
    assert (resumed.tasks_skipped, resumed.tasks_run) == (3, 9)
    assert seen[0].tasks_done == 3 and seen[-1].tasks_done == 12
    assert seen[-1].episodes_done == seen[-1].episodes_total == 20
    assert {p: p.stat().st_mtime_ns for p in stamps} == stamps
    pd.testing.assert_frame_equal(resumed.cells, whole.cells)
    pd.testing.assert_frame_equal(resumed.episodes(), whole.episodes())
    again = run_sweep(grid_file, out=out, workers=1, figures=False)  # all done: nothing runs
    assert again.tasks_run == 0
    pd.testing.assert_frame_equal(again.cells, whole.cells)


def test_directory_of_another_sweep_or_a_run_is_refused(grid_file, tmp_path):
    out = tmp_path / "o"
    run_sweep(grid_file, out=out, workers=1, figures=False)
    other = write(tmp_path, grid_file.read_text().replace("seed = 7", "seed = 8"), "o.toml")
    with pytest.raises(OutputError, match="holds another sweep .*sweep.*--force"):
        run_sweep(other, out=out, workers=1)
    res = run_sweep(other, out=out, workers=1, figures=False, force=True)
    assert res.tasks_run == 12
    quick = load_scenario("seed-montecarlo").replace(t_max_s=50.0)
    write_run(simulate(quick, episodes=1, record=0), tmp_path / "r")  # a run's directory
    with pytest.raises(OutputError, match="not a sweep"):
        run_sweep(grid_file, out=tmp_path / "r", workers=1, force=True)
    (tmp_path / "foreign").mkdir()
    (tmp_path / "foreign" / "notes.txt").write_text("mine")
    with pytest.raises(OutputError, match="not written by uavintercept"):
        run_sweep(grid_file, out=tmp_path / "foreign", workers=1)


def test_threaded_local_cluster_gives_the_same_tables(grid_file, tmp_path):
    import dask
    from distributed import LocalCluster

    from uavintercept.experiments.sweep.engines import LOCAL_WORKER_CONFIG

    alone = run_sweep(grid_file, out=tmp_path / "a", workers=1, figures=False)
    # configured as run_sweep's own cluster (no statistical profiler in the workers)
    with (
        dask.config.set(LOCAL_WORKER_CONFIG),
        LocalCluster(
            n_workers=2,
            threads_per_worker=1,
            processes=False,
            dashboard_address=None,
            silence_logs=logging.ERROR,
        ) as cluster,
    ):
        res = run_sweep(
            grid_file, out=tmp_path / "c", scheduler=cluster.scheduler_address, figures=False
        )
    pd.testing.assert_frame_equal(res.cells, alone.cells)
    pd.testing.assert_frame_equal(res.episodes(), alone.episodes())


PAIRED = """
[sweep]
scenario = "seed-montecarlo"
episodes = 6
seed = 1
paired = "evasion"
block = 3
set = {{ t_max_s = 900.0, defenders = {{ strategy = "pierson" }} }}
[[sweep.axis]]
key = "defenders.max_turn_rate_deg_s"
values = [{values}]
"""


def test_paired_sweep_uses_common_random_numbers(tmp_path):
    path = write(tmp_path, PAIRED.format(values="5, 25"))
    res = run_sweep(path, out=tmp_path / "o", workers=1)
    ep = res.episodes()
    assert set(ep.arm) == {"evasion", "no_evasion"} and len(ep) == 2 * 2 * 6
    for k in (0, 1):
        cell = ep[ep.cell == k]
        on, off = (cell[cell.arm == a].set_index("episode") for a in ("evasion", "no_evasion"))
        np.testing.assert_array_equal(on.attacker_start_bearing_deg, off.attacker_start_bearing_deg)
        pairs = pd.DataFrame(
            {
                f"{c}_{arm}": part[c].to_numpy()
                for arm, part in (("evasion", on), ("no_evasion", off))
                for c in ("outcome", "end_time_s")
            }
        )
        st = paired_statistics(pairs, "evasion", "no_evasion")
        row = res.cells.loc[k]
        assert row["delta_t_pairs"] == st["n_both_captured"]
        if st["n_both_captured"]:
            assert row["delta_t_median_s"] == st["median"]
            assert row["delta_t_positive_share"] == st["p_positive"]
        assert row["capture_share_evasion"] == st["capture_rate"]["evasion"]
        assert row["breach_share_no_evasion"] == st["breach_rate"]["no_evasion"]
    assert [p.name for p in res.figures] == ["line-defenders.max_turn_rate_deg_s.png"]


def test_paired_needs_an_attacker_that_evades(tmp_path):
    text = PAIRED.format(values="5").replace(
        'strategy = "pierson"', 'strategy = "pierson" }, attackers = { strategy = "direct"'
    )
    with pytest.raises(SweepError, match="'direct' ignores the design's switch"):
        run_sweep(write(tmp_path, text), out=tmp_path / "o", workers=1)


MAP = """
[sweep]
scenario = "seed-fig8"
episodes = 1
set = {{ t_max_s = 250.0 }}
[[sweep.axis]]
key = "attacker_start.{a}"
values = {va}
[[sweep.axis]]
key = "attacker_start.{b}"
values = {vb}
"""


@pytest.mark.parametrize(
    ("a", "va", "b", "vb"),
    [
        ("x_km", "[60.0, 120.0]", "y_km", "[60.0, 150.0]"),
        ("bearing_deg", "[20.0, 60.0]", "distance_km", "[60.0, 100.0]"),
    ],
)
def test_start_sweep_draws_an_outcome_map(tmp_path, a, va, b, vb):
    res = run_sweep(
        write(tmp_path, MAP.format(a=a, va=va, b=b, vb=vb)), out=tmp_path / "o", workers=1
    )
    starts = [dict(c.arms)["run"].attackers.start_km[0] for c in res.design.cells]
    if a == "x_km":
        assert starts == [(60.0, 60.0), (60.0, 150.0), (120.0, 60.0), (120.0, 150.0)]
    else:
        assert starts[1] == pytest.approx(
            (40 + 100 * np.cos(np.radians(20)), 40 + 100 * np.sin(np.radians(20)))
        )
    ep = res.episodes()
    np.testing.assert_allclose(
        ep.attacker_start_bearing_deg,
        [np.degrees(np.arctan2(y - 40, x - 40)) for x, y in starts],
    )
    assert [p.name for p in res.figures] == ["outcome-map.png"]
    # sweep-plot redraws them from the tables
    (tmp_path / "o" / "figures" / "outcome-map.png").unlink()
    out = runner.invoke(app, ["sweep-plot", str(tmp_path / "o")])
    assert out.exit_code == 0 and (tmp_path / "o" / "figures" / "outcome-map.png").is_file()


def test_sample_sweep_scatter_and_cli(tmp_path):
    text = """
[sweep]
scenario = "seed-montecarlo"
episodes = 2
set = { t_max_s = 500.0 }
[sweep.sample]
method = "sobol"
count = 4
seed = 2
[[sweep.sample.axis]]
key = "capture_radius_km"
range = [0.5, 4.0]
"""
    path = write(tmp_path, text)
    res = runner.invoke(app, ["sweep", str(path), "--out", str(tmp_path / "o"), "--workers", "1"])
    assert res.exit_code == 0, res.output
    assert "4 cells x 2 episodes: 4 tasks run, 0 already done" in res.stdout
    assert (tmp_path / "o" / "figures" / "scatter.png").is_file()
    assert (tmp_path / "o" / "sweep.toml").read_text() == text
    cells = pd.read_parquet(tmp_path / "o" / "cells.parquet")
    assert len(cells) == 4 and cells["capture_radius_km"].between(0.5, 4.0).all()
    assert runner.invoke(app, ["sweep-plot", str(tmp_path)]).exit_code == 2  # not a sweep


def test_schema_and_help_stay_light():
    res = runner.invoke(app, ["sweep-schema"])
    schema = json.loads(res.stdout)
    assert "sweep" in schema["properties"] and "GridAxis" in schema["$defs"]
    heavy = ("dask", "distributed", "scipy")
    code = f"import sys, uavintercept.cli; print(any(m in sys.modules for m in {heavy}))"
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True)
    assert out.stdout.strip() == "False"


EXAMPLES = sorted((Path(__file__).resolve().parents[1] / "examples" / "sweeps").glob("*.toml"))


@pytest.mark.parametrize("path", EXAMPLES, ids=[p.stem for p in EXAMPLES])
def test_example_sweeps_are_valid(path):
    design, text = load_design(path)
    assert text == path.read_text()
    command = f"uavintercept sweep examples/sweeps/{path.name} --out results/{path.stem}"
    assert command in text  # each file says how it is run
    cells = {"outcome-map-study": 800, "paired-evasion": 4, "turn-rate-capture-radius": 40,
             "sensing": 26}  # fmt: skip
    assert len(design.cells) == cells[path.stem]
