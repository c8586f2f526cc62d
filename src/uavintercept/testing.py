"""Contract checks users run on their own strategies (as the test suite does on the built-ins).

``check_strategy(strategy)`` plays a few short episodes of a scenario against an opponent and
checks what the drivers rely on: the interface, the shapes and dtypes of memory and headings,
finite headings for every agent in play, that ``act`` leaves the view alone, determinism
under the seed, the same results for any batch size and any cut of a run into chunks, and,
for a strategy with a per-episode kernel, the same results from the fused driver as from
the batch path, on perfect sensing and on imperfect sensing with limited links (SPEC 12).
A broken strategy gets a :class:`StrategyCheckError` that says what is wrong
and how to fix it.
"""

from __future__ import annotations

import hashlib
from dataclasses import dataclass
from typing import Any

import numpy as np
import pandas as pd

from uavintercept.config.loading import load_scenario
from uavintercept.config.params import GameParams
from uavintercept.config.scenario import Scenario
from uavintercept.game.fused import kernels
from uavintercept.game.simulate import simulate
from uavintercept.records.recorder import memory_field
from uavintercept.strategies.base import TEAMS, StrategyKernel
from uavintercept.strategies.registry import build_strategy

OPPONENTS = {"defenders": "vo-evasion", "attackers": "voronoi-defense"}
CHECK_SCENARIO = "seed-montecarlo"
CHECK_T_MAX_S = 600.0  # long enough for detections and evasions, short enough to be quick
IMPERFECT = {  # SPEC 12: the views' own pictures differ from the network's (12.3-12.4)
    "defenders.sensor.p_detect": 0.8,
    "defenders.sensor.noise_km": 0.3,
    "tracking.filter": "kalman",
    "attackers.sensor.p_detect": 0.8,
    "comms.range_km": 40.0,
    "comms.delay_s": 2.0,
    "comms.loss": 0.2,
    "comms.attackers_range_km": 20.0,
}


class StrategyCheckError(AssertionError):
    """A strategy breaks the contract; the message says which part and how to fix it."""


@dataclass
class _Probe:
    """Wraps a strategy and checks every ``act`` call (the loop path plays it)."""

    inner: Any
    team: str
    record: tuple[str, ...]
    calls: int = 0  # (no kernel: the loop plays every call through here)

    def __getattr__(self, name: str):
        """The strategy's own optional hooks (``initial_headings``, ``describe``, ...), so the
        probe plays the strategy's game; never its kernel: every call goes through ``act``."""
        if name in ("kernel", "inner") or name.startswith("__"):
            raise AttributeError(name)
        return getattr(self.inner, name)

    def init_memory(self, game, start, rngs):
        memory = self.inner.init_memory(game, start, rngs)
        _check_memory(self.inner, memory, start, self.team, "init_memory")
        return memory

    def act(self, game, view, memory):
        before = _digest(view)
        out = self.inner.act(game, view, memory)
        name = type(self.inner).__name__
        if not (isinstance(out, tuple) and len(out) == 2):
            raise StrategyCheckError(
                f"{name}.act must return (headings, memory), got {type(out).__name__}"
            )
        heading, memory = out
        if _digest(view) != before:
            raise StrategyCheckError(
                f"{name}.act changed its view: a view is what the team knows, read-only; copy "
                "an array before changing it (np.array(view.x))"
            )
        B, n = view.own.heading.shape
        heading = np.asarray(heading)
        if heading.shape != (B, n):
            raise StrategyCheckError(
                f"{name}.act returned headings of shape {heading.shape}; expected (B, count) "
                f"= {(B, n)}: one desired heading per agent of the team, in radians"
            )
        if heading.dtype.kind != "f":
            raise StrategyCheckError(
                f"{name}.act returned headings of dtype {heading.dtype}; expected float64 radians"
            )
        live = view.own.active & ~view.done[:, None]
        if not np.isfinite(heading[live]).all():
            bad = np.argwhere(live & ~np.isfinite(heading))[0]
            raise StrategyCheckError(
                f"{name}.act returned a non-finite heading ({heading[tuple(bad)]}) for agent "
                f"{bad[1]} of episode row {bad[0]}, which is in play at t = "
                f"{view.time_s[bad[0]]} s"
            )
        _check_memory(self.inner, memory, None, self.team, "act", B)
        self.calls += 1
        return heading, memory

    def episode_columns(self, memory):
        return self.inner.episode_columns(memory)


def _digest(value) -> str:
    h = hashlib.sha256()
    for leaf in _leaves(value):
        h.update(np.ascontiguousarray(leaf).tobytes())
    return h.hexdigest()


def _leaves(value):
    if isinstance(value, np.ndarray):
        yield value
    elif isinstance(value, tuple | list):
        for v in value:
            yield from _leaves(v)
    elif isinstance(value, dict):
        for v in value.values():
            yield from _leaves(v)


def _check_memory(strategy, memory, start, team: str, where: str, B: int | None = None) -> None:
    name = type(strategy).__name__
    if B is None:
        B = start.time_s.shape[0]
    if not isinstance(memory, tuple | dict):
        raise StrategyCheckError(
            f"{name}.{where} must return its memory as a NamedTuple of batched arrays (or () "
            f"for none), got {type(memory).__name__}"
        )
    for leaf in _leaves(memory):
        if leaf.ndim == 0 or leaf.shape[0] != B:
            raise StrategyCheckError(
                f"{name}.{where}: every memory array has the episode axis first, (B, ...) "
                f"with B = {B}; got an array of shape {leaf.shape}"
            )
    for key in strategy.record:
        try:
            value = np.asarray(memory_field(memory, key))
        except (AttributeError, KeyError, TypeError):
            raise StrategyCheckError(
                f"{name}.record names {key!r}, which its memory does not hold"
            ) from None
        if value.ndim < 2 or value.shape[0] != B:
            raise StrategyCheckError(
                f"{name}.record: memory field {key!r} has shape {value.shape}; a recorded "
                f"field is (B, count, ...) with B = {B}"
            )


def _tables_equal(a, b, what: str, name: str) -> None:
    for table in ("episodes", "attackers", "detections"):
        x, y = getattr(a, table), getattr(b, table)
        try:
            pd.testing.assert_frame_equal(x.reset_index(drop=True), y.reset_index(drop=True))
        except AssertionError as err:
            first = str(err).strip().splitlines()[:4]
            raise StrategyCheckError(
                f"{name}: {what} ({table} differ: {' '.join(first)}). A strategy must depend "
                "only on its view, its memory and the episode's generator (rngs[b]), never "
                "on the batch it is in or on global state"
            ) from None


def check_strategy(
    strategy,
    scenario: Scenario | str | None = None,
    *,
    opponent: str | Any | None = None,
    episodes: int = 6,
    seed: int = 7,
) -> list[str]:
    """Check a strategy against the contract of ``docs/writing-a-strategy.md``.

    Args:
        strategy: the strategy object (``team`` says which side it plays).
        scenario: a Scenario or a preset name (default ``seed-montecarlo`` cut to 600 s).
        opponent: the other side's strategy, a name or an object (default ``vo-evasion``
            for defenders, ``voronoi-defense`` for attackers).
        episodes: episodes per run (at least 3).
        seed: the runs' seed.

    Returns:
        The checks that passed, one line each.

    Raises:
        StrategyCheckError: the first check that fails, saying what is wrong.
    """
    name = type(strategy).__name__
    team = getattr(strategy, "team", None)
    if team not in TEAMS:
        raise StrategyCheckError(
            f"{name}.team must be 'defenders' or 'attackers' (a class attribute), got {team!r}"
        )
    record = getattr(strategy, "record", ())
    if not (isinstance(record, tuple) and all(isinstance(k, str) for k in record)):
        raise StrategyCheckError(f"{name}.record must be a tuple of memory field names")
    for method in ("init_memory", "act", "episode_columns"):
        if not callable(getattr(strategy, method, None)):
            raise StrategyCheckError(
                f"{name} has no {method}(): derive it from uavintercept.StrategyBase, which "
                "provides the defaults"
            )
    if episodes < 3:
        raise ValueError(f"episodes = {episodes}: check_strategy needs at least 3")
    if scenario is None or isinstance(scenario, str):
        scenario = load_scenario(scenario or CHECK_SCENARIO).replace(t_max_s=CHECK_T_MAX_S)
    other = "attackers" if team == "defenders" else "defenders"
    opponent = opponent or OPPONENTS[team]
    if isinstance(opponent, str):
        opponent = build_strategy(opponent, other, scenario)
    sides = {team: strategy, other: opponent}
    passed = []

    probe = _Probe(strategy, team, record)
    probe_sides = {team: probe, other: opponent}
    # the probe has no kernel: this run is also the strategy's batch path (its ``act``)
    probed = simulate(scenario, episodes=episodes, seed=seed, record=0, **_kw(probe_sides))
    passed.append(
        f"interface, memory and headings: shapes, dtypes, finite headings, the view left "
        f"alone ({probe.calls} calls of act)"
    )

    first = simulate(scenario, episodes=episodes, seed=seed, record=0, **_kw(sides))
    again = simulate(scenario, episodes=episodes, seed=seed, record=0, **_kw(sides))
    _tables_equal(first, again, "two runs with the same seed differ", name)
    passed.append("deterministic under the seed")

    small = simulate(scenario, episodes=episodes, seed=seed, record=0, batch_size=2,
                     **_kw(sides))  # fmt: skip
    _tables_equal(first, small, "batch size 2 gives other results than one batch", name)
    cut = episodes // 2
    parts = [
        simulate(
            scenario,
            episodes=n,
            seed=seed,
            record=0,
            first_episode=k,
            total_episodes=episodes,
            **_kw(sides),
        )  # fmt: skip
        for k, n in ((0, cut), (cut, episodes - cut))
    ]
    joined = type(first).combine(
        [{t: getattr(p, t) for t in ("episodes", "attackers", "detections")} for p in parts],
        None, first.scenario, seed, wall_s=0.0, agent_steps=0,
    )  # fmt: skip
    _tables_equal(first, joined, "a run cut into two chunks gives other results", name)
    passed.append("the same results for any batch size and any cut into chunks")

    imperfect = scenario.replace(**IMPERFECT)
    before = probe.calls
    noisy = simulate(imperfect, episodes=episodes, seed=seed, record=0, **_kw(probe_sides))
    passed.append(
        f"imperfect sensing and limited links (SPEC 12: each defender's own picture in the "
        f"view): the same checks ({probe.calls - before} calls of act)"
    )

    game = GameParams.from_scenario(scenario)
    k = strategy.kernel(game) if callable(getattr(strategy, "kernel", None)) else None
    if k is not None:
        if not isinstance(k, StrategyKernel):
            raise StrategyCheckError(
                f"{name}.kernel() must return a uavintercept.StrategyKernel (or None), got "
                f"{type(k).__name__}"
            )
        if kernels(sides["defenders"], sides["attackers"], game) is None:
            passed.append("kernel: the opponent has none, so the fused driver was not tried")
        else:
            _tables_equal(first, probed, "the fused driver and the batch path differ", name)
            fused = simulate(imperfect, episodes=episodes, seed=seed, record=0, **_kw(sides))
            _tables_equal(
                fused, noisy, "with imperfect sensing and limited links, the fused driver and "
                "the batch path differ", name,
            )  # fmt: skip
            passed.append("kernel: the fused driver equals the batch path (also on SPEC 12)")
    return passed


def _kw(sides: dict) -> dict:
    return {"defenders": sides["defenders"], "attacker": sides["attackers"]}
