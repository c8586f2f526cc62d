"""A run's directory read back: its recorded trajectories, its scenario and its tables, each
file checked before it is used (``uavintercept animate`` and ``replay`` read runs through
this one reader).

A problem of the user's input (not a run's directory, nothing recorded, an episode not
recorded) is an ``OutputError``; a file that is there but damaged, foreign or of another run
is a ``DamagedFileError``; each names the file and what to do.
"""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path

from uavintercept.config.loading import load_scenario
from uavintercept.config.scenario import Scenario
from uavintercept.errors import DamagedFileError, ScenarioError
from uavintercept.records.integrity import scenario_digest
from uavintercept.records.output import OutputError, directory_kind
from uavintercept.records.store import INDEX, LEGACY_FILE, TRAJECTORY_DIR, open_trajectories
from uavintercept.records.trajectory import Trajectories, describe_episodes

TABLE_COLUMNS = {
    "episodes": ("episode", "outcome", "end_time_s"),
    "attackers": ("episode", "attacker", "outcome", "end_time_s", "capturing_defender"),
}
"""The columns a reader needs of each table of a run (``docs/outputs.md`` has them all)."""
RERUN = "rerun `uavintercept run`"


@dataclass(frozen=True)
class RecordedRun:
    """A run's directory with recorded episodes.

    Attributes:
        directory: the directory.
        store: its trajectories (a lazy ``TrajectoryStore``, or, written before streaming,
            one ``Trajectories``).
        scenario: the scenario it ran (its ``scenario.toml``).
    """

    directory: Path
    store: object
    scenario: Scenario

    def check_recorded(self, episodes) -> None:
        """Raise OutputError (naming ``--episode``) unless every one of ``episodes`` was
        recorded."""
        missing = [int(k) for k in episodes if int(k) not in set(self.store.episodes.tolist())]
        if missing:
            raise OutputError(
                f"--episode: episode {missing[0]} was not recorded in {self.directory}; "
                f"recorded: {describe_episodes(self.store.episodes)} (`uavintercept run "
                "--record N` keeps more)"
            )

    def episode(self, k: int) -> Trajectories:
        """Episode ``k`` alone (read from the one chunk file that holds it)."""
        self.check_recorded([k])
        return self.store.episode(k)

    def table(self, name: str):
        """The run's ``<name>.parquet`` (``"episodes"`` or ``"attackers"``) as a DataFrame,
        or None where the run has none.

        Raises:
            DamagedFileError: the file is not a readable table with the columns of
                :data:`TABLE_COLUMNS`.
        """
        import pandas as pd
        import pyarrow as pa

        path = self.directory / f"{name}.parquet"
        if not path.exists():
            return None
        try:
            table = pd.read_parquet(path)
        except (pa.ArrowException, OSError, ValueError) as err:
            raise DamagedFileError(
                f"{path}: not a readable {name[:-1]} table ({type(err).__name__}); {RERUN}"
            ) from None
        missing = [c for c in TABLE_COLUMNS[name] if c not in table.columns]
        if missing:
            raise DamagedFileError(
                f"{path}: not a table of `uavintercept run` (no column {missing[0]!r}); {RERUN}"
            )
        for column in TABLE_COLUMNS[name]:  # (a table rewritten by hand: its types changed)
            numeric = pd.api.types.is_numeric_dtype(table[column])
            if numeric == (column == "outcome"):
                raise DamagedFileError(
                    f"{path}: column {column!r} holds {table[column].dtype} values, not "
                    f"{'names' if column == 'outcome' else 'numbers'}; {RERUN}"
                )
        return table

    def episode_row(self, k: int) -> dict:
        """Episode ``k``'s row of ``episodes.parquet`` as plain values ({} where the run has
        no such table or row)."""
        table = self.table("episodes")
        if table is None or k not in set(table["episode"].tolist()):
            return {}
        row = table[table["episode"] == k].iloc[0]
        return {c: _plain(row[c]) for c in table.columns}


def open_run(directory: Path | str) -> RecordedRun:
    """The recorded run in ``directory``, its trajectories and scenario checked.

    Raises:
        OutputError: not a directory, or no recorded trajectories in it.
        DamagedFileError: a damaged or foreign trajectory index, a missing or damaged
            ``scenario.toml``, or trajectories recorded for another scenario than it.
    """
    directory = Path(directory)
    if not directory.is_dir():
        what = "does not exist" if not directory.exists() else "is not a directory"
        raise OutputError(f"{directory}: {what}; give a directory written by `uavintercept run`")
    kind = directory_kind(directory)
    if kind not in (None, "run"):
        raise OutputError(
            f"{directory}: holds a uavintercept {kind}, not a run; give a directory written by "
            "`uavintercept run` (with --record)"
        )
    try:
        store = open_trajectories(directory)
    except FileNotFoundError:
        raise OutputError(
            f"{directory}: no {TRAJECTORY_DIR}/{INDEX} nor {LEGACY_FILE} (not a results "
            "directory, or nothing was recorded); `uavintercept run --record N` keeps the "
            "trajectories of N episodes"
        ) from None
    except ValueError as err:  # an index of another format, or not JSON
        raise DamagedFileError(f"{err}; {RERUN}") from None
    path = directory / "scenario.toml"
    if not path.is_file():
        raise DamagedFileError(f"{directory}: no scenario.toml beside the trajectories; {RERUN}")
    try:
        scenario = load_scenario(path)
    except ScenarioError as err:
        raise DamagedFileError(f"{err} (the run's own scenario.toml); {RERUN}") from None
    recorded_for = getattr(store, "identity", {}).get("scenario_sha256")
    if recorded_for is not None and recorded_for != scenario_digest(scenario):
        raise DamagedFileError(
            f"{directory}: its trajectories were recorded for another scenario than its "
            "scenario.toml (copied from another run?); rerun `uavintercept run`"
        )
    return RecordedRun(directory, store, scenario)


def _plain(value):
    """A NumPy scalar as a Python one."""
    return value.item() if hasattr(value, "item") else value
