"""The ``info`` dictionaries: which episode started, and how an episode ended.

At ``reset`` (and at each autoreset): ``seed``, ``episode`` and ``total_episodes``, the run
and episode number that ``simulate`` reproduces. On the step that ends an episode:
``outcome`` (``"captured"``, ``"breached"`` or ``"timeout"``) and ``episodes_row``, the
episode's row of ``episodes.parquet`` (every column of ``docs/outputs.md``: times,
detections, clearance, and the strategies' columns of the teams played by a strategy),
one value per column.
"""

from __future__ import annotations

import math

import numpy as np


def python_value(value, missing):
    """A table cell as a plain Python value (NaN: ``missing``)."""
    if isinstance(value, np.generic):
        value = value.item()
    if isinstance(value, float) and math.isnan(value):
        return missing
    return value


def row_dict(columns: dict[str, np.ndarray], i: int, missing=math.nan) -> dict:
    """Row ``i`` of results columns as {column: Python value}."""
    return {c: python_value(v[i], missing) for c, v in columns.items()}


def start_info(seed: int, episode: int, total: int) -> dict:
    """What a reset tells: the run's seed, the episode's number, the run's size."""
    return {"seed": int(seed), "episode": int(episode), "total_episodes": int(total)}


def end_info(columns: dict[str, np.ndarray], i: int, missing=math.nan) -> dict:
    """What the last step of an episode tells: its outcome and its row of the table."""
    row = row_dict(columns, i, missing)
    return {"outcome": row["outcome"], "episodes_row": row}
