"""The hj extra, slow: a coarse solve (JAX) and what plays it: optimal play in the simulator
against the value's sign, the solve and plot commands, the strategy contract check
(``uavintercept.testing.check_strategy``, fused driver against the batch path) on the three hj
strategies, the cross-check and compare commands, and the default grid's cross-check at the
issue's 97%. Each new pairing of kernels compiles a fused driver (tens of seconds, then cached
on disk)."""

from __future__ import annotations

import math

import numpy as np
import pytest
from typer.testing import CliRunner

from uavintercept.cli import app
from uavintercept.hj import cache
from uavintercept.hj.evasion import HJEvasion
from uavintercept.hj.finisher import HJVoronoiDefense
from uavintercept.hj.spec import GridSpec, Kinematics, SolveSpec
from uavintercept.hj.strategies import HJPursuit
from uavintercept.testing import check_strategy

pytestmark = pytest.mark.slow
runner = CliRunner()
STUDY = Kinematics(0.3063, 0.3063, 5.0, 5.0, 1.0)
COARSE = SolveSpec(STUDY, horizon_s=12.0, grid=GridSpec((31, 31, 16), 6.0), accuracy="low")
COARSE_CLI = ["--horizon", "12", "--grid", "31,31,16", "--box", "6", "--accuracy", "low"]


@pytest.fixture(scope="module")
def root(tmp_path_factory):
    """A solution cache of the module's own, with the coarse game solved in it."""
    pytest.importorskip("jax")
    pytest.importorskip("hj_reachability")
    folder = tmp_path_factory.mktemp("hjcache")
    with pytest.MonkeyPatch.context() as mp:
        mp.setattr(cache, "cache_dir", lambda: folder)
        cache.solve_cached(COARSE)
    return folder


@pytest.fixture
def coarse(root, monkeypatch):
    monkeypatch.setattr(cache, "cache_dir", lambda: root)
    return cache.load(COARSE)


def test_coarse_solve_is_the_game_of_two_cars(coarse):
    t = coarse
    assert t.data.shape == (31, 31, 16, 8) and np.isfinite(t.data).all()
    assert cache.load(COARSE).data.tobytes() == t.data.tobytes()  # (from the disk)
    assert t.cores >= 1 and all(math.isfinite(v) for v in t.load_average)
    f, _ = t.interpolate(
        np.array([0.0, 2.0, 4.0, -3.0]), np.array([0.0, 0.0, 0.0, 0.0]), np.array([0, np.pi, 0, 0])
    )
    assert f[0, 0] == pytest.approx(-1.0, abs=0.1)  # in the capture disk
    assert f[1, 0] < 0 and f[1, 4] < 12.0  # head-on at 2 km: captured, soon
    assert f[2, 0] > 1.0 and f[3, 0] > 1.0  # equal speeds, same heading: never closer
    x, y, p = np.meshgrid(*t.axes(), indexing="ij")
    mirror, _ = t.interpolate(x, -y, -p)
    np.testing.assert_allclose(mirror[..., 0], t.value, atol=0.05)  # (y, psi) -> (-y, -psi)
    assert t.area_km2[-1] >= t.area_km2[0] > 0  # the tube only grows


def test_optimal_play_in_the_simulator_agrees_with_the_value(coarse, montecarlo):
    from uavintercept.hj.crosscheck import StartGrid, crosscheck

    a = crosscheck(coarse, montecarlo, StartGrid(0.5, (-1.0, 4.0), 1.5, 4), fuse=False)
    c = a.counts()
    assert c["clear_inside"] >= 5 and c["clear_outside"] >= 50
    assert a.rate() >= 0.97, c


def test_commands_solve_and_plot(coarse, tmp_path):
    res = runner.invoke(app, ["hj", "solve", *COARSE_CLI])
    assert res.exit_code == 0, res.output
    assert "cached (solved in" in res.output and "capture set" in res.output
    assert "load average" in res.output
    png = tmp_path / "s.png"
    res = runner.invoke(app, ["hj", "plot", *COARSE_CLI, "--out", str(png), "--psi", "0,180"])
    assert res.exit_code == 0, res.output
    assert png.stat().st_size > 10_000


FUSED = "kernel: the fused driver equals the batch path (also on SPEC 12)"


@pytest.mark.parametrize("name", ["hj-pursuit", "hj-voronoi", "hj-evasion"])
def test_the_contract_check_passes(name, coarse, montecarlo):
    cls = {"hj-pursuit": HJPursuit, "hj-voronoi": HJVoronoiDefense, "hj-evasion": HJEvasion}
    lines = check_strategy(cls[name].for_table(montecarlo, coarse))
    assert FUSED in lines


def test_the_contract_check_passes_on_optimal_against_optimal(coarse, montecarlo):
    short = montecarlo.replace(t_max_s=600.0)
    evasion = HJEvasion.for_table(short, coarse)
    lines = check_strategy(HJPursuit.for_table(short, coarse), short, opponent=evasion)
    assert FUSED in lines


def test_the_crosscheck_command(coarse):
    res = runner.invoke(
        app,
        ["hj", "crosscheck", *COARSE_CLI, "--step", "1", "--x-from", "-2", "--x-to", "4",
         "--y-to", "2", "--psi-count", "4", "--heuristics", "--heuristics-band", "3"],
    )  # fmt: skip
    assert res.exit_code == 0, res.output
    assert "agreement:" in res.output and "% of the clear states" in res.output
    assert "voronoi-defense" in res.output and "hj-evasion" in res.output


def test_the_compare_command(coarse):
    res = runner.invoke(
        app,
        ["hj", "compare", "--episodes", "4", "--defenders", "voronoi-defense,hj-voronoi",
         "--attackers", "vo-evasion"],
    )  # fmt: skip
    assert res.exit_code == 0, res.output
    rows = res.output.strip().splitlines()
    assert rows[0].endswith(": 4 episodes of each pairing") and len(rows) == 4
    assert rows[2].split()[:2] == ["voronoi-defense", "vo-evasion"]
    assert rows[3].split()[:2] == ["hj-voronoi", "vo-evasion"] and len(rows[3].split()) > 6


def test_default_grid_cross_check_meets_97_percent(montecarlo, tmp_path, monkeypatch):
    pytest.importorskip("hj_reachability")
    from uavintercept.hj.crosscheck import StartGrid, crosscheck

    monkeypatch.setattr(cache, "cache_dir", lambda: tmp_path / "hj")
    table, hit = cache.solve_cached(SolveSpec(STUDY))
    assert not hit and math.isfinite(table.solve_s)
    a = crosscheck(table, montecarlo, StartGrid(step_km=1.0))
    c = a.counts()
    assert c["clear_inside"] >= 10 and c["clear_outside"] >= 500
    assert a.rate() >= 0.97, c
