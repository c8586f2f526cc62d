"""The ``episodes.parquet`` row of finished episodes, computed without building tables.

``records.results.tables_from_rollout`` builds the episode, attacker and detection tables of
a batch as DataFrames: some milliseconds a call, more than a vector step of 1024 episodes,
and a vector environment has episodes ending at almost every step. :func:`episode_columns`
computes the episode table's columns alone, as arrays, by the same rules; the test suite
checks them against ``tables_from_rollout`` column by column (``tests/test_envs.py``), so a
change of the table is caught there.
"""

from __future__ import annotations

import numpy as np

from uavintercept.config.params import GameParams
from uavintercept.game.state import Outcome
from uavintercept.records.results import LABELS, _first_time


def episode_columns(
    game: GameParams,
    play,
    rows: np.ndarray,
    start_attackers: np.ndarray,
    episodes: np.ndarray,
    seeds: np.ndarray,
    strat_d,
    strat_a,
) -> dict[str, np.ndarray]:
    """The columns of ``episodes.parquet`` for ``rows`` of a ``Play`` (each (R,)).

    Args:
        game: the compiled scenario.
        play: the ``game.loop.Play`` of the batch.
        rows: (R,) rows to read.
        start_attackers: (R, M, 2) the attackers' start positions, km.
        episodes, seeds: (R,) episode numbers and run seeds.
        strat_d, strat_a: the strategies in the play's slots (their ``episode_columns``).
    """
    from uavintercept.envs.rows import take_rows

    final, log, tracks = play.state, play.log, play.tracks
    R = len(rows)
    outcome = log.outcome[rows]
    end = final.time_s[rows]
    t_det_d = _first_time(tracks.first_s[rows], axis=1)
    t_det_a = _first_time(play.knowledge.pair_first_s[rows].reshape(R, -1), axis=1)
    last = np.argmax(np.where(outcome == Outcome.CAPTURED, log.end_s[rows], -np.inf), axis=1)
    episode_outcome = final.outcome[rows]
    capturer = np.where(
        episode_outcome == Outcome.CAPTURED, log.capturer[rows][np.arange(R), last], -1
    )
    rel = start_attackers[:, 0, :] - game.center
    columns = {
        "episode": np.asarray(episodes, np.int64),
        "seed": np.asarray(seeds, np.int64),
        "outcome": LABELS[episode_outcome].astype(object),
        "end_time_s": end,
        "first_detection_by_defenders_s": t_det_d,
        "first_detection_by_attacker_s": t_det_a,
        "engagement_time_s": end - t_det_d,
        "in_fan_time_s": log.in_fan_s[rows].sum(axis=1),
        "capturing_defender": capturer.astype(np.int64),
        "first_detector": tracks.first_detector[rows, 0].astype(np.int64),
        "min_clearance_km": log.min_clearance_km[rows].min(axis=1),
        "attacker_start_bearing_deg": np.degrees(np.arctan2(rel[:, 1], rel[:, 0])),
    }
    for strat, memory in ((strat_d, play.mem_d), (strat_a, play.mem_a)):
        extra = strat.episode_columns(take_rows(memory, rows))
        columns.update({k: np.asarray(v) for k, v in extra.items()})
    return columns
