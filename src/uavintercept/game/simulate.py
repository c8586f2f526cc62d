"""``simulate``: scenario in, per-episode results out (the library's main entry point)."""

from __future__ import annotations

import time
from collections.abc import Callable
from pathlib import Path

import numpy as np

from uavintercept.compile.clock import CompileClock
from uavintercept.config import limits
from uavintercept.config.params import GameParams
from uavintercept.config.scenario import Scenario, ScenarioError, checked_seed
from uavintercept.defaults import DEFAULT_BATCH
from uavintercept.game.initial import initial_state
from uavintercept.game.loop import rollout
from uavintercept.records.chunk_writer import ChunkWriter
from uavintercept.records.integrity import scenario_digest
from uavintercept.records.recorder import Recorder
from uavintercept.records.results import Results, tables_from_rollout
from uavintercept.records.trajectory import Trajectories
from uavintercept.state import GameState
from uavintercept.strategies import build_strategy, name_of
from uavintercept.strategies.base import Strategy

StrategyArg = str | Strategy | None


def with_strategies(
    scenario: Scenario, attacker: StrategyArg = None, defenders: StrategyArg = None
) -> tuple[Scenario, Strategy, Strategy]:
    """The scenario with its strategies replaced, and the two strategies.

    Args:
        scenario: the scenario.
        attacker, defenders: a strategy name (built in, registered or a plug-in), a strategy
            object, or None for the scenario's own.

    Returns:
        The scenario naming the strategies that play (a strategy object is named by its
        registered name, else by a ``"module:Class"`` reference), then the defenders' and
        the attackers' strategy.

    Raises:
        ScenarioError: an unknown name, a strategy of the other team, or bad options.
    """
    built = {}
    changes = {}
    for team, given in (("defenders", defenders), ("attackers", attacker)):
        if given is None or isinstance(given, str):
            if given is not None:
                changes[f"{team}.strategy"] = given
            continue
        if getattr(given, "team", None) != team:
            raise ScenarioError(
                f"{team}: {type(given).__name__} is not a strategy for the {team} "
                f"(its team is {getattr(given, 'team', None)!r})"
            )
        built[team] = given
        changes[f"{team}.strategy"] = name_of(given)
        changes[f"{team}.strategy_options"] = None
    if changes:
        scenario = scenario.replace(**changes)
    for team in ("defenders", "attackers"):
        if team not in built:
            cfg = getattr(scenario, team)
            built[team] = build_strategy(cfg.strategy, team, scenario, cfg.strategy_options)
    return scenario, built["defenders"], built["attackers"]


def simulate(
    scenario: Scenario,
    *,
    episodes: int = 1,
    seed: int | None = None,
    attacker: StrategyArg = None,
    defenders: StrategyArg = None,
    record: int | list[int] | None = None,
    batch_size: int = DEFAULT_BATCH,
    first_episode: int = 0,
    total_episodes: int | None = None,
    on_step: Callable[[int, int], None] | None = None,
    trajectories_to: Path | str | None = None,
    fuse: bool = True,
) -> Results:
    """Run ``episodes`` episodes of ``scenario``.

    Args:
        scenario: a validated Scenario (``load_scenario``).
        episodes: number of episodes.
        seed: the run's seed (default ``scenario.seed``); episode k draws from
            ``SeedSequence([seed, k])`` whatever the batch size.
        attacker, defenders: strategies overriding the scenario's: a name (built in,
            registered with ``register_strategy``, or an installed plug-in) or a strategy
            object (see ``docs/writing-a-strategy.md``).
        record: episodes whose trajectories are kept: a count (the first ones) or a list of
            episode numbers; default all episodes up to 10, else the first one.
        batch_size: episodes simulated together (changes speed, never results); with
            ``trajectories_to``, also the most episodes whose recording is in memory at once.
        first_episode: number of the first episode (for chunked experiments).
        total_episodes: episode count of the whole design, for the bearing stratification
            (default ``first_episode + episodes``).
        on_step: progress callback (steps done, steps at most); changes no number.
        trajectories_to: a new or empty directory to stream the recording into: each
            chunk's recorded episodes are written there (``chunk-NNNNN.npz`` and
            ``index.json``, see ``records.store``) as soon as the chunk finishes, and
            dropped from memory. Default: kept in memory and joined at the end.
        fuse: play the fused driver where both strategies provide a kernel
            (``game.fused``); ``False`` plays the Python loop (the same numbers, slower).

    Returns:
        Results with ``.episodes`` (a DataFrame, one row per episode) and ``.trajectories``:
        a ``Trajectories`` in memory, or with ``trajectories_to`` a lazy ``TrajectoryStore``
        over the directory (the same ``episodes``, ``column``, ``steps`` and ``episode``);
        None when no episode was recorded. ``.scenario`` names the strategies that played.

    Raises:
        ScenarioError: a bad count, batch size, seed, recorded episode or strategy (the
            limits of ``config.limits``: checked before any work starts).
        FileExistsError: ``trajectories_to`` exists and is not an empty directory.
    """
    limits.check_run(episodes=episodes, batch_size=batch_size, first_episode=first_episode)
    limits.check_record(record, episodes)
    scenario, strat_d, strat_a = with_strategies(scenario, attacker, defenders)
    seed = scenario.seed if seed is None else checked_seed(seed)
    if total_episodes is not None:
        limits.check_int(total_episodes, "total_episodes", first_episode + episodes, 2**63 - 1)
    agents = scenario.defenders.count + scenario.attackers.count
    limits.warn_if_large(episodes=episodes, steps=scenario.steps, agents=agents)
    game = GameParams.from_scenario(scenario)
    ids = np.arange(first_episode, first_episode + episodes)
    total = total_episodes or first_episode + episodes
    wanted = _recorded(record, ids)
    identity = {"scenario_sha256": scenario_digest(scenario), "seed": seed}
    writer = None if trajectories_to is None else ChunkWriter(trajectories_to, identity=identity)
    started = time.perf_counter()
    with CompileClock() as clock:  # (compilation is timed apart from the run)
        parts, trajs, steps_done, agent_steps = [], [], 0, 0
        chunks = _batches(ids, wanted, batch_size)
        for chunk in chunks:
            state, rngs = initial_state(scenario, game, chunk, total, seed)
            state = strategy_headings(scenario, game, state, strat_d, strat_a)
            rows = np.flatnonzero(np.isin(chunk, wanted))
            recorder = (
                Recorder(rows, chunk[rows], strat_d.record, strat_a.record) if len(rows) else None
            )
            done_before = steps_done

            def report(step: int, _state, base=done_before) -> None:
                on_step(base + step, game.steps * len(chunks))

            # (without a callback the fused kernel plays the batch in one call, not in windows)
            progress = report if on_step is not None else None
            out = rollout(game, strat_d, strat_a, state, rngs, recorder, progress, fuse)
            steps_done += game.steps
            parts.append(
                tables_from_rollout(game, out, state.attackers.pos, chunk, seed, strat_d, strat_a)
            )
            agent_steps += int(np.round(out.final.time_s / game.dt).sum()) * (
                scenario.defenders.count + scenario.attackers.count
            )
            if recorder is not None and writer is not None:
                writer.write(recorder.result())  # never bound here: freed before the next chunk
            elif recorder is not None:
                trajs.append(recorder.result())
            recorder = out = None
    res = Results.combine(
        parts,
        Trajectories.concat(trajs) if writer is None else writer.close(),
        scenario,
        seed,
        wall_s=time.perf_counter() - started - clock.seconds,
        agent_steps=agent_steps,
    )
    res.compile_s = clock.seconds
    for team, strat in (("defenders", strat_d), ("attackers", strat_a)):
        describe = getattr(strat, "describe", None)
        if describe is not None:
            res.extra[team] = describe()
    return res


def strategy_headings(
    scenario: Scenario, game: GameParams, state: GameState, strat_d, strat_a
) -> GameState:
    """Start headings chosen by a strategy (``initial_headings``) where the scenario gives none."""
    teams = {}
    for name, strat in (("defenders", strat_d), ("attackers", strat_a)):
        team = getattr(state, name)
        chooser = getattr(strat, "initial_headings", None)
        if chooser is not None and getattr(scenario, name).start_heading_deg is None:
            team = team._replace(heading=np.ascontiguousarray(chooser(game, state), np.float64))
        teams[name] = team
    return state._replace(**teams)


def _batches(ids: np.ndarray, wanted: np.ndarray, batch_size: int) -> list[np.ndarray]:
    """Chunks of ``batch_size`` episodes, each split into its recorded and other episodes.

    A recording needs the state of every step, which the fused kernel gives one step per
    call (``fused.run_driver``); the other episodes of the chunk run at full speed apart. Batch
    composition changes no number.
    """
    out = []
    for k in range(0, len(ids), batch_size):
        chunk = ids[k : k + batch_size]
        kept = np.isin(chunk, wanted)
        out += [part for part in (chunk[kept], chunk[~kept]) if len(part)]
    return out


def _recorded(record: int | list[int] | None, ids: np.ndarray) -> np.ndarray:
    if record is None:
        return ids if len(ids) <= 10 else ids[:1]
    if isinstance(record, int):
        if record < 0:
            raise ScenarioError(f"record = {record}: must be a count >= 0 or a list of episodes")
        return ids[:record]
    missing = sorted(set(record) - set(ids.tolist()))
    if missing:
        raise ScenarioError(f"record: episodes {missing} are not in this run ({ids[0]}..{ids[-1]})")
    return np.asarray(record, dtype=np.int64)
