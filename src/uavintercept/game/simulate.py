"""``simulate``: scenario in, per-episode results out (the library's main entry point)."""

from __future__ import annotations

import time
from collections.abc import Callable
from pathlib import Path

import numpy as np

from uavintercept.config import limits
from uavintercept.config.params import GameParams
from uavintercept.config.scenario import Scenario, ScenarioError, checked_seed
from uavintercept.defaults import DEFAULT_BATCH
from uavintercept.game.initial import initial_state
from uavintercept.game.loop import rollout
from uavintercept.game.state import GameState
from uavintercept.records.integrity import scenario_digest
from uavintercept.records.results import Results, tables_from_rollout
from uavintercept.records.store import ChunkWriter
from uavintercept.records.trajectory import Recorder, Trajectories
from uavintercept.strategies import build_strategy


def with_strategies(
    scenario: Scenario, attacker: str | None = None, defenders: str | None = None
) -> Scenario:
    """The scenario with its strategy names replaced (validated)."""
    changes = {}
    if attacker is not None:
        changes["attackers.strategy"] = attacker
    if defenders is not None:
        changes["defenders.strategy"] = defenders
    return scenario.replace(**changes) if changes else scenario


def simulate(
    scenario: Scenario,
    *,
    episodes: int = 1,
    seed: int | None = None,
    attacker: str | None = None,
    defenders: str | None = None,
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
        attacker, defenders: strategy names overriding the scenario's.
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
            ``index.json``, see ``trajectory_store``) as soon as the chunk finishes, and
            dropped from memory. Default: kept in memory and joined at the end.
        fuse: use the fused kernel where the strategies have one (``uavintercept.game.fused``);
            ``False`` plays the Python loop (the same numbers, slower).

    Returns:
        Results with ``.episodes`` (a DataFrame, one row per episode) and ``.trajectories``:
        a ``Trajectories`` in memory, or with ``trajectories_to`` a lazy ``TrajectoryStore``
        over the directory (the same ``episodes``, ``column``, ``steps`` and ``episode``);
        None when no episode was recorded.

    Raises:
        ScenarioError: a bad count, batch size, seed or recorded episode (the limits of
            ``config.limits``: checked before any work starts).
        FileExistsError: ``trajectories_to`` exists and is not an empty directory.
    """
    limits.check_run(episodes=episodes, batch_size=batch_size, first_episode=first_episode)
    limits.check_record(record, episodes)
    scenario = with_strategies(scenario, attacker, defenders)
    seed = scenario.seed if seed is None else checked_seed(seed)
    if total_episodes is not None:
        limits.check_int(total_episodes, "total_episodes", first_episode + episodes, 2**63 - 1)
    agents = scenario.defenders.count + scenario.attackers.count
    limits.warn_if_large(episodes=episodes, steps=scenario.steps, agents=agents)
    params = GameParams.from_scenario(scenario)
    strat_d = build_strategy(scenario.defenders.strategy, "defenders", scenario)
    strat_a = build_strategy(scenario.attackers.strategy, "attackers", scenario)
    ids = np.arange(first_episode, first_episode + episodes)
    total = total_episodes or first_episode + episodes
    wanted = _recorded(record, ids)
    identity = {"scenario_sha256": scenario_digest(scenario), "seed": seed}
    writer = None if trajectories_to is None else ChunkWriter(trajectories_to, identity=identity)
    started = time.perf_counter()
    parts, trajs, steps_done, agent_steps = [], [], 0, 0
    chunks = _batches(ids, wanted, batch_size)
    for chunk in chunks:
        state, rngs = initial_state(params, chunk, total, seed)
        state = strategy_headings(params, state, strat_d, strat_a)
        rows = np.flatnonzero(np.isin(chunk, wanted))
        recorder = (
            Recorder(rows, chunk[rows], strat_d.record, strat_a.record) if len(rows) else None
        )
        done_before = steps_done

        def report(step: int, _state, base=done_before) -> None:
            on_step(base + step, params.steps * len(chunks))

        # (without a callback the fused kernel plays the batch in one call, not in windows)
        progress = report if on_step is not None else None
        out = rollout(params, strat_d, strat_a, state, rngs, recorder, progress, fuse)
        steps_done += params.steps
        parts.append(
            tables_from_rollout(params, out, state.attackers.pos, chunk, seed, strat_d, strat_a)
        )
        agent_steps += int(np.round(out.final.time_s / params.dt).sum()) * (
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
        wall_s=time.perf_counter() - started,
        agent_steps=agent_steps,
    )
    for team, strat in (("defenders", strat_d), ("attackers", strat_a)):
        describe = getattr(strat, "describe", None)
        if describe is not None:
            res.extra[team] = describe()
    return res


def strategy_headings(params: GameParams, state: GameState, strat_d, strat_a) -> GameState:
    """Start headings chosen by a strategy (``initial_headings``) where the scenario gives none."""
    teams = {}
    for name, strat in (("defenders", strat_d), ("attackers", strat_a)):
        team = getattr(state, name)
        chooser = getattr(strat, "initial_headings", None)
        if chooser is not None and getattr(params.scenario, name).start_heading_deg is None:
            team = team._replace(heading=np.ascontiguousarray(chooser(params, state), np.float64))
        teams[name] = team
    return state._replace(**teams)


def _batches(ids: np.ndarray, wanted: np.ndarray, batch_size: int) -> list[np.ndarray]:
    """Chunks of ``batch_size`` episodes, each split into its recorded and other episodes.

    A recording needs the state of every step, which the fused kernel gives one step per
    call (``fused.play``); the other episodes of the chunk run at full speed apart. Batch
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
