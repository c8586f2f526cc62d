"""Per-episode and per-attacker tables and the run's summary (SPEC 6(b), 10.1).

Columns carry their units. Every value of one attacker is kept in the ``attackers`` table;
an ``episodes`` column that combines the attackers says how (``EPISODE_COLUMNS``: "earliest
over the attackers", "the last capture", ...), so with one attacker it is that attacker's
value. ``OUTCOMES`` says what each outcome means; ``docs/outputs.md`` documents every column
(tests/test_outputs_doc.py checks that it names each one).
"""

from __future__ import annotations

import json
import math
from dataclasses import dataclass, field
from typing import TYPE_CHECKING

import numpy as np
import pandas as pd

from uavintercept.config.scenario import Scenario
from uavintercept.libm import arctan2
from uavintercept.records.columns import ATTACKER_COLUMNS, EPISODE_COLUMNS, OUTCOMES  # noqa: F401
from uavintercept.records.json_safe import finite
from uavintercept.records.store import TrajectoryStore
from uavintercept.records.trajectory import Trajectories
from uavintercept.state import Outcome
from uavintercept.version import __version__

if TYPE_CHECKING:
    from uavintercept.config.params import GameParams
    from uavintercept.state import Rollout

LABELS = np.array([o.label for o in Outcome])


def _first_time(a: np.ndarray, axis: int) -> np.ndarray:
    """Earliest time along ``axis`` ignoring nan (never), nan where all are nan."""
    earliest = np.min(np.where(np.isnan(a), np.inf, a), axis=axis)
    return np.where(np.isinf(earliest), np.nan, earliest)


def start_bearings_deg(params: GameParams, start_pos: np.ndarray) -> np.ndarray:
    """(B, M) bearings of the attackers' starts from the protected area's centre, degrees."""
    rel = start_pos - params.center
    return np.degrees(arctan2(rel[..., 1], rel[..., 0]))


def episode_columns(
    params: GameParams,
    out: Rollout,
    start_pos: np.ndarray,
    episodes: np.ndarray,
    seed: int,
    strat_d,
    strat_a,
) -> dict[str, np.ndarray]:
    """The columns (B,) of the episode table of one finished batch, as arrays (the
    ``episodes`` table of :func:`tables_from_rollout`, without building a DataFrame: the
    learning environments read the rows of the episodes that end at each step).

    Args: as :func:`tables_from_rollout`.
    """
    log, final, tracks, know = out.log, out.final, out.tracks, out.knowledge
    B, M = log.outcome.shape
    rows = np.arange(B)
    end = final.time_s
    captured = log.outcome == Outcome.CAPTURED
    t_det_d = _first_time(tracks.first_s, axis=1)
    t_det_a = _first_time(know.pair_first_s.reshape(B, -1), axis=1)
    # the episode's capturing defender is the one that took the last attacker (SPEC 10.1)
    last = np.argmax(np.where(captured, log.end_s, -np.inf), axis=1)
    episode_captured = final.outcome == Outcome.CAPTURED
    capturer = np.where(episode_captured, log.capturer[rows, last], -1)
    # the first detector of the attacker detected first (the lowest index on a tie)
    earliest = np.argmin(np.where(np.isnan(tracks.first_s), np.inf, tracks.first_s), axis=1)
    first_detector = np.where(np.isnan(t_det_d), -1, tracks.first_detector[rows, earliest])
    start = start_bearings_deg(params, start_pos)
    columns = {
        "episode": episodes.astype(np.int64),
        "seed": np.full(B, seed, np.int64),
        "outcome": LABELS[final.outcome],
        "end_time_s": end,
        "interception_time_s": np.where(episode_captured, end, np.nan),
        "attackers_captured": captured.sum(axis=1).astype(np.int64),
        "attackers_breached": (log.outcome == Outcome.BREACHED).sum(axis=1).astype(np.int64),
        "first_detection_by_defenders_s": t_det_d,
        "first_detection_by_attacker_s": t_det_a,
        "engagement_time_s": end - t_det_d,
        "in_fan_time_s": log.in_fan_s.max(axis=1),
        "capturing_defender": capturer.astype(np.int64),
        "first_detector": first_detector.astype(np.int64),
        "min_clearance_km": log.min_clearance_km.min(axis=1),
        "attacker_start_bearing_deg": start[:, 0],
        "attackers_launched": (params.launch_s[None, :] <= end[:, None] + params.time_tol)
        .sum(axis=1)
        .astype(np.int64),
        "first_breach_s": _first_time(log.breach_s, axis=1),
    }
    for strat, memory in ((strat_d, out.defender_memory), (strat_a, out.attacker_memory)):
        columns.update(strat.episode_columns(memory))
    return columns


def tables_from_rollout(
    params: GameParams,
    out: Rollout,
    start_pos: np.ndarray,
    episodes: np.ndarray,
    seed: int,
    strat_d,
    strat_a,
) -> dict[str, pd.DataFrame]:
    """Episode, attacker and detection tables of one finished batch.

    Args:
        params: the compiled scenario.
        out: the finished rollout.
        start_pos: (B, M, 2) the attackers' start positions, km.
        episodes: (B,) episode numbers.
        seed: the run's seed.
        strat_d, strat_a: the strategies (for their extra episode columns).
    """
    columns = episode_columns(params, out, start_pos, episodes, seed, strat_d, strat_a)
    ep = pd.DataFrame(columns)  # (at once: adding columns one by one copies the frame)
    log, tracks, know = out.log, out.tracks, out.knowledge
    B, M = log.outcome.shape
    caught_s = np.where(log.outcome == Outcome.CAPTURED, log.end_s, np.nan)
    start = start_bearings_deg(params, start_pos)
    att = pd.DataFrame(
        {
            "episode": np.repeat(episodes, M).astype(np.int64),
            "attacker": np.tile(np.arange(M), B),
            "outcome": LABELS[log.outcome.ravel()],
            "end_time_s": log.end_s.ravel(),
            "interception_time_s": caught_s.ravel(),
            "capturing_defender": log.capturer.ravel(),
            "breach_time_s": log.breach_s.ravel(),
            "first_detection_by_defenders_s": tracks.first_s.ravel(),
            "first_detector": np.where(np.isnan(tracks.first_s), -1, tracks.first_detector)
            .ravel()
            .astype(np.int64),
            "in_fan_time_s": log.in_fan_s.ravel(),
            "min_clearance_km": log.min_clearance_km.ravel(),
            "start_bearing_deg": start.ravel(),
            "launch_s": np.tile(params.launch_s, B),
        }
    )
    det = _detections(episodes, tracks.pair_first_s, know.pair_first_s)
    return {"episodes": ep, "attackers": att, "detections": det}


def _detections(episodes, by_d: np.ndarray, by_a: np.ndarray) -> pd.DataFrame:
    """Long table of first sightings, one row per (episode, observer, target) pair.

    ``by_d`` (B, N, M) and ``by_a`` (B, M, N): first times (s, nan: never) of each side;
    the defenders' rows first, then the attackers'.
    """
    B = len(episodes)
    parts = []
    for first in (by_d, by_a):
        P, Q = first.shape[1:]
        obs, tgt = np.meshgrid(np.arange(P), np.arange(Q), indexing="ij")
        parts.append(
            (
                np.repeat(episodes, P * Q),
                np.tile(obs.ravel(), B),
                np.tile(tgt.ravel(), B),
                first.reshape(B, -1).ravel(),
            )
        )
    (e_d, o_d, t_d, f_d), (e_a, o_a, t_a, f_a) = parts
    team = np.repeat(np.array(["defenders", "attackers"], object), [len(e_d), len(e_a)])
    return pd.DataFrame(
        {
            "episode": np.concatenate([e_d, e_a]),
            "observer_team": team,
            "observer": np.concatenate([o_d, o_a]),
            "target": np.concatenate([t_d, t_a]),
            "first_seen_s": np.concatenate([f_d, f_a]),
        }
    )


@dataclass
class Results:
    """The outcome of ``simulate``.

    Attributes:
        episodes: one row per episode (``EPISODE_COLUMNS``, then the strategies' columns).
        attackers: one row per (episode, attacker) (``ATTACKER_COLUMNS``).
        detections: first sightings per (episode, observer, target).
        trajectories: the recorded episodes: in memory (``Trajectories``), or streamed to
            disk (``TrajectoryStore``, read one episode at a time); None if none was recorded.
        scenario: the scenario that ran (with the strategy overrides applied).
        seed: the run's seed.
        wall_s: wall-clock time of the simulation, s, compilation excluded.
        compile_s: wall-clock time spent compiling kernels during the run, s.
        agent_steps: agent-steps simulated (each agent, each step it was in play).
        extra: what the strategies report of themselves (``describe()``), per team.
    """

    episodes: pd.DataFrame
    attackers: pd.DataFrame
    detections: pd.DataFrame
    trajectories: Trajectories | TrajectoryStore | None
    scenario: Scenario
    seed: int
    wall_s: float = 0.0
    agent_steps: int = 0
    extra: dict = field(default_factory=dict)
    compile_s: float = 0.0

    @classmethod
    def combine(cls, parts, trajectories, scenario, seed, wall_s, agent_steps) -> Results:
        """Join the tables of several batches, in episode order whatever the batching (the
        rows of one episode keep their order: defenders' sightings before attackers')."""
        tables = {}
        for k in parts[0]:
            t = (
                parts[0][k]
                if len(parts) == 1
                else pd.concat([p[k] for p in parts], ignore_index=True)
            )
            if not t["episode"].is_monotonic_increasing:
                t = t.sort_values("episode", kind="stable", ignore_index=True)
            tables[k] = t
        return cls(
            tables["episodes"],
            tables["attackers"],
            tables["detections"],
            trajectories,
            scenario,
            seed,
            wall_s,
            agent_steps,
        )

    def summary(self) -> dict:
        """Counts per outcome and time statistics (JSON-ready)."""
        ep = self.episodes
        counts = {o.label: int((ep["outcome"] == o.label).sum()) for o in Outcome if o.value}
        return {
            "package": "uavintercept",
            "version": __version__,
            "scenario_name": self.scenario.name,
            "seed": self.seed,
            "episodes": len(ep),
            "outcomes": counts,
            "capture_rate": counts["captured"] / len(ep),
            "breach_rate": counts["breached"] / len(ep),
            "attackers_breached": _mean_interval(ep["attackers_breached"]),
            "attackers_captured": _mean_interval(ep["attackers_captured"]),
            "end_time_s": _stats(ep["end_time_s"]),
            "interception_time_s": _stats(ep["interception_time_s"]),
            "first_detection_by_defenders_s": _stats(ep["first_detection_by_defenders_s"]),
            "engagement_time_s": _stats(ep["engagement_time_s"]),
            "in_fan_time_s": _stats(ep["in_fan_time_s"]),
            "wall_s": self.wall_s,
            "compile_s": self.compile_s,
            "agent_steps": self.agent_steps,
            "agent_steps_per_s": self.agent_steps / self.wall_s if self.wall_s > 0 else None,
            "strategies": self.extra,
            "scenario": self.scenario.model_dump(mode="json", exclude_none=True),
        }


def _mean_interval(col: pd.Series) -> dict:
    """Mean per episode with its 95% interval (normal approximation, mean +- 1.96 s/sqrt(n);
    SPEC 11.5), and the largest."""
    values = col.to_numpy(dtype=float)
    n = len(values)
    mean = float(values.mean()) if n else math.nan
    half = 1.959963984540054 * float(values.std(ddof=1)) / math.sqrt(n) if n > 1 else math.nan
    return {
        "mean": mean,
        "ci95": [mean - half, mean + half],
        "max": float(values.max()) if n else math.nan,
    }


def _stats(col: pd.Series) -> dict:
    values = col.dropna().to_numpy(dtype=float)
    if len(values) == 0:
        return {"count": 0}
    return {
        "count": int(len(values)),
        "mean": float(values.mean()),
        "median": float(np.median(values)),
        "min": float(values.min()),
        "max": float(values.max()),
        "std": float(values.std(ddof=1)) if len(values) > 1 else math.nan,
    }


def to_json(data: dict) -> str:
    """JSON with NaN written as null."""
    return json.dumps(finite(data), indent=2)
