"""Monte Carlo experiments: paired designs (protocol P1, SPEC 6(c)), chunked and resumable.

A paired design runs every episode k twice, once per arm, from the same initial state and the
same random stream ``SeedSequence([seed, k])`` (common random numbers). Each finished chunk of
each arm is written atomically as ``chunks/<arm>-<first>.parquet``, carrying its identity
(scenario hash, design, arm, seed, episode range, version) and a checksum of its rows
(``records.integrity``); a rerun into the same directory verifies the chunks already there,
skips them and gives the same final table. A chunk that is foreign (of another experiment),
truncated or altered, an unexpected file in ``chunks/``, or a damaged ``experiment.json`` is
refused by name; ``force`` recomputes a damaged chunk and starts afresh a directory that holds
another experiment. The directory is an ``experiment`` (``records.output``): a ``run`` never
overwrites it, and it never overwrites a run or a file it did not write.

The design's seed is the scenario's ``experiment.seed`` (or ``seed=``), not its ``seed``,
which is the seed of ``simulate`` and ``uavintercept run``.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass
from pathlib import Path

import pandas as pd

from uavintercept.config import limits
from uavintercept.config.scenario import Scenario, ScenarioError, checked_seed
from uavintercept.defaults import DEFAULT_CHUNK
from uavintercept.errors import DamagedFileError
from uavintercept.experiments import directory
from uavintercept.experiments.stats import pair_arms, paired_statistics
from uavintercept.files import write_atomically
from uavintercept.game.simulate import simulate, with_strategies
from uavintercept.records.integrity import identity_of, scenario_digest, write_table
from uavintercept.records.results import to_json
from uavintercept.version import __version__


@dataclass(frozen=True)
class Arm:
    """One arm of a design: a name and the scenario changes that define it."""

    name: str
    changes: dict


# what a design needs of the attacker strategy to make its arms differ
DESIGN_ATTACKERS = {"evasion": ("vo-evasion",)}
DESIGNS: dict[str, tuple[Arm, Arm]] = {
    # SPEC 6(c)-2: evade = True and evade = False, everything else identical
    "evasion": (
        Arm("evasion", {"evasion.enabled": True}),
        Arm("no_evasion", {"evasion.enabled": False}),
    ),
}


@dataclass
class ExperimentResults:
    """A finished experiment: the long table (one row per episode and arm) and statistics."""

    episodes: pd.DataFrame
    pairs: pd.DataFrame
    statistics: dict
    out: Path


def _design(paired: str) -> tuple[Arm, Arm]:
    if paired not in DESIGNS:
        raise ScenarioError(f"--paired {paired}: unknown design; choose from {', '.join(DESIGNS)}")
    return DESIGNS[paired]


def _manifest(scenario: Scenario, paired: str, episodes: int, seed: int, chunk: int) -> dict:
    return {
        "package": "uavintercept",
        "version": __version__,
        "scenario_name": scenario.name,
        "scenario_sha256": scenario_digest(scenario),
        "paired": paired,
        "episodes": episodes,
        "seed": seed,
        "chunk_size": chunk,
    }


def run_experiment(
    scenario: Scenario,
    *,
    out: Path,
    paired: str = "evasion",
    episodes: int | None = None,
    seed: int | None = None,
    chunk_size: int = DEFAULT_CHUNK,
    force: bool = False,
    on_chunk: Callable[[int, int], None] | None = None,
) -> ExperimentResults:
    """Run (or resume) a paired experiment and write its tables and statistics.

    Args:
        scenario: the base scenario; each arm applies its changes to it.
        out: the experiment directory.
        paired: the design name (``"evasion"``: evasion on versus off).
        episodes: pairs to run (default ``scenario.experiment.pairs``).
        seed: design seed (default ``scenario.experiment.seed``; the scenario's ``seed`` is
            that of ``simulate`` and is not used here).
        chunk_size: episodes per chunk file.
        force: start afresh in a directory that holds a different experiment, and compute
            again a chunk that is damaged or foreign (without it, both are refused).
        on_chunk: progress callback (chunks done, chunks in all).

    Returns:
        ExperimentResults; also writes ``episodes.parquet``, ``pairs.parquet`` and
        ``statistics.json`` into ``out``.
    """
    arms = _design(paired)
    n = episodes if episodes is not None else scenario.experiment.pairs
    limits.check_int(n, "episodes", 1, limits.MAX_EPISODES)
    limits.check_int(chunk_size, "chunk_size", 1, limits.MAX_EPISODES)
    seed = scenario.experiment.seed if seed is None else checked_seed(seed)
    out = Path(out)
    arm_scenarios = [scenario.replace(**arm.changes) for arm in arms]
    for sc in arm_scenarios:  # fail on a bad strategy name or setting before writing anything
        with_strategies(sc)
    if scenario.attackers.strategy not in DESIGN_ATTACKERS[paired]:
        raise ScenarioError(
            f"--paired {paired}: the attacker strategy '{scenario.attackers.strategy}' ignores "
            f"the design's switch, so both arms would be identical; use "
            + " or ".join(DESIGN_ATTACKERS[paired])
        )
    agents = scenario.defenders.count + scenario.attackers.count
    limits.warn_if_large(
        episodes=2 * n, steps=scenario.steps, agents=agents, what="this experiment"
    )
    manifest = _manifest(scenario, paired, n, seed, chunk_size)
    directory.prepare(out, manifest, force)
    starts = list(range(0, n, chunk_size))
    names = {f"{arm.name}-{first:06d}.parquet" for arm in arms for first in starts}
    directory.check_chunk_names(out / directory.CHUNKS, names, force)
    plan = [  # every chunk, with the verified table of those already there (None: missing)
        (arm, sc, first, min(chunk_size, n - first))
        for arm, sc in zip(arms, arm_scenarios, strict=True)
        for first in starts
    ]
    stored = [  # all verified before any is computed: a damaged one is refused at once
        directory.stored_chunk(
            directory.chunk_path(out, arm, first),
            directory.chunk_identity(manifest, arm.name, first, count),
            force,
        )
        for arm, _, first, count in plan
    ]
    parts = []
    for done, ((arm, arm_scenario, first, count), table) in enumerate(
        zip(plan, stored, strict=True), 1
    ):
        if table is None:
            res = simulate(
                arm_scenario,
                episodes=count,
                seed=seed,
                first_episode=first,
                total_episodes=n,
                record=0,
            )
            table = res.episodes.assign(arm=arm.name)
            write_table(
                table,
                directory.chunk_path(out, arm, first),
                directory.chunk_identity(manifest, arm.name, first, count),
            )
        parts.append(table)
        if on_chunk is not None:
            on_chunk(done, len(plan))
    return collect(out, arms, parts)


def collect(
    out: Path, arms: tuple[Arm, Arm], parts: list[pd.DataFrame] | None = None
) -> ExperimentResults:
    """Join the chunks of a finished experiment (``parts``, or those in ``out/chunks``, each
    verified against the manifest) and compute and write its tables and statistics."""
    out = Path(out)
    if parts is None:
        manifest = directory.read_manifest(out)
        if manifest is None:
            raise DamagedFileError(
                f"{out / directory.MANIFEST}: missing; not a finished experiment"
            )
        n, size = manifest["episodes"], manifest["chunk_size"]
        parts = []
        for arm in arms:
            for first in range(0, n, size):
                count = min(size, n - first)
                path = directory.chunk_path(out, arm, first)
                table = directory.stored_chunk(
                    path, directory.chunk_identity(manifest, arm.name, first, count), False
                )
                if table is None:
                    raise DamagedFileError(f"{path}: missing; resume the experiment to compute it")
                parts.append(table)
    table = pd.concat(parts, ignore_index=True)
    table = table.sort_values(["arm", "episode"], kind="stable").reset_index(drop=True)
    a, b = arms[0].name, arms[1].name
    pairs = pair_arms(table, (a, b), shared=("attacker_start_bearing_deg",))
    stats = paired_statistics(pairs, a, b)
    identity = identity_of(format="uavintercept-experiment-table", experiment=str(out.name))
    write_table(table, out / "episodes.parquet", identity)
    write_table(pairs, out / "pairs.parquet", identity)
    write_atomically(out / "statistics.json", to_json(stats))
    return ExperimentResults(table, pairs, stats, out)
