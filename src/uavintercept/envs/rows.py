"""Row operations on the batched values of a game in play (episode axis first).

A ``Play`` holds NamedTuples of arrays, nested (a ``GameState`` holds ``TeamState``s, a
strategy's memory may hold NamedTuples of its own), every array with the episode axis B
first. The vector environment replaces the rows of finished episodes by fresh ones
(autoreset) and reads the rows of finished episodes for their results; these functions do
that for any such value, without knowing its fields.
"""

from __future__ import annotations

from typing import Any

import numpy as np


def is_record(x: Any) -> bool:
    """A NamedTuple (or plain tuple) of batched values."""
    return isinstance(x, tuple)


def put_rows(dst: Any, src: Any, rows: np.ndarray) -> None:
    """Write ``src`` (len(rows) episodes) into rows ``rows`` of ``dst`` (B episodes), in place.

    Raises:
        ValueError: the two values do not have the same structure.
    """
    if is_record(dst):
        if not is_record(src) or len(src) != len(dst):
            raise ValueError(f"cannot write a {type(src).__name__} into a {type(dst).__name__}")
        for d, s in zip(dst, src, strict=True):
            put_rows(d, s, rows)
    elif isinstance(dst, np.ndarray):
        dst[rows] = src
    else:
        raise ValueError(f"not a batched array: {type(dst).__name__}")


def take_rows(x: Any, rows: np.ndarray) -> Any:
    """Rows ``rows`` of every array of ``x`` (copies), keeping the structure."""
    if is_record(x):
        parts = [take_rows(v, rows) for v in x]
        return type(x)(*parts) if hasattr(x, "_fields") else type(x)(parts)
    return x[rows]


def concat_rows(parts: list[Any]) -> Any:
    """The values of several batches, joined along the episode axis."""
    first = parts[0]
    if len(parts) == 1:
        return first
    if is_record(first):
        joined = [concat_rows([p[i] for p in parts]) for i in range(len(first))]
        return type(first)(*joined) if hasattr(first, "_fields") else type(first)(joined)
    return np.concatenate(parts, axis=0)


def owned(x: Any) -> Any:
    """A copy of ``x`` in writeable, C-contiguous arrays of its own (a strategy's memory may
    hold broadcast or read-only arrays, which rows cannot be written into)."""
    if is_record(x):
        parts = [owned(v) for v in x]
        return type(x)(*parts) if hasattr(x, "_fields") else type(x)(parts)
    return np.array(x, order="C", copy=True)


def check_batched(x: Any, batch: int, what: str) -> None:
    """Every array of ``x`` has the episode axis first, of length ``batch``.

    Raises:
        ValueError: naming ``what`` and the field that is not batched.
    """

    def walk(v: Any, path: str) -> None:
        if is_record(v):
            names = getattr(v, "_fields", None) or [str(i) for i in range(len(v))]
            for name, item in zip(names, v, strict=True):
                walk(item, f"{path}.{name}" if path else name)
        elif not isinstance(v, np.ndarray) or v.ndim == 0 or v.shape[0] != batch:
            shape = getattr(v, "shape", type(v).__name__)
            raise ValueError(
                f"{what}: field {path or '(memory)'} is not batched (shape {shape}, expected "
                f"the episode axis first, {batch} rows): the vector environment needs every "
                "memory array to have one row per episode (docs/writing-a-strategy.md)"
            )

    walk(x, "")
