"""Recording a run's chosen episodes, step by step, into ``Trajectories`` (T, E, ...).

``Recorder`` appends each step's rows to preallocated blocks and joins them at the end; the
container and its file format are ``records.trajectory``'s, the streaming to disk by chunk
``records.store``'s.
"""

from __future__ import annotations

import math
import mmap

import numpy as np

from uavintercept.records.trajectory import STATE_KEYS, Trajectories


def memory_field(memory, name: str) -> np.ndarray:
    """A strategy memory's field by name (a NamedTuple's attribute, or a mapping's key)."""
    if isinstance(memory, tuple):
        return getattr(memory, name)
    return memory[name]


BLOCK_STEPS = 64  # rows per preallocated block of a recorded array
MAPPED_BYTES = 1 << 16  # arrays at least this large get their own memory map (``_empty``)


def _empty(shape: tuple[int, ...], dtype: np.dtype) -> np.ndarray:
    """``np.empty(shape, dtype)``, backed by its own anonymous memory map when large.

    Freed, a mapped array goes back to the system at once, whereas malloc keeps many freed
    blocks of a few MB in its heap: without this, each chunk's recording stays resident
    after it has been written out, and the next chunk's copies come on top of it.
    """
    dtype = np.dtype(dtype)
    count = math.prod(shape)
    if count * dtype.itemsize < MAPPED_BYTES:
        return np.empty(shape, dtype)
    return np.frombuffer(mmap.mmap(-1, count * dtype.itemsize), dtype, count).reshape(shape)


class Recorder:
    """Collects the states of a subset of a batch's episodes, step by step.

    Each array grows by blocks of ``BLOCK_STEPS`` preallocated rows rather than by one small
    array per step; with many episodes recorded, the blocks are memory maps of their own that
    go back to the system when freed (``_empty``), so a chunk's recording does not stay
    resident after it has been written out.

    Args:
        rows: indices into the batch of the episodes to record.
        episodes: the global episode numbers of those rows.
        defender_keys, attacker_keys: strategy memory keys to record (``Strategy.record``).
    """

    def __init__(self, rows: np.ndarray, episodes: np.ndarray, defender_keys=(), attacker_keys=()):
        self.rows = np.asarray(rows, dtype=np.int64)
        self.episodes = np.asarray(episodes, dtype=np.int64)
        self.keys = {"defenders": tuple(defender_keys), "attackers": tuple(attacker_keys)}
        self.blocks: dict[str, list[np.ndarray]] = {}
        self.count: dict[str, int] = {}  # rows recorded per key

    def _append(self, key: str, row: np.ndarray) -> None:
        blocks, n = self.blocks.setdefault(key, []), self.count.get(key, 0)
        if n == len(blocks) * BLOCK_STEPS:
            blocks.append(_empty((BLOCK_STEPS, *row.shape), row.dtype))
        blocks[-1][n % BLOCK_STEPS] = row
        self.count[key] = n + 1

    def _put(self, key: str, value: np.ndarray) -> None:
        self._append(key, value[self.rows])

    def _last(self, key: str) -> np.ndarray:
        n = self.count[key] - 1
        return self.blocks[key][n // BLOCK_STEPS][n % BLOCK_STEPS]

    def _state(self, state) -> None:
        d, a = state.defenders, state.attackers
        for key, value in zip(
            STATE_KEYS,
            (
                state.time_s,
                state.done,
                d.pos.astype(np.float32),
                d.heading.astype(np.float32),
                d.active,
                a.pos.astype(np.float32),
                a.heading.astype(np.float32),
                a.active,
            ),
            strict=True,
        ):
            self._put(key, value)

    def record(self, state, det, tracks, knowledge, pictures, mem_d, mem_a) -> None:
        """Record the state at t with what both sides sensed and decided from it (with each
        defender's picture, SPEC 12.4: ``track_known`` (N, M), ``track_pos`` (N, M, 2), and
        ``track_cov`` (N, M, 3), its position covariance's (xx, xy, yy), km^2)."""
        self._state(state)
        self._put("seen_by_defenders", det.by_defenders)
        self._put("seen_by_attackers", det.by_attackers)
        self._put("tracked", tracks.tracked)
        self._put("known", knowledge.known)
        self._put("track_known", pictures.known)
        self._put("track_pos", pictures.est[:, :, :, :2].astype(np.float32))
        cov = pictures.cov
        self._put("track_cov", np.stack([cov[..., 0, 0], cov[..., 0, 1], cov[..., 1, 1]], -1)
                  .astype(np.float32))  # fmt: skip
        for team, mem in (("defenders", mem_d), ("attackers", mem_a)):
            for key in self.keys[team]:
                self._put(f"{team}.{key}", memory_field(mem, key))

    def finish(self, state) -> None:
        """Append the final state; sensing and strategy rows repeat their last values."""
        self._state(state)
        for key in self.blocks:
            if key not in STATE_KEYS:
                self._append(key, self._last(key).copy())

    def result(self) -> Trajectories:
        """The recorded arrays (rows, E, ...), time-major; the recorder is emptied, each key's
        blocks released as soon as they are copied, so the chunk is not held twice."""
        data = {}
        for key in list(self.blocks):
            blocks, n = self.blocks.pop(key), self.count.pop(key)
            out = _empty((n, *blocks[0].shape[1:]), blocks[0].dtype)
            for b in range(len(blocks)):
                rows = slice(b * BLOCK_STEPS, min(n, (b + 1) * BLOCK_STEPS))
                out[rows] = blocks[b][: rows.stop - rows.start]
                blocks[b] = None
            data[key] = out
        return Trajectories(data=data, episodes=self.episodes.copy())
