"""The HJ extra: spec and cache keys, the table's interpolation, the kernels against NumPy,
the strategies' refusals, and (with jax) a coarse solve, optimal play and the commands."""

from __future__ import annotations

import inspect
import json
import math
import subprocess
import sys
from importlib import metadata

import numpy as np
import pytest
from typer.testing import CliRunner

from uavintercept.cli import app
from uavintercept.hj import HJError, cache, spec
from uavintercept.hj import decide as hd
from uavintercept.hj.spec import GridSpec, Kinematics, SolveSpec, cache_key
from uavintercept.hj.table import ValueTable, time_to_reach
from uavintercept.strategies import REGISTRY, build_strategy

runner = CliRunner()
STUDY = Kinematics(0.3063, 0.3063, 5.0, 5.0, 1.0)
COARSE = SolveSpec(STUDY, horizon_s=12.0, grid=GridSpec((31, 31, 16), 6.0), accuracy="low")
COARSE_CLI = ["--horizon", "12", "--grid", "31,31,16", "--box", "6", "--accuracy", "low"]


@pytest.fixture
def cache_at(tmp_path, monkeypatch):
    """An empty cache directory of the test's own."""
    monkeypatch.setenv(cache.ENV_VAR, str(tmp_path / "c"))
    return tmp_path / "c" / "hj"


def random_table(rng, shape=(9, 11, 8), box=4.0) -> ValueTable:
    s = SolveSpec(STUDY, horizon_s=5.0, grid=GridSpec(shape, box))
    data = rng.normal(size=(*shape, 8)).astype(np.float32)
    return ValueTable(s, {"hj-reachability": "x"}, 0.0, data, np.zeros(2), np.zeros(2))


def test_kinematics_from_the_study_and_its_refusals(montecarlo):
    assert Kinematics.from_scenario(montecarlo) == STUDY
    mixed = montecarlo.replace(**{"defenders.speed_km_s": [0.3063, 0.3063, 0.3063, 0.4]})
    with pytest.raises(HJError, match=r"defenders\.speed_km_s: the HJ game needs one value"):
        Kinematics.from_scenario(mixed)
    agile = montecarlo.replace(**{"attackers.max_turn_rate_deg_s": "inf"})
    with pytest.raises(HJError, match=r"attackers\.max_turn_rate_deg_s: .*finite"):
        Kinematics.from_scenario(agile)
    with pytest.raises(HJError, match="accuracy"):
        SolveSpec(STUDY, accuracy="best")
    with pytest.raises(HJError, match="grid"):
        GridSpec((3, 40, 40))


def test_cache_key_changes_with_every_value_and_version():
    versions = {"hj-reachability": "0.7.0", "jax": "0.4.30", "jaxlib": "0.4.30"}
    base = cache_key(COARSE, versions)
    variants = [
        SolveSpec(Kinematics(0.31, 0.3063, 5.0, 5.0, 1.0), 12.0, COARSE.grid, "low"),
        SolveSpec(Kinematics(0.3063, 0.3063, 6.0, 5.0, 1.0), 12.0, COARSE.grid, "low"),
        SolveSpec(Kinematics(0.3063, 0.3063, 5.0, 5.0, 2.0), 12.0, COARSE.grid, "low"),
        SolveSpec(STUDY, 13.0, COARSE.grid, "low"),
        SolveSpec(STUDY, 12.0, GridSpec((31, 31, 18), 6.0), "low"),
        SolveSpec(STUDY, 12.0, GridSpec((31, 31, 16), 7.0), "low"),
        SolveSpec(STUDY, 12.0, COARSE.grid, "high"),
        SolveSpec(STUDY, 12.0, COARSE.grid, "low", slice_s=2.0),
    ]
    keys = {cache_key(v, versions) for v in variants}
    assert len(keys) == len(variants) and base not in keys
    assert cache_key(COARSE, {**versions, "jax": "0.4.31"}) != base
    again = SolveSpec.from_dict(json.loads(json.dumps(COARSE.to_dict())))
    assert cache_key(again, versions) == base


def test_cache_dir_default_and_override(monkeypatch, tmp_path):
    monkeypatch.delenv(cache.ENV_VAR, raising=False)
    monkeypatch.delenv("XDG_CACHE_HOME", raising=False)
    monkeypatch.setenv("HOME", str(tmp_path))
    assert cache.cache_dir() == tmp_path / ".cache" / "uavintercept" / "hj"
    monkeypatch.setenv(cache.ENV_VAR, str(tmp_path / "mine"))
    assert cache.cache_dir() == tmp_path / "mine" / "hj"


def test_time_to_reach_between_slices():
    v = np.array([[2.0, 0.5, -1.0], [1.0, 0.8, 0.6], [-0.5, -0.7, -0.9]]).T  # (S=3, nodes=3)
    t = time_to_reach(v, np.array([0.0, 1.0, 2.0]))
    assert t[0] == pytest.approx(1.0 + 0.5 / 1.5) and t[1] == np.inf and t[2] == 0.0


def test_interpolation_matches_scipy_and_wraps_psi():
    from scipy.interpolate import RegularGridInterpolator

    rng = np.random.default_rng(3)
    table = random_table(rng)
    xs, ys, ps = table.axes()
    data = table.data.astype(np.float64)
    ref = RegularGridInterpolator(
        (xs, ys, np.append(ps, np.pi)), np.concatenate([data, data[:, :, :1]], axis=2)
    )
    q = np.stack([rng.uniform(-4, 4, 500), rng.uniform(-4, 4, 500), rng.uniform(-3, 3, 500)], 1)
    turns = 2 * np.pi * rng.integers(-2, 3, 500)
    got, in_box = table.interpolate(q[:, 0], q[:, 1], q[:, 2] + turns)
    np.testing.assert_allclose(got, ref(q), atol=1e-9)  # (q's psi is in [-3, 3])
    assert in_box.all()
    _, out = table.interpolate(np.array([4.5, 0.0]), np.array([0.0, -4.2]), np.zeros(2))
    assert not out.any()


def test_kernels_match_the_numpy_reference():
    rng = np.random.default_rng(7)
    table = random_table(rng, shape=(13, 13, 12), box=8.0)
    args = hd.kernel_args(table)
    B, N, M = 50, 4, 3
    pos, heading = rng.uniform(-9, 9, (B, N, 2)), rng.uniform(-4, 4, (B, N))
    play = rng.random((B, N)) < 0.8
    tpos, thead = rng.uniform(-9, 9, (B, M, 2)), rng.uniform(-4, 4, (B, M))
    tracked = rng.random((B, M)) < 0.7
    tracked[:, 0] = True
    turn = np.radians([5.0, 5.0, 25.0, 5.0])
    got = hd.pursuit_batch(*args, pos, heading, play, tpos, thead, tracked, turn)
    ref = hd.pursuit_numpy(table, pos, heading, play, tpos, thead, tracked, turn)
    for g, r in zip(got, ref, strict=True):
        np.testing.assert_allclose(g, r, atol=1e-9)
    assert set(np.unique(got[1])) >= {hd.MODE_CHASE, hd.MODE_INSIDE, hd.MODE_OUTSIDE}
    apos, ahead = rng.uniform(-9, 9, (B, M, 2)), rng.uniform(-4, 4, (B, M))
    active = rng.random((B, M)) < 0.9
    kpos, khead = rng.uniform(-9, 9, (B, M, N, 2)), rng.uniform(-4, 4, (B, M, N))
    known = rng.random((B, M, N)) < 0.6
    center, turn_a = np.array([40.0, 40.0]), np.radians([5.0, 5.0, 5.0])
    got = hd.evasion_batch(*args, apos, ahead, active, kpos, khead, known, center, 0.5, turn_a)
    ref = hd.evasion_numpy(table, apos, ahead, active, kpos, khead, known, center, 0.5, turn_a)
    for g, r in zip(got, ref, strict=True):
        np.testing.assert_allclose(g, r, atol=1e-9)
    assert (got[2] >= 0).any() and (got[2] < 0).any()


def test_strategies_refuse_without_a_solution(montecarlo, cache_at):
    assert REGISTRY["hj-pursuit"].team == "defenders" and REGISTRY["hj-evasion"].team == "attackers"
    with pytest.raises(HJError, match=r"uavintercept hj solve seed-montecarlo"):
        build_strategy("hj-pursuit", "defenders", montecarlo)
    with pytest.raises(HJError, match=r"attackers\.strategy: 'hj-evasion' needs an HJ solution"):
        build_strategy("hj-evasion", "attackers", montecarlo)
    with pytest.raises(HJError, match=r"defenders\.strategy: 'hj-voronoi' needs"):
        build_strategy("hj-voronoi", "defenders", montecarlo)


def test_strategies_refuse_without_the_extra(montecarlo, monkeypatch, cache_at):
    real = metadata.version

    def missing(name):
        if name == "jax":
            raise metadata.PackageNotFoundError(name)
        return real(name)

    monkeypatch.setattr(metadata, "version", missing)
    spec._versions.cache_clear()
    try:
        with pytest.raises(HJError, match=r"hj extra \(jax is not installed\).*uavintercept\[hj\]"):
            build_strategy("hj-pursuit", "defenders", montecarlo)
    finally:
        spec._versions.cache_clear()


def test_hj_help_does_not_import_jax():
    code = (
        "import sys\nfrom typer.testing import CliRunner\nfrom uavintercept.cli import app\n"
        "r = CliRunner().invoke(app, ['hj', 'solve', '--help'])\n"
        "print(r.exit_code, 'jax' in sys.modules, 'hj_reachability' in sys.modules)"
    )
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True)
    assert out.stdout.split() == ["0", "False", "False"], out.stderr


def test_cli_defaults_are_the_library_defaults():
    from uavintercept.cli import hj as cli_hj

    params = inspect.signature(cli_hj.hj_solve).parameters.values()
    defaults = {p.name: p.default for p in params}
    assert defaults["grid"] == ",".join(map(str, spec.DEFAULT_SHAPE))
    assert defaults["horizon"] == spec.DEFAULT_HORIZON_S and defaults["box"] == spec.DEFAULT_BOX_KM
    assert defaults["accuracy"] == spec.DEFAULT_ACCURACY


def test_bad_grid_is_one_line(cache_at):
    res = runner.invoke(app, ["hj", "solve", "--grid", "31,31"])
    assert res.exit_code == 2 and "error:" in res.output and "--grid" in res.output
    res = runner.invoke(app, ["hj", "solve", "--set", "defenders.nope.x=1"])
    assert res.exit_code == 2 and "--set" in res.output


# ---- with jax and hj_reachability: a coarse solve -------------------------------------------


@pytest.fixture(scope="module")
def coarse(tmp_path_factory):
    """The study's game on a coarse grid, solved once into a module cache."""
    pytest.importorskip("jax")
    pytest.importorskip("hj_reachability")
    root = tmp_path_factory.mktemp("hjcache")
    with pytest.MonkeyPatch.context() as mp:
        mp.setenv(cache.ENV_VAR, str(root))
        table, hit = cache.solve_cached(COARSE)
    assert not hit
    return root, table


@pytest.fixture
def solved(coarse, monkeypatch):
    root, table = coarse
    monkeypatch.setenv(cache.ENV_VAR, str(root))
    return table


def test_coarse_solve_is_the_game_of_two_cars(solved):
    t = solved
    assert t.data.shape == (31, 31, 16, 8) and np.isfinite(t.data).all()
    assert cache.load(COARSE).data.tobytes() == t.data.tobytes()  # (from the disk)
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


def test_optimal_play_in_the_simulator_agrees_with_the_value(solved, montecarlo):
    from uavintercept.hj.crosscheck import StartGrid, crosscheck

    a = crosscheck(solved, montecarlo, StartGrid(0.5, (-1.0, 4.0), 1.5, 4))
    c = a.counts()
    assert c["clear_inside"] >= 5 and c["clear_outside"] >= 50
    assert a.rate() >= 0.97, c


def test_hj_strategies_play_the_monte_carlo(solved, montecarlo):
    from uavintercept import simulate

    res = simulate(montecarlo, defenders="hj-pursuit", attacker="hj-evasion", episodes=3, record=1)
    assert {"hj_first_inside_s", "hj_evasion_steps"} <= set(res.episodes.columns)
    modes = res.trajectories.data["defenders.hj_mode"]
    assert set(np.unique(modes)) <= {0, 1, 2, 3} and (modes == 0).any()
    res = simulate(montecarlo, defenders="hj-pursuit", attacker="vo-evasion", episodes=2, record=0)
    assert len(res.episodes) == 2
    res = simulate(montecarlo, defenders="hj-voronoi", attacker="vo-evasion", episodes=2, record=1)
    assert {"hj_first_inside_s", "cell_area_steps"} <= set(res.episodes.columns)
    assert set(np.unique(res.trajectories.data["defenders.hj_mode"])) <= {0, 3}


def test_commands_solve_plot_crosscheck(solved, tmp_path):
    res = runner.invoke(app, ["hj", "solve", *COARSE_CLI])
    assert res.exit_code == 0, res.output
    assert "cached (solved in" in res.output and "capture set" in res.output
    png = tmp_path / "s.png"
    res = runner.invoke(app, ["hj", "plot", *COARSE_CLI, "--out", str(png), "--psi", "0,180"])
    assert res.exit_code == 0, res.output
    assert png.stat().st_size > 10_000
    res = runner.invoke(
        app,
        ["hj", "crosscheck", *COARSE_CLI, "--step", "2", "--x-from", "-2", "--x-to", "4",
         "--y-to", "2", "--psi-count", "2", "--min-agreement", "0"],
    )  # fmt: skip
    assert res.exit_code == 0, res.output
    assert "agreement:" in res.output and "% of the clear states" in res.output


@pytest.mark.slow
def test_default_grid_cross_check_meets_97_percent(montecarlo, cache_at):
    pytest.importorskip("hj_reachability")
    from uavintercept.hj.crosscheck import StartGrid, crosscheck

    table, _ = cache.solve_cached(SolveSpec(STUDY))
    a = crosscheck(table, montecarlo, StartGrid(step_km=1.0))
    assert a.rate() >= 0.97, a.counts()
    assert math.isfinite(table.solve_s)
