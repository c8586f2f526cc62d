"""A run's directory: what ``uavintercept run`` (and ``simulate``'s callers) write into it, the
snapshot drawn, staged so that it appears complete or not at all (``records.output.staged``)."""

from __future__ import annotations

from pathlib import Path

from uavintercept.records.output import listing, staged


def write_files(results, directory: Path, snapshot: bool = True) -> None:
    """Write a run's files into ``directory`` (normally the one ``staged`` yields).

    The files: episodes.parquet, attackers.parquet, detections.parquet, scenario.toml,
    summary.json, and if episodes were recorded ``trajectories/`` (``index.json`` and one
    ``chunk-NNNNN.npz`` per simulated chunk, see ``trajectory_store``) and snapshot.png of the
    first recorded episode. Trajectories already streamed into ``directory/trajectories`` stay
    where they are; streamed elsewhere, they are copied file by file; in memory, they are
    written as one chunk. (``staged`` adds the marker when the block ends.)
    """
    from uavintercept.records.chunk_writer import ChunkWriter
    from uavintercept.records.integrity import scenario_digest
    from uavintercept.records.results import to_json
    from uavintercept.records.store import TRAJECTORY_DIR, TrajectoryStore

    directory = Path(directory)
    results.episodes.to_parquet(directory / "episodes.parquet", index=False)
    results.attackers.to_parquet(directory / "attackers.parquet", index=False)
    results.detections.to_parquet(directory / "detections.parquet", index=False)
    (directory / "scenario.toml").write_text(results.scenario.to_toml())
    traj = results.trajectories
    if traj is not None:
        dest = directory / TRAJECTORY_DIR
        if isinstance(traj, TrajectoryStore):
            if not (dest.exists() and dest.samefile(traj.directory)):
                traj.copy_to(dest)
        else:  # (with the identity a streamed run carries: the readers check it)
            writer = ChunkWriter(
                dest, identity={"scenario_sha256": scenario_digest(results.scenario)}
            )
            writer.write(traj)
            writer.close()
        if snapshot:
            from uavintercept.compile.helper import finish
            from uavintercept.viz.snapshot import snapshot as draw

            finish()  # a first run's helper may still be compiling the snapshot's cells

            episode = int(traj.episodes[0])
            row = results.episodes.set_index("episode").loc[episode]
            title = (
                f"{results.scenario.name}, episode {episode}: {row['outcome']} at "
                f"{row['end_time_s']:.1f} s"
            )
            path = directory / "snapshot.png"
            draw(traj.episode(episode), results.scenario, episode, path, title)
    (directory / "summary.json").write_text(to_json(results.summary()))


def write_run(results, out: Path, snapshot: bool = True) -> list[Path]:
    """Write a run's files (``write_files``) into ``out``, all or nothing; returns the paths."""
    with staged(out) as tmp:
        write_files(results, tmp, snapshot)
    return listing(out)
