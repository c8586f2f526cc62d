"""The ``episodes.parquet`` row of finished episodes, as arrays.

``records.results.tables_from_rollout`` builds the episode, attacker and detection tables of
a batch as DataFrames: some milliseconds a call, more than a vector step of 1024 episodes,
and a vector environment has episodes ending at almost every step. The episode table's
columns alone come from ``records.results.episode_columns``, the same function that table
is made of, on the rows of the episodes that ended.
"""

from __future__ import annotations

import numpy as np

from uavintercept.config.params import GameParams
from uavintercept.envs.rows import take_rows
from uavintercept.records.results import episode_columns as table_columns
from uavintercept.state import Rollout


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
    """The columns of ``episodes.parquet`` for ``rows`` of a ``Stepper`` (each (R,)).

    Args:
        game: the compiled scenario.
        play: the ``game.loop.Stepper`` of the batch.
        rows: (R,) rows to read.
        start_attackers: (R, M, 2) the attackers' start positions, km.
        episodes, seeds: (R,) episode numbers and run seeds.
        strat_d, strat_a: the strategies in the play's slots (their ``episode_columns``).
    """
    out = rollout_of_rows(play, rows)
    columns = table_columns(game, out, start_attackers, np.asarray(episodes), 0, strat_d, strat_a)
    columns["seed"] = np.asarray(seeds, np.int64)
    columns["outcome"] = np.asarray(columns["outcome"], dtype=object)
    return {k: np.asarray(v) for k, v in columns.items()}


def rollout_of_rows(play, rows: np.ndarray, steps: int = 0) -> Rollout:
    """The episodes ``rows`` ((R,) int) of a ``Stepper`` as a finished batch's ``Rollout``
    (copies), for ``records.results``' tables; ``steps``: the steps it records as played."""
    w = play.world
    return Rollout(
        take_rows(w.state, rows),
        take_rows(w.log, rows),
        take_rows(w.tracks, rows),
        take_rows(w.know, rows),
        take_rows(play.mem_d, rows),
        take_rows(play.mem_a, rows),
        steps,
        False,
    )
