"""Recorded trajectories (T, E, ...) for plots, animation and replay.

Only the chosen episodes E are recorded. Arrays are time-major: index [t, e] is the state of
recorded episode e at step t. The last row is the final state (each episode frozen at its own
end time). ``Trajectories`` holds them in memory (``records.recorder`` fills them during a
run); ``records.store`` streams them to disk by chunk so that a large Monte Carlo never holds
every trajectory.

Positions and headings are recorded as float32 (half the memory and disk of float64): a
recorded value is the simulated float64 one rounded to 24 significant bits, so a position of
magnitude below 512 km is within 1.5e-5 km (1.5 cm) of the simulated one and a heading within
1.2e-7 rad (6.8e-6 deg). A check of an invariant against a recording (the turn limit, staying
inside the region) must allow these errors (docs/model.md, "Recorded precision"); the
per-episode tables are computed from the float64 state and are exact.
"""

from __future__ import annotations

import json
import zipfile
import zlib
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from uavintercept.errors import DamagedFileError
from uavintercept.records.integrity import arrays_digest

STATE_KEYS = (
    "time_s",
    "done",
    "def_pos",
    "def_heading",
    "def_active",
    "att_pos",
    "att_heading",
    "att_active",
)


def describe_episodes(episodes: np.ndarray, limit: int = 12) -> str:
    """A short list of episode numbers for messages: ``[0, 3, 7]``, or runs of consecutive
    numbers when there are more than ``limit``: ``[0..1023, 2048..3071] (2048 episodes)``."""
    eps = np.asarray(episodes, dtype=np.int64)
    if len(eps) <= limit:
        return str(eps.tolist())
    breaks = np.flatnonzero(np.diff(eps) != 1) + 1
    runs = [
        f"{r[0]}..{r[-1]}" if len(r) > 1 else f"{r[0]}" for r in np.split(eps, breaks) if len(r)
    ]
    if len(runs) > limit:
        runs = [*runs[: limit // 2], "...", *runs[-(limit // 2) :]]
    return f"[{', '.join(runs)}] ({len(eps)} episodes)"


@dataclass
class Trajectories:
    """Recorded episodes.

    Attributes:
        data: arrays keyed by name: ``time_s`` (T, E), ``def_pos`` (T, E, N, 2) km,
            ``def_heading`` (T, E, N) rad, ``att_pos`` (T, E, M, 2), ``att_heading`` (T, E, M),
            ``*_active``, ``done``, ``seen_by_defenders`` (T, E, N, M), ``seen_by_attackers``
            (T, E, M, N), ``tracked`` (T, E, M), ``known`` (T, E, M, N), and strategy records
            ``defenders.<key>`` / ``attackers.<key>``.
        episodes: (E,) the episode number of each recorded column.
    """

    data: dict[str, np.ndarray]
    episodes: np.ndarray

    def __getitem__(self, key: str) -> np.ndarray:
        return self.data[key]

    def column(self, episode: int) -> int:
        """Index of ``episode`` among the recorded episodes."""
        hits = np.flatnonzero(self.episodes == episode)
        if len(hits) == 0:
            raise KeyError(
                f"episode {episode} was not recorded; recorded: {describe_episodes(self.episodes)}"
            )
        return int(hits[0])

    def steps(self, episode: int) -> int:
        """Number of recorded rows up to and including the episode's end."""
        done = self.data["done"][:, self.column(episode)]
        ended = np.flatnonzero(done)
        return int(ended[0]) + 1 if len(ended) else len(done)

    def all_steps(self) -> np.ndarray:
        """(E,) the number of rows up to and including each recorded episode's end."""
        done = self.data["done"]
        return np.where(done.any(axis=0), done.argmax(axis=0) + 1, len(done)).astype(np.int64)

    def episode(self, episode: int) -> Trajectories:
        """One recorded episode alone (E = 1): its rows up to and including its end.

        The arrays are copies of shape (steps, 1, ...); rows after the end (the frozen final
        state repeated, or padding where chunks of different lengths were joined) are left
        out, so the result does not depend on how the run was chunked or stored.
        """
        e, n = self.column(episode), self.steps(episode)
        data = {k: v[:n, e : e + 1].copy() for k, v in self.data.items()}
        return Trajectories(data=data, episodes=self.episodes[e : e + 1].copy())

    def save(self, path, identity: dict | None = None) -> None:
        """Write a compressed ``.npz`` (a path or an open binary file), with ``meta``: a JSON
        text of ``identity``, the episodes and the SHA-256 of the arrays (``load`` checks it)."""
        arrays = {"episodes": self.episodes, **self.data}
        eps = np.asarray(self.episodes, dtype=np.int64)
        meta = {
            **(identity or {}),
            "format": "uavintercept-trajectory-chunk",
            "episodes": [int(eps.min()), int(eps.max()), len(eps)] if len(eps) else [],
            "arrays_sha256": arrays_digest(arrays),
        }
        np.savez_compressed(path, meta=np.array(json.dumps(meta)), **arrays)

    @classmethod
    def load(cls, path: Path) -> Trajectories:
        """Read a file written by ``save`` (``load_arrays``: damaged files refused).

        Raises:
            DamagedFileError: not a trajectory file of uavintercept, truncated, altered, or
                holding Python objects.
        """
        arrays = load_arrays(path)
        for key in ("episodes", "time_s"):
            if key not in arrays:
                raise DamagedFileError(f"{path}: no '{key}' array; not a trajectory file")
        episodes = arrays.pop("episodes")
        return cls(data=arrays, episodes=episodes)

    @classmethod
    def concat(cls, parts: list[Trajectories]) -> Trajectories | None:
        """Join recordings of several batches (padding shorter ones with their last row)."""
        parts = [p for p in parts if p is not None and p.data]
        if not parts:
            return None
        T = max(len(p.data["time_s"]) for p in parts)
        data = {}
        for key in parts[0].data:
            padded = [
                np.concatenate([p.data[key]] + [p.data[key][-1:]] * (T - len(p.data[key])))
                for p in parts
            ]
            data[key] = np.concatenate(padded, axis=1)
        return cls(data=data, episodes=np.concatenate([p.episodes for p in parts]))


ZIP_MAGIC = b"PK\x03\x04"


def load_arrays(path: Path) -> dict[str, np.ndarray]:
    """Every array of an ``.npz`` file written by ``Trajectories.save``, checked: never a
    pickle (``allow_pickle=False``), and the arrays' SHA-256 equal to the one in ``meta``
    (files written before ``meta`` existed have none to check).

    Raises:
        DamagedFileError: not an .npz file, truncated or damaged, holding Python objects, or
            arrays that no longer match their checksum.
    """
    path = Path(path)
    try:
        with open(path, "rb") as f:
            magic = f.read(4)
    except OSError as err:
        raise DamagedFileError(f"{path}: cannot be read ({err.strerror})") from None
    if magic != ZIP_MAGIC:
        raise DamagedFileError(f"{path}: not an .npz file (empty, truncated or of another kind)")
    try:
        with np.load(path, allow_pickle=False) as f:
            arrays = {k: f[k] for k in f.files}
    except ValueError as err:
        if "pickle" in str(err) or "Object arrays" in str(err):
            raise DamagedFileError(
                f"{path}: holds Python objects (pickles), which uavintercept never writes and "
                "will not load (loading a pickle can run code); not a trajectory file of "
                "uavintercept: rerun `uavintercept run` to record the episodes again"
            ) from None
        raise DamagedFileError(f"{path}: not a readable .npz file ({err})") from None
    except (zipfile.BadZipFile, zlib.error, EOFError, OSError, KeyError) as err:
        raise DamagedFileError(f"{path}: truncated or damaged ({type(err).__name__})") from None
    meta = arrays.pop("meta", None)
    if meta is not None:
        try:
            stored = json.loads(str(meta))["arrays_sha256"]
        except (ValueError, KeyError, TypeError):
            raise DamagedFileError(f"{path}: its 'meta' is not uavintercept's") from None
        if stored != arrays_digest(arrays):
            raise DamagedFileError(f"{path}: its arrays differ from their checksum (altered)")
    return arrays
