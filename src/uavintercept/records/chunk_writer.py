"""Writing trajectories to disk chunk by chunk, in ``records.store``'s layout (its module
docstring has the files, the index and what reading verifies)."""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np

from uavintercept.files import replacing, write_atomically
from uavintercept.records.integrity import file_digest
from uavintercept.records.store import FORMAT, FORMAT_VERSION, INDEX, TrajectoryStore
from uavintercept.records.trajectory import Trajectories
from uavintercept.version import __version__


class ChunkWriter:
    """Writes each chunk's recording into ``directory`` as soon as it is handed over.

    Args:
        directory: where the files go; it must not exist or be empty. It is created with the
            first chunk, so a run that records nothing leaves no directory.
        identity: what identifies the run (``simulate`` gives the scenario's hash and the
            seed), written into the index and every chunk file.

    Raises:
        FileExistsError: ``directory`` is a file or a non-empty directory.
    """

    def __init__(self, directory: Path | str, identity: dict | None = None):
        self.identity = {**(identity or {}), "version": __version__}
        self.directory = Path(directory)
        if self.directory.exists() and (
            not self.directory.is_dir() or any(self.directory.iterdir())
        ):
            raise FileExistsError(
                f"{self.directory}: exists and is not an empty directory; trajectories are "
                "streamed into a new or empty one"
            )
        self.chunks: list[dict] = []
        self.keys: list[str] | None = None

    def write(self, traj: Trajectories) -> Path:
        """Write one chunk's recording (T, E_chunk, ...) and update the index; returns the file."""
        keys = sorted(traj.data)
        if self.keys is None:
            self.keys = keys
        elif keys != self.keys:
            raise ValueError(f"chunk records {keys}, earlier chunks {self.keys}")
        self.directory.mkdir(parents=True, exist_ok=True)
        name = f"chunk-{len(self.chunks):05d}.npz"
        with replacing(self.directory / name) as tmp, open(tmp, "wb") as f:
            traj.save(f, identity={**self.identity, "chunk": len(self.chunks)})
        self.chunks.append(
            {
                "file": name,
                "rows": int(len(traj.data["time_s"])),
                "episodes": traj.episodes.astype(np.int64).tolist(),
                "steps": traj.all_steps().tolist(),
                "sha256": file_digest(self.directory / name),
            }
        )
        self._write_index(complete=False)
        return self.directory / name

    def close(self) -> TrajectoryStore | None:
        """Mark the index complete; the view over the directory, or None if nothing was
        recorded."""
        if not self.chunks:
            return None
        self._write_index(complete=True)
        return TrajectoryStore.open(self.directory)

    def _write_index(self, complete: bool) -> None:
        index = {
            "format": FORMAT,
            "version": FORMAT_VERSION,
            "complete": complete,
            "keys": self.keys,
            "identity": self.identity,
            "chunks": self.chunks,
        }
        write_atomically(self.directory / INDEX, json.dumps(index))
