"""The public strategy interface: strategies by object, by name, as installed plug-ins; the
contract check on good and broken strategies; kernels that do not compile."""

from __future__ import annotations

import sys
import textwrap
from dataclasses import dataclass
from typing import ClassVar

import numpy as np
import pandas as pd
import pytest

from uavintercept import (
    Scenario,
    ScenarioError,
    StrategyBase,
    StrategyKernel,
    kernel,
    load_scenario,
    register_strategy,
    simulate,
)
from uavintercept.compile.compose import KernelError
from uavintercept.strategies import known_strategies, registry, strategy_info
from uavintercept.testing import StrategyCheckError, check_strategy

from reference.numpy_strategies import NumpyDirect, NumpyPurePursuit


@pytest.fixture
def short(montecarlo):
    return montecarlo.replace(t_max_s=400.0)


@pytest.fixture(autouse=True)
def _forget_registrations():
    yield
    registry._REGISTERED.clear()


def test_a_strategy_object_plays_and_is_named_in_the_scenario(short):
    res = simulate(short, episodes=3, defenders=NumpyPurePursuit(), attacker=NumpyDirect())
    assert len(res.episodes) == 3
    assert res.scenario.defenders.strategy == "reference.numpy_strategies:NumpyPurePursuit"
    again = Scenario.from_toml(res.scenario.to_toml())  # the written scenario.toml reruns
    rerun = simulate(again, episodes=3)
    pd.testing.assert_frame_equal(rerun.episodes, res.episodes)


def test_a_strategy_of_the_other_team_is_refused(short):
    with pytest.raises(ScenarioError, match="not a strategy for the defenders"):
        simulate(short, defenders=NumpyDirect())


def test_registered_names_work_in_python_and_in_scenario_files(short):
    register_strategy("numpy-pursuit", NumpyPurePursuit)
    info = strategy_info("numpy-pursuit", "defenders")
    assert info.origin == "registered" and info.summary.startswith("Pure pursuit")
    by_name = simulate(short, episodes=2, defenders="numpy-pursuit")
    text = short.to_toml().replace('strategy = "voronoi-defense"', 'strategy = "numpy-pursuit"')
    from_file = simulate(Scenario.from_toml(text), episodes=2)
    pd.testing.assert_frame_equal(by_name.episodes, from_file.episodes)
    with pytest.raises(ValueError, match="already registered"):
        register_strategy("numpy-pursuit", NumpyPurePursuit)
    with pytest.raises(ValueError, match="built in"):
        register_strategy("direct", NumpyDirect, replace=True)
    with pytest.raises(ValueError, match="team must be"):
        register_strategy("teamless", object)


def test_unknown_names_and_bad_options_are_one_line_errors(short):
    with pytest.raises(ScenarioError, match="unknown strategy 'no-such'.*voronoi-defense"):
        simulate(short, defenders="no-such")
    with pytest.raises(ScenarioError, match="'direct' is a strategy for the attackers"):
        simulate(short, defenders="direct")
    bad = short.replace(**{"defenders.strategy_options": {"gain": 2.0}})
    with pytest.raises(ScenarioError, match="defenders.strategy_options: .*voronoi-defense"):
        simulate(bad)


PLUGIN = '''
import math
from dataclasses import dataclass
from typing import ClassVar

from uavintercept import StrategyBase


@dataclass(frozen=True)
class Circler(StrategyBase):
    """Attackers that fly at O, turned by a fixed angle."""

    team: ClassVar[str] = "attackers"
    offset_deg: float = 0.0

    @classmethod
    def from_scenario(cls, scenario, offset_deg=0.0):
        if not -90 <= offset_deg <= 90:
            raise ValueError(f"offset_deg must be in [-90, 90], got {offset_deg}")
        return cls(offset_deg=offset_deg)

    def act(self, game, view, memory):
        import numpy as np

        d = game.center - view.own.pos
        return np.arctan2(d[..., 1], d[..., 0]) + math.radians(self.offset_deg), memory
'''


def install_plugin(root, name: str = "circler-plugin") -> None:
    """An installed distribution as importlib.metadata finds it: a module and its
    dist-info with an entry point in the ``uavintercept.strategies`` group."""
    (root / "circler_plugin.py").write_text(PLUGIN)
    info = root / "circler_plugin-1.2.0.dist-info"
    info.mkdir()
    (info / "METADATA").write_text(f"Metadata-Version: 2.1\nName: {name}\nVersion: 1.2.0\n")
    (info / "entry_points.txt").write_text(
        "[uavintercept.strategies]\ncircler = circler_plugin:Circler\n"
    )


def test_an_installed_plug_in_is_found_by_name(tmp_path, monkeypatch, short):
    monkeypatch.syspath_prepend(str(tmp_path))
    install_plugin(tmp_path)
    info = known_strategies()["circler"]
    assert (info.team, info.origin) == ("attackers", "plug-in circler-plugin 1.2.0")
    sc = short.replace(**{"attackers.strategy": "circler",
                          "attackers.strategy_options": {"offset_deg": 10.0}})  # fmt: skip
    res = simulate(sc, episodes=2, defenders=NumpyPurePursuit())
    assert res.scenario.attackers.strategy_options == {"offset_deg": 10.0}
    bad = sc.replace(**{"attackers.strategy_options": {"offset_deg": 120.0}})
    with pytest.raises(ScenarioError, match=r"attackers.strategy_options: offset_deg must be"):
        simulate(bad, episodes=1)
    typo = sc.replace(**{"attackers.strategy_options": {"ofset_deg": 1.0}})
    with pytest.raises(ScenarioError, match="does not take these options"):
        simulate(typo, episodes=1)
    sys.modules.pop("circler_plugin", None)


def test_a_missing_plug_in_is_named(short):
    text = short.to_toml().replace('strategy = "vo-evasion"', 'strategy = "circler"')
    with pytest.raises(ScenarioError, match="unknown strategy 'circler'.*no installed plug-in"):
        simulate(Scenario.from_toml(text))


def test_the_contract_check_passes_on_numpy_and_built_in_strategies(montecarlo):
    assert len(check_strategy(NumpyPurePursuit())) >= 3
    from uavintercept.strategies import build_strategy

    for line in check_strategy(build_strategy("voronoi-defense", "defenders", montecarlo)):
        assert line
    lines = check_strategy(build_strategy("vo-evasion", "attackers", montecarlo))
    assert any("fused driver equals the batch path" in line for line in lines)


@pytest.mark.slow
@pytest.mark.parametrize("name", sorted(registry._builtins()))
def test_the_contract_check_passes_on_every_built_in(name, montecarlo):
    from uavintercept.strategies import build_strategy

    info = strategy_info(name, registry._builtins()[name].team)
    lines = check_strategy(build_strategy(name, info.team, montecarlo))
    assert any("fused driver equals the batch path" in line for line in lines)


@dataclass(frozen=True)
class Broken(StrategyBase):
    """A NumPy strategy broken in one way (``how``)."""

    team: ClassVar[str] = "defenders"
    record: ClassVar[tuple[str, ...]] = ()
    how: str = "shape"

    def act(self, game, view, memory):
        B, N = view.own.heading.shape
        heading = np.zeros((B, N))
        if self.how == "shape":
            return heading[:, :-1], memory
        if self.how == "nan":
            heading[:, 0] = np.nan
        elif self.how == "mutate":
            view.own.pos[...] += 0.0 * heading[..., None] + 1e-3
        elif self.how == "global rng":
            heading += np.random.random((B, N))  # noqa: NPY002 (the point: a global generator)
        elif self.how == "batch":
            heading += B * 1e-3  # depends on how many episodes are played together
        elif self.how == "int":
            return np.zeros((B, N), np.int64), memory
        return heading, memory


@pytest.mark.parametrize(
    "how, message",
    [
        ("shape", r"headings of shape \(\d+, 3\); expected \(B, count\)"),
        ("int", "dtype int64; expected float64"),
        ("nan", "non-finite heading"),
        ("mutate", "changed its view"),
        ("global rng", "two runs with the same seed differ"),
        ("batch", "batch size 2 gives other results"),
    ],
)
def test_the_contract_check_says_what_is_broken(how, message):
    with pytest.raises(StrategyCheckError, match=message):
        check_strategy(Broken(how=how))


def test_a_memory_without_the_batch_axis_is_refused():
    @dataclass(frozen=True)
    class NoBatch(StrategyBase):
        team: ClassVar[str] = "defenders"
        record: ClassVar[tuple[str, ...]] = ("role",)

        def init_memory(self, game, start, rngs):
            return {"role": np.zeros(4)}

        def act(self, game, view, memory):
            return np.array(view.own.heading), memory

    with pytest.raises(StrategyCheckError, match="episode axis first"):
        check_strategy(NoBatch())


@kernel
def allocating_kernel(b, game, view, memory, options, scratch, heading):
    """Breaks the contract: allocates an array."""
    tmp = np.zeros(view.own.heading.shape[1])
    for i in range(tmp.shape[0]):
        heading[b, i] = tmp[i]


@dataclass(frozen=True)
class Allocating(StrategyBase):
    """A kernel strategy whose kernel allocates (not allowed: reference counting is off)."""

    team: ClassVar[str] = "defenders"

    def kernel(self, game):
        return StrategyKernel(allocating_kernel)


def test_a_kernel_that_does_not_compile_is_named(short):
    with pytest.raises(KernelError, match="allocating_kernel.*does not compile"):
        simulate(short, episodes=1, defenders=Allocating(), attacker="direct")


def test_a_kernel_must_be_defined_at_module_level():
    from uavintercept.compile.compose import kernel_reference

    @kernel
    def local(b, game, view, memory, options, scratch, heading):
        heading[b, 0] = 0.0

    with pytest.raises(KernelError, match="top level of a module"):
        kernel_reference(local)
    with pytest.raises(KernelError, match="not a Numba-compiled function"):
        kernel_reference(lambda b: b)


def test_the_scenario_round_trips_strategy_options(montecarlo):
    sc = montecarlo.replace(**{"attackers.strategy_options": {"a": 1, "b": [1.0, 2.0]}})
    assert Scenario.from_toml(sc.to_toml()) == sc
    assert load_scenario("seed-fig8").defenders.strategy_options is None


def test_examples_plugin_declares_its_entry_point():
    """The installable example plug-in (examples/plugin) names its strategies in the group."""
    import tomllib
    from pathlib import Path

    root = Path(__file__).parents[1] / "examples" / "plugin"
    meta = tomllib.loads((root / "pyproject.toml").read_text())
    assert meta["project"]["entry-points"][registry.GROUP] == {
        "weave": "uavintercept_weave:WeavingAttacker",
        "lead-pursuit": "uavintercept_weave.lead:LeadPursuit",
    }
    assert textwrap.dedent((root / "weave.toml").read_text()).count('strategy = "weave"') == 1


@pytest.mark.slow
def test_the_example_plugins_strategies_keep_the_contract(monkeypatch):
    """Both strategies of examples/plugin (imported from its sources: it need not be
    installed) pass check_strategy; the defenders' lead catches the literal attacker."""
    from pathlib import Path

    monkeypatch.syspath_prepend(str(Path(__file__).parents[1] / "examples" / "plugin" / "src"))
    from uavintercept_weave import WeavingAttacker
    from uavintercept_weave.lead import LeadPursuit

    for strategy in (LeadPursuit(), WeavingAttacker()):
        lines = check_strategy(strategy)
        assert len(lines) == 5 and "imperfect sensing and limited links" in lines[3]
    res = simulate(load_scenario("seed-montecarlo"), episodes=20, defenders=LeadPursuit(), record=0)
    assert (res.episodes.outcome == "captured").mean() >= 0.8
