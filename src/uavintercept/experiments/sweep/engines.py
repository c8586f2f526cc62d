"""Engines: where a sweep's tasks run, all through Dask's own futures.

- a ``distributed.LocalCluster`` of worker processes on this machine, one thread each (the
  default: one worker per core);
- an existing Dask cluster at a scheduler address (``dask scheduler`` and ``dask worker``,
  with uavintercept installed on the workers);
- ``workers = 1``: the tasks run one after the other in this process, without Dask (for
  debugging: breakpoints and tracebacks where they happen).

The client keeps a bounded window of tasks submitted (twice the cluster's threads) and
submits the next as each result arrives (``distributed.as_completed``), so its memory holds
a few tasks' tables whatever the size of the sweep. Dask reruns a task whose worker died
(the scheduler reschedules it) and retries one that raised (``retries``).
"""

from __future__ import annotations

import importlib.util
import itertools
import logging
from collections.abc import Callable, Iterable, Iterator
from contextlib import contextmanager
from dataclasses import dataclass
from functools import partial

import pandas as pd

from uavintercept.config.limits import WORKERS_PER_CORE, is_int
from uavintercept.errors import shown
from uavintercept.experiments.sweep import address
from uavintercept.experiments.sweep.model import SweepError
from uavintercept.experiments.sweep.tasks import Job, run_job
from uavintercept.machine import cores

OnResult = Callable[[Job, pd.DataFrame, int], None]
RETRIES = 2  # a task that raised is tried this many more times (then the sweep stops)
WORKER_WAIT_S = 60.0  # how long an external cluster may take to show its first worker
LOCAL_WORKER_CONFIG = {"distributed.worker.profile.enabled": False}
CONNECT_S = 10  # how long connecting to a scheduler may take, s


@dataclass(frozen=True)
class Engine:
    """Where tasks run: ``scheduler`` (an address) or ``workers`` local processes."""

    workers: int | None = None  # None: one per core
    scheduler: str | None = None

    def __post_init__(self) -> None:
        if self.workers is not None and not (
            is_int(self.workers) and 1 <= self.workers <= max_workers()
        ):
            raise SweepError(
                f"--workers: must be from 1 to {max_workers()} here ({WORKERS_PER_CORE} per "
                f"core, {cores()} cores) (got {shown(self.workers)})"
            )
        if self.workers is not None and self.scheduler is not None:
            raise SweepError("--workers and --scheduler: give one (a cluster has its workers)")
        if self.scheduler is not None:
            address.parse(self.scheduler)

    @property
    def in_process(self) -> bool:
        """Whether the tasks run in this process, without Dask."""
        return self.scheduler is None and self.local_workers == 1

    @property
    def local_workers(self) -> int:
        """Worker processes of the local cluster."""
        return self.workers if self.workers is not None else cores()

    def describe(self) -> str:
        """A few words for the progress line."""
        if self.scheduler is not None:
            return f"scheduler {self.scheduler}"
        if self.in_process:
            return "in-process"
        return f"LocalCluster, {self.local_workers} workers"


def max_workers() -> int:
    """The most local worker processes a sweep may start: ``WORKERS_PER_CORE`` per core."""
    return WORKERS_PER_CORE * cores()


def check_installed(engine: Engine) -> None:
    """Refuse, before anything is played, an engine whose packages are missing: SciPy (the
    statistics: qmc samples, bootstrap intervals) always, Dask unless in-process.

    Raises:
        SweepError: one line naming what is missing and the extra that installs it.
    """
    wanted = ["scipy"] + ([] if engine.in_process else ["distributed"])
    missing = [name for name in wanted if importlib.util.find_spec(name) is None]
    if missing:
        alone = (
            " (--workers 1 plays in this process, without Dask)"
            if missing == ["distributed"]
            else ""
        )
        raise SweepError(
            f"{' and '.join(missing)} not installed: pip install 'uavintercept[sweep]'{alone}"
        )


@contextmanager
def started(engine: Engine) -> Iterator[Callable[..., None]]:
    """Start (or connect to) the engine; yields ``run(jobs, key_prefix=, on_result=)``, which
    runs every job and hands each result to ``on_result`` as it arrives (in any order).

    ``run``'s arguments: the jobs (consumed lazily); a name of the sweep for the tasks' Dask
    keys (``<prefix>-<task key>``); ``on_result(job, episodes table, agent-steps)``, called in
    this process.

    Raises:
        SweepError: the sweep extra is not installed (:func:`check_installed`), nothing
            listens at the scheduler's address, what answers is not a Dask scheduler, or it
            shows no worker in time.
    """
    check_installed(engine)
    if engine.in_process:

        def run_here(jobs: Iterable[Job], *, key_prefix: str, on_result: OnResult) -> None:
            for job in jobs:
                on_result(job, *run_job(job))

        yield run_here
        return
    from distributed import Client, LocalCluster

    if engine.scheduler is None:
        import dask

        # the workers' statistical profiler (stack samples every 10 ms) measured as some 25%
        # of a task's time; the nanny hands this setting to each worker, restarts included
        with dask.config.set(LOCAL_WORKER_CONFIG):
            cluster = LocalCluster(
                n_workers=engine.local_workers,
                threads_per_worker=1,
                processes=True,
                host="127.0.0.1",
                dashboard_address=None,
                silence_logs=logging.ERROR,
            )
            with cluster, Client(cluster) as client:
                yield partial(_submit_all, client)
        return
    address.look_for(engine.scheduler)  # (nothing there: said at once, not after CONNECT_S)
    try:
        client = Client(engine.scheduler, timeout=CONNECT_S)
    except (OSError, TimeoutError) as err:
        raise SweepError(f"--scheduler {engine.scheduler}: cannot connect ({err})") from None
    except Exception as err:  # (a server that is not Dask's: its bytes are no Dask message)
        raise SweepError(
            f"--scheduler {engine.scheduler}: what answers there is not a Dask scheduler "
            f"({type(err).__name__}); give the address `dask scheduler` prints"
        ) from None
    with client:
        try:
            client.wait_for_workers(1, timeout=WORKER_WAIT_S)
        except TimeoutError:
            raise SweepError(
                f"--scheduler {engine.scheduler}: no worker joined within "
                f"{WORKER_WAIT_S:.0f} s (start some with `dask worker {engine.scheduler}`)"
            ) from None
        _check_cluster_environment(client, engine.scheduler)
        yield partial(_submit_all, client)


def _check_cluster_environment(client, address: str) -> None:
    """Refuse a cluster whose scheduler or workers cannot import this uavintercept (both
    unpickle the tasks): one line naming the process, instead of Dask's traceback."""
    from uavintercept.version import __version__

    probe = "__import__('uavintercept').__version__"  # eval: a builtin, importable anywhere
    hint = (
        "start `dask scheduler` and `dask worker` from the Python environment where "
        f"uavintercept {__version__} is installed"
    )
    try:
        found = {"the scheduler": client.run_on_scheduler(eval, probe)}
        found |= {f"worker {w}": v for w, v in client.run(eval, probe).items()}
    except Exception as err:  # the remote ImportError, or Dask's deserialisation error
        raise SweepError(
            f"--scheduler {address}: the cluster cannot import uavintercept "
            f"({type(err).__name__}: {str(err).splitlines()[0] if str(err) else ''}); {hint}"
        ) from None
    for who, version in found.items():
        if version != __version__:
            raise SweepError(
                f"--scheduler {address}: {who} has uavintercept {version}, this process "
                f"{__version__}; {hint}"
            )


def _submit_all(client, jobs: Iterable[Job], *, key_prefix: str, on_result: OnResult) -> None:
    from distributed import as_completed

    threads = sum(client.nthreads().values())
    window = max(2, 2 * threads)
    pending: Iterator[Job] = iter(jobs)
    running: dict[str, Job] = {}

    def submit(job: Job):
        key = f"{key_prefix}-{job.task.key}"
        running[key] = job
        return client.submit(run_job, job, key=key, pure=False, retries=RETRIES)

    queue = as_completed([submit(job) for job in itertools.islice(pending, window)])
    for future in queue:
        job = running.pop(future.key)
        table, agent_steps = future.result()
        future.release()
        on_result(job, table, agent_steps)
        following = next(pending, None)
        if following is not None:
            queue.add(submit(following))
