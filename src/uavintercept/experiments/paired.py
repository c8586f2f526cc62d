"""Monte Carlo experiments: paired designs (protocol P1, SPEC 6(c)), chunked and resumable.

A paired design runs every episode k twice, once per arm, from the same initial state and the
same random stream ``SeedSequence([seed, k])`` (common random numbers). Each finished chunk of
each arm is written atomically as ``chunks/<arm>-<first>.parquet``; a rerun into the same
directory skips the chunks already there and gives the same final table. A directory holding
an experiment of another scenario, design or package version is refused unless ``force``.
"""

from __future__ import annotations

import hashlib
import json
import os
import shutil
from collections.abc import Callable
from dataclasses import dataclass
from pathlib import Path

import pandas as pd

from uavintercept import __version__
from uavintercept.config.scenario import Scenario, ScenarioError, checked_seed
from uavintercept.defaults import DEFAULT_CHUNK
from uavintercept.experiments.stats import paired_statistics
from uavintercept.game.simulate import simulate, with_strategies
from uavintercept.records.output import MARKER, OutputError, check_output_dir
from uavintercept.records.results import to_json

MANIFEST = "experiment.json"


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
    toml = scenario.to_toml()
    return {
        "package": "uavintercept",
        "version": __version__,
        "scenario_name": scenario.name,
        "scenario_sha256": hashlib.sha256(toml.encode()).hexdigest(),
        "paired": paired,
        "episodes": episodes,
        "seed": seed,
        "chunk_size": chunk,
    }


def _prepare(out: Path, manifest: dict, force: bool) -> None:
    """Create ``out`` or check that it holds the same experiment (else refuse or wipe)."""
    path = out / MANIFEST
    check_output_dir(out)  # a file, or a non-empty directory that is not ours: refused
    if out.is_dir() and any(out.iterdir()):
        old = json.loads(path.read_text()) if path.exists() else {}
        if old != manifest and not force:
            diff = [k for k in manifest if old.get(k) != manifest[k]]
            raise OutputError(
                f"--out {out}: holds results of a different experiment (differs in "
                f"{', '.join(diff)}); refusing to resume. Use --force to start it afresh"
            )
        if old != manifest:
            shutil.rmtree(out)
    (out / "chunks").mkdir(parents=True, exist_ok=True)
    (out / MARKER).write_text(f"uavintercept {__version__}\n")
    path.write_text(json.dumps(manifest, indent=2))


def _write_atomic(df: pd.DataFrame, path: Path) -> None:
    tmp = path.with_name(f".{path.name}.tmp")
    df.to_parquet(tmp, index=False)
    os.replace(tmp, path)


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
        seed: design seed (default ``scenario.experiment.seed``).
        chunk_size: episodes per chunk file.
        force: start afresh in a directory that holds a different experiment.
        on_chunk: progress callback (chunks done, chunks in all).

    Returns:
        ExperimentResults; also writes ``episodes.parquet``, ``pairs.parquet`` and
        ``statistics.json`` into ``out``.
    """
    arms = _design(paired)
    n = episodes if episodes is not None else scenario.experiment.pairs
    seed = scenario.experiment.seed if seed is None else checked_seed(seed)
    if n < 1 or chunk_size < 1:
        raise ScenarioError(f"episodes = {n}, chunk_size = {chunk_size}: both must be >= 1")
    if scenario.attackers.strategy not in DESIGN_ATTACKERS[paired]:
        raise ScenarioError(
            f"--paired {paired}: the attacker strategy '{scenario.attackers.strategy}' ignores "
            f"the design's switch, so both arms would be identical; use "
            + " or ".join(DESIGN_ATTACKERS[paired])
        )
    out = Path(out)
    arm_scenarios = [scenario.replace(**arm.changes) for arm in arms]
    for sc in arm_scenarios:  # fail on a bad strategy name or setting before writing anything
        with_strategies(sc)
    _prepare(out, _manifest(scenario, paired, n, seed, chunk_size), force)
    starts = list(range(0, n, chunk_size))
    total, done = len(starts) * len(arms), 0
    for arm, arm_scenario in zip(arms, arm_scenarios, strict=True):
        for first in starts:
            path = out / "chunks" / f"{arm.name}-{first:06d}.parquet"
            if not path.exists():
                res = simulate(
                    arm_scenario,
                    episodes=min(chunk_size, n - first),
                    seed=seed,
                    first_episode=first,
                    total_episodes=n,
                    record=0,
                )
                _write_atomic(res.episodes.assign(arm=arm.name), path)
            done += 1
            if on_chunk is not None:
                on_chunk(done, total)
    return collect(out, arms)


def collect(out: Path, arms: tuple[Arm, Arm]) -> ExperimentResults:
    """Join the chunks of a finished experiment and compute its statistics."""
    parts = sorted((out / "chunks").glob("*.parquet"))
    table = pd.concat([pd.read_parquet(p) for p in parts], ignore_index=True)
    table = table.sort_values(["arm", "episode"], kind="stable").reset_index(drop=True)
    a, b = arms[0].name, arms[1].name
    wide = table.pivot(index="episode", columns="arm")
    pairs = pd.DataFrame(
        {
            "episode": wide.index.to_numpy(),
            f"outcome_{a}": wide[("outcome", a)].to_numpy(),
            f"outcome_{b}": wide[("outcome", b)].to_numpy(),
            f"end_time_s_{a}": wide[("end_time_s", a)].to_numpy(),
            f"end_time_s_{b}": wide[("end_time_s", b)].to_numpy(),
            "attacker_start_bearing_deg": wide[("attacker_start_bearing_deg", a)].to_numpy(),
        }
    )
    stats = paired_statistics(pairs, a, b)
    _write_atomic(table, out / "episodes.parquet")
    _write_atomic(pairs, out / "pairs.parquet")
    (out / "statistics.json").write_text(to_json(stats))
    return ExperimentResults(table, pairs, stats, out)
