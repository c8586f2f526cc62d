"""The hj extra, quick and without JAX: spec and cache keys, the table's interpolation, the
names and refusals, the commands' help and options, hj compare's counts, and the strategies
played by name from a table stored in the cache (no solve). ``test_hj_kernels.py`` tests the
strategy kernels against their NumPy reference.

The strategies play the batch path here (``fuse=False``: each kernel through its batch runner).
What needs a solve (JAX: seconds to import and compile) or a fused driver (tens of seconds to
compile) is ``test_hj_slow.py``'s.
"""

from __future__ import annotations

import inspect
import json
import subprocess
import sys
from importlib import metadata

import numpy as np
import pytest
from typer.testing import CliRunner

from uavintercept.cli import app
from uavintercept.compile.cache import cache_dir as root_cache_dir
from uavintercept.hj import HJError, cache, spec
from uavintercept.hj.spec import GridSpec, Kinematics, SolveSpec, cache_key
from uavintercept.hj.strategies import HJPursuit
from uavintercept.hj.table import ValueTable, time_to_reach
from uavintercept.strategies import build_strategy, known_strategies, register_strategy

runner = CliRunner()
STUDY = Kinematics(0.3063, 0.3063, 5.0, 5.0, 1.0)
COARSE = SolveSpec(STUDY, horizon_s=12.0, grid=GridSpec((31, 31, 16), 6.0), accuracy="low")
HAS_EXTRA = spec.extra_installed()
INSTALL = 'pip install "uavintercept[hj]"'


@pytest.fixture
def cache_at(tmp_path, monkeypatch):
    """An empty solution cache of the test's own (the compiled code's cache is left alone)."""
    folder = tmp_path / "hj"
    monkeypatch.setattr(cache, "cache_dir", lambda: folder)
    return folder


def random_table(rng, shape=(13, 13, 12), box=8.0) -> ValueTable:
    s = SolveSpec(STUDY, horizon_s=5.0, grid=GridSpec(shape, box))
    data = (3.0 * rng.normal(size=(*shape, 8))).astype(np.float32)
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


def test_solutions_live_beside_the_compiled_code(monkeypatch, tmp_path):
    assert cache.cache_dir() == root_cache_dir() / "hj"
    monkeypatch.setenv("UAVINTERCEPT_CACHE_DIR", str(tmp_path / "mine"))  # (nothing compiles)
    assert cache.cache_dir() == tmp_path / "mine" / "hj"


def test_time_to_reach_between_slices():
    v = np.array([[2.0, 0.5, -1.0], [1.0, 0.8, 0.6], [-0.5, -0.7, -0.9]]).T  # (S=3, nodes=3)
    t = time_to_reach(v, np.array([0.0, 1.0, 2.0]))
    assert t[0] == pytest.approx(1.0 + 0.5 / 1.5) and t[1] == np.inf and t[2] == 0.0


def test_interpolation_matches_scipy_and_wraps_psi():
    from scipy.interpolate import RegularGridInterpolator

    rng = np.random.default_rng(3)
    table = random_table(rng, shape=(9, 11, 8), box=4.0)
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


# ---- names, refusals, the command line --------------------------------------------------


def test_the_names_are_listed_like_the_built_ins():
    table = known_strategies()
    assert {"hj-pursuit", "hj-voronoi", "hj-evasion"} <= set(table)
    assert table["hj-pursuit"].team == "defenders" and table["hj-evasion"].team == "attackers"
    origin = "built-in (extra hj)" if HAS_EXTRA else f"needs the hj extra: {INSTALL}"
    assert table["hj-voronoi"].origin == origin
    with pytest.raises(ValueError, match="built in"):
        register_strategy("hj-pursuit", HJPursuit)


def without_extra(monkeypatch):
    real = metadata.version

    def missing(name):  # none of the extra's packages, as on a plain install
        if name in spec.PACKAGES:
            raise metadata.PackageNotFoundError(name)
        return real(name)

    monkeypatch.setattr(metadata, "version", missing)
    spec._versions.cache_clear()


@pytest.fixture
def no_extra(monkeypatch):
    without_extra(monkeypatch)
    yield
    spec._versions.cache_clear()


@pytest.fixture
def extra(monkeypatch):
    """The hj extra as installed: its real versions, or without JAX stand-in versions (the
    tests that take this fixture solve nothing: they read tables from the cache)."""
    if not HAS_EXTRA:
        real = metadata.version
        stand_in = {name: "0.0-test" for name in spec.PACKAGES}
        monkeypatch.setattr(metadata, "version", lambda name: stand_in.get(name) or real(name))
        spec._versions.cache_clear()
    yield
    spec._versions.cache_clear()


def test_without_the_extra_they_are_marked_and_refuse_in_one_line(
    montecarlo, no_extra, tmp_path, monkeypatch
):
    assert known_strategies()["hj-pursuit"].origin == f"needs the hj extra: {INSTALL}"
    res = runner.invoke(app, ["strategies"])
    assert res.exit_code == 0 and "hj-evasion" in res.output and "needs the hj" in res.output
    with pytest.raises(HJError) as err:
        build_strategy("hj-pursuit", "defenders", montecarlo)
    assert str(err.value) == (
        "defenders.strategy: 'hj-pursuit': needs the hj extra (hj-reachability is not "
        f"installed): {INSTALL}"
    )
    monkeypatch.chdir(tmp_path)
    res = runner.invoke(app, ["run", "seed-montecarlo", "--defenders", "hj-voronoi"])
    assert res.exit_code == 2 and INSTALL in res.output and len(res.output.splitlines()) == 1
    assert not (tmp_path / "results").exists()


def test_without_a_solution_they_name_the_exact_solve(montecarlo, cache_at, extra, monkeypatch):
    command = (
        "uavintercept hj solve seed-montecarlo --horizon 60 --grid 61,61,36 --box 10 "
        "--accuracy high"
    )
    with pytest.raises(HJError, match=r"defenders\.strategy: 'hj-pursuit' needs an HJ solution"):
        build_strategy("hj-pursuit", "defenders", montecarlo)
    with pytest.raises(HJError) as err:
        build_strategy("hj-evasion", "attackers", montecarlo)
    assert f"`{command}`" in str(err.value) and str(cache_at) in str(err.value)
    agile = montecarlo.replace(**{"defenders.max_turn_rate_deg_s": 25.0, "capture_radius_km": 0.5})
    with pytest.raises(HJError) as err:
        build_strategy("hj-voronoi", "defenders", agile)
    assert ("uavintercept hj solve seed-montecarlo --set defenders.max_turn_rate_deg_s=25.0 "
            "--set capture_radius_km=0.5 --horizon 60") in str(err.value)  # fmt: skip
    monkeypatch.chdir(cache_at.parent)
    res = runner.invoke(app, ["run", "seed-montecarlo", "--attacker", "hj-evasion"])
    assert res.exit_code == 2 and command in res.output and len(res.output.splitlines()) == 1


PROBE = """
import sys
from uavintercept.__main__ import main
for argv in (["--help"], ["hj", "--help"], ["hj", "solve", "--help"], ["strategies"]):
    sys.argv = ["uavintercept", *argv]
    try:
        main()
    except SystemExit as e:
        assert not e.code, (argv, e.code)
print("JAX", sorted(m for m in ("jax", "jaxlib", "hj_reachability") if m in sys.modules))
"""


def test_help_and_the_strategy_list_import_no_jax():
    proc = subprocess.run([sys.executable, "-c", PROBE], capture_output=True, text=True)
    assert proc.returncode == 0, proc.stderr
    assert proc.stdout.splitlines()[-1] == "JAX []"
    assert "hj-evasion" in proc.stdout


def test_cli_defaults_are_the_library_defaults():
    from uavintercept.cli import hj as cli_hj

    params = inspect.signature(cli_hj.hj_solve).parameters.values()
    defaults = {p.name: p.default for p in params}
    assert defaults["grid"] == ",".join(map(str, spec.DEFAULT_SHAPE))
    assert defaults["horizon"] == spec.DEFAULT_HORIZON_S and defaults["box"] == spec.DEFAULT_BOX_KM
    assert defaults["accuracy"] == spec.DEFAULT_ACCURACY


def test_bad_options_are_one_line(cache_at):
    res = runner.invoke(app, ["hj", "solve", "--grid", "31,31"])
    assert res.exit_code == 2 and "error:" in res.output and "--grid" in res.output
    res = runner.invoke(app, ["hj", "solve", "--set", "defenders.nope.x=1"])
    assert res.exit_code == 2 and "--set" in res.output
    res = runner.invoke(app, ["hj", "solve", "--accuracy", "best"])
    assert res.exit_code == 2 and "accuracy: must be one of" in res.output


def test_compare_counts_what_became_of_the_holds():
    import pandas as pd

    from uavintercept.hj.compare import cell

    episodes = pd.DataFrame(
        {
            "outcome": ["captured", "captured", "breached", "breached", "timeout"],
            "end_time_s": [100.0, 200.0, 300.0, 400.0, 500.0],
            "hj_first_inside_s": [90.0, np.nan, 297.5, np.nan, np.nan],
        }
    )
    c = cell("hj-voronoi", "vo-evasion", episodes)
    assert (c.episodes, c.captured, c.breached, c.held, c.held_captured) == (5, 2, 2, 2, 1)
    assert c.captured_without_hold == 1 and c.held_breach_after_s == (2.5, 2.5)
    plain = cell("voronoi-defense", "direct", episodes.drop(columns="hj_first_inside_s"))
    assert plain.held is None and plain.captured_without_hold is None


def test_compare_refuses_a_bad_name_in_one_line():
    res = runner.invoke(app, ["hj", "compare", "--episodes", "2", "--defenders", "nope"])
    assert res.exit_code == 2 and "error: --defenders: unknown strategy 'nope'" in res.output
    assert len(res.output.strip().splitlines()) == 1


# ---- a table in the cache (no solve): the strategies by name -------------------------------


@pytest.fixture
def stored(cache_at, extra):
    """The capture disk as a table (V = |r| - r_c at every psi: the tube at horizon 0, no
    solve), stored in the test's cache for the installed packages, as a solve would be."""
    s = SolveSpec(STUDY, horizon_s=6.0, grid=GridSpec((17, 17, 8), 6.0), accuracy="low")
    x = np.linspace(-6.0, 6.0, 17)
    disk = np.broadcast_to(np.hypot(x[:, None], x[None, :])[..., None], (17, 17, 8)) - 1.0
    table = ValueTable.from_slices(s, spec.package_versions(), 0.0, np.stack([disk, disk]))
    cache.store(table)
    return table


def test_hj_strategies_play_the_study_by_name(stored, montecarlo):
    from uavintercept import simulate

    short = montecarlo.replace(t_max_s=400.0)
    res = simulate(short, defenders="hj-pursuit", attacker="hj-evasion", episodes=2, record=1,
                   fuse=False)  # fmt: skip
    assert {"hj_first_inside_s", "hj_evasion_steps"} <= set(res.episodes.columns)
    modes = res.trajectories.data["defenders.hj_mode"]
    assert set(np.unique(modes)) <= {0, 1, 2, 3} and (modes == 0).any()
    assert res.scenario.defenders.strategy == "hj-pursuit"
    assert res.extra["defenders"]["hj_grid"] == [17, 17, 8]


def test_a_damaged_cached_table_is_named_and_solved_again(montecarlo, tmp_path, monkeypatch):
    """A truncated or overwritten table in the cache: ``ValueTable.load`` names the file
    (``DamagedFileError``), and the cache treats it as absent with a warning naming it, so
    ``hj solve`` solves it again and a strategy says which solve to run."""
    from uavintercept.errors import DamagedFileError
    from uavintercept.hj import cache
    from uavintercept.hj.spec import Kinematics, SolveSpec, extra_installed
    from uavintercept.hj.table import ValueTable

    if not extra_installed():
        pytest.skip("needs the hj extra's package versions (the cache key)")
    monkeypatch.setenv("UAVINTERCEPT_CACHE_DIR", str(tmp_path))
    spec = SolveSpec(Kinematics.from_scenario(montecarlo))
    path = cache.table_path(spec)
    path.parent.mkdir(parents=True)
    for junk in (b"junk", b"PK\x03\x04" + bytes(300)):
        path.write_bytes(junk)
        with pytest.raises(DamagedFileError, match=f"{path.name}: not a solved HJ table"):
            ValueTable.load(path)
        with pytest.warns(UserWarning, match="not a solved HJ table.*solving again replaces it"):
            assert cache.load(spec) is None
