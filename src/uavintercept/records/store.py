"""Trajectories streamed to disk by chunk, and a lazy view that reads one chunk at a time.

``simulate(..., trajectories_to=DIR)`` hands each finished chunk's recording to a
``ChunkWriter`` (``records.chunk_writer``), which writes it at once and forgets it, so
memory holds at most one chunk's recording whatever the number of episodes. The directory's
layout (``uavintercept run`` writes it as ``<out>/trajectories/``)::

    index.json          which episodes each file holds, their lengths, and what identifies
                        the run and each file:
                        {"format": "uavintercept-trajectories", "version": 2,
                         "complete": true, "keys": ["att_active", ...],
                         "identity": {"scenario_sha256": "...", "seed": 0, "version": ...},
                         "chunks": [{"file": "chunk-00000.npz", "rows": 395,
                                     "episodes": [0, 1, ...], "steps": [212, 395, ...],
                                     "sha256": "<the file's SHA-256>"}, ...]}
    chunk-00000.npz     one simulated chunk's recorded episodes, as ``Trajectories.save``
    chunk-00001.npz     writes them: the arrays (rows, E_chunk, ...) and ``episodes`` (E_chunk,)
    ...

Each chunk file is written under a hidden name and renamed, and ``index.json`` is rewritten
(atomically) after each one, with ``complete`` false until the run has finished. Chunks with no
recorded episode write no file. A file holds its chunk's own number of rows: chunks end at
different steps and are not padded to a common length. Each chunk file can also be read alone
with ``Trajectories.load``; it holds its identity too (``meta``: the run's identity, its
episodes and a checksum of its arrays).

Reading verifies: an index that is not JSON or not of this format, a chunk file that is
missing, truncated, of another run (its SHA-256 is not the index's) or that holds Python
objects is refused by name with ``DamagedFileError`` (a ``UserError``: one line on the command
line). Directories of version 1 (no checksums) still read.
"""

from __future__ import annotations

import json
import re
import shutil
from pathlib import Path

import numpy as np

from uavintercept.errors import DamagedFileError
from uavintercept.records.integrity import file_digest
from uavintercept.records.trajectory import Trajectories, describe_episodes, load_arrays

TRAJECTORY_DIR = "trajectories"  # the directory's name inside a results directory
LEGACY_FILE = "trajectories.npz"  # one file, written by uavintercept before streaming
INDEX = "index.json"
FORMAT = "uavintercept-trajectories"
FORMAT_VERSION = 2
READABLE_VERSIONS = (1, 2)
CHUNK_NAME = re.compile(r"chunk-\d{5,}\.npz")  # (a file name only: nothing outside the directory)


class TrajectoryStore:
    """A lazy view of a trajectory directory: the reading API of ``Trajectories``.

    Nothing but ``index.json`` is read on opening. ``episodes``, ``column`` and ``steps``
    come from the index; ``episode(k)`` opens the one chunk file that holds episode k and
    returns it alone, in memory. Nothing is cached: at most one chunk's arrays are read at a
    time, one array at a time.

    Attributes:
        directory: the trajectory directory.
        complete: False when the run that wrote it did not finish (the chunks listed are
            readable; later ones are missing).
        keys: the recorded array names (see ``Trajectories``).
    """

    def __init__(self, directory: Path, index: dict):
        self.directory = Path(directory)
        self.identity: dict = index.get("identity") or {}
        self.complete = bool(index["complete"])
        self.keys: tuple[str, ...] = tuple(index["keys"])
        self._chunks = index["chunks"]
        sizes = [len(c["episodes"]) for c in self._chunks]
        self._episodes = np.asarray(
            [e for c in self._chunks for e in c["episodes"]], dtype=np.int64
        )
        self._steps = np.asarray([s for c in self._chunks for s in c["steps"]], dtype=np.int64)
        self._chunk = np.repeat(np.arange(len(sizes)), sizes)
        self._offset = np.concatenate([[0], np.cumsum(sizes)[:-1]]).astype(np.int64)

    @classmethod
    def open(cls, directory: Path | str) -> TrajectoryStore:
        """Read ``directory/index.json`` (written by ``ChunkWriter``).

        Raises:
            FileNotFoundError: no index.
            DamagedFileError: the index is not JSON, or not one of this format (a
                ``ValueError``).
        """
        directory = Path(directory)
        path = directory / INDEX
        if not path.is_file():
            raise FileNotFoundError(f"{directory}: no {INDEX}; not a trajectory directory")
        try:
            index = json.loads(path.read_text(encoding="utf-8"))
        except (OSError, UnicodeDecodeError, ValueError):
            raise DamagedFileError(
                f"{path}: not valid JSON, so not a trajectory index (damaged or truncated); "
                "rerun the command that wrote the directory"
            ) from None
        problem = index_problem(index)
        if problem:
            raise DamagedFileError(f"{path}: {problem}; rerun the command that wrote it")
        return cls(directory, index)

    @property
    def episodes(self) -> np.ndarray:
        """(E,) the recorded episode numbers, in the order of the chunks."""
        return self._episodes

    def __len__(self) -> int:
        return len(self._episodes)

    def column(self, episode: int) -> int:
        """Index of ``episode`` among the recorded episodes (as ``Trajectories.column``).

        Raises:
            KeyError: the episode was not recorded; the message lists those that were.
        """
        hits = np.flatnonzero(self._episodes == episode)
        if len(hits) == 0:
            recorded = describe_episodes(self._episodes)
            raise KeyError(f"episode {episode} was not recorded; recorded: {recorded}")
        return int(hits[0])

    def steps(self, episode: int) -> int:
        """Number of recorded rows up to and including the episode's end (from the index)."""
        return int(self._steps[self.column(episode)])

    def file_of(self, episode: int) -> Path:
        """The chunk file holding ``episode``."""
        return self.directory / self._chunks[self._chunk[self.column(episode)]]["file"]

    def episode(self, episode: int) -> Trajectories:
        """Episode ``episode`` alone (E = 1), read from its chunk file: as
        ``Trajectories.episode``, arrays (steps, 1, ...)."""
        pos = self.column(episode)
        col, n = int(pos - self._offset[self._chunk[pos]]), int(self._steps[pos])
        chunk = self._chunks[self._chunk[pos]]
        arrays = self._read(chunk)
        path = self.directory / chunk["file"]
        if len(arrays["episodes"]) <= col or int(arrays["episodes"][col]) != episode:
            raise DamagedFileError(f"{path}: does not hold episode {episode} where {INDEX} says")
        data = {k: v[:n, col : col + 1].copy() for k, v in arrays.items() if k != "episodes"}
        return Trajectories(data=data, episodes=np.array([episode], dtype=np.int64))

    def _read(self, chunk: dict) -> dict[str, np.ndarray]:
        """The arrays of one chunk file, verified against the index (its SHA-256 and keys).

        Raises:
            DamagedFileError: missing, truncated, altered, of another run, or holding objects.
        """
        path = self.directory / chunk["file"]
        if not path.is_file():
            raise DamagedFileError(
                f"{path}: listed in {INDEX} but missing; rerun the command that wrote it"
            )
        if "sha256" in chunk and file_digest(path) != chunk["sha256"]:
            raise DamagedFileError(
                f"{path}: its SHA-256 is not the one in {INDEX} (truncated, altered, or copied "
                "from another run); rerun the command that wrote it"
            )
        arrays = load_arrays(path)
        missing = sorted(set(self.keys) - set(arrays))
        if missing or "episodes" not in arrays:
            raise DamagedFileError(f"{path}: lacks the arrays {missing or ['episodes']}")
        return arrays

    def to_memory(self) -> Trajectories:
        """Every chunk read and joined into one ``Trajectories`` (as an in-memory recording of
        the same run): memory for all of them, so for small stores only."""
        parts = []
        for c in self._chunks:
            arrays = self._read(c)
            episodes = arrays.pop("episodes")
            parts.append(Trajectories(data=arrays, episodes=episodes))
        return Trajectories.concat(parts)

    def copy_to(self, directory: Path) -> TrajectoryStore:
        """Copy the index and the chunk files (file by file) into a new ``directory``."""
        directory = Path(directory)
        directory.mkdir(parents=True, exist_ok=False)
        for c in self._chunks:
            shutil.copyfile(self.directory / c["file"], directory / c["file"])
        shutil.copyfile(self.directory / INDEX, directory / INDEX)
        return TrajectoryStore.open(directory)


def index_problem(index: object) -> str | None:
    """What is wrong with a parsed ``index.json`` (None if nothing)."""
    if not isinstance(index, dict) or index.get("format") != FORMAT:
        return f"not a trajectory index of format {FORMAT}"
    if index.get("version") not in READABLE_VERSIONS:
        return f"version {index.get('version')!r}; this uavintercept reads {READABLE_VERSIONS}"
    keys, chunks = index.get("keys"), index.get("chunks")
    if not isinstance(keys, list) or not all(isinstance(k, str) for k in keys):
        return "its 'keys' are not a list of names"
    if not isinstance(chunks, list) or not isinstance(index.get("complete"), bool):
        return "its 'chunks' or 'complete' are missing"
    for n, c in enumerate(chunks):
        ints = ("episodes", "steps")
        if (
            not isinstance(c, dict)
            or not isinstance(c.get("file"), str)
            or not CHUNK_NAME.fullmatch(c["file"])
            or not all(isinstance(c.get(k), list) for k in ints)
            or not all(type(x) is int for k in ints for x in c[k])
            or len(c["episodes"]) != len(c["steps"])
            or type(c.get("rows")) is not int
        ):
            return f"chunk entry {n} is not of the format (file, rows, episodes, steps)"
    return None


def open_trajectories(path: Path | str) -> Trajectories | TrajectoryStore:
    """The trajectories at ``path``: a results directory (its ``trajectories/`` or, written
    before streaming, its ``trajectories.npz``), a trajectory directory, or one ``.npz`` file.

    Raises:
        FileNotFoundError: none of these is there.
    """
    path = Path(path)
    if path.is_file():
        return Trajectories.load(path)
    for directory in (path, path / TRAJECTORY_DIR):
        if (directory / INDEX).is_file():
            return TrajectoryStore.open(directory)
    if (path / LEGACY_FILE).is_file():
        return Trajectories.load(path / LEGACY_FILE)
    raise FileNotFoundError(f"{path}: no {TRAJECTORY_DIR}/{INDEX} nor {LEGACY_FILE}")
