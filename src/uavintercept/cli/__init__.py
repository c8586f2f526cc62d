"""The command line (typer): every command is a thin call into the library.

Each command group lives in a module of its own and imports the heavy libraries (NumPy,
Numba, pandas, matplotlib) only inside the commands that need them, so ``--help`` answers
at once. A user's mistake prints one line ``error: ...`` and exits with status 2; a problem of
the environment exits with status 1, a bug with status 3 (:mod:`uavintercept.cli.errors`).
"""

from __future__ import annotations

import warnings

import typer

from uavintercept.cli.errors import OneLineErrors

app = typer.Typer(
    cls=OneLineErrors,
    pretty_exceptions_enable=False,
    add_completion=False,
    no_args_is_help=False,
    help="UAV swarm active interception: simulate, run experiments, reproduce the study.",
)


@app.callback()
def _setup() -> None:
    """UAV swarm active interception: simulate, run experiments, reproduce the study."""
    warnings.formatwarning = lambda message, *args, **kwargs: f"warning: {message}\n"


# each module adds its commands to ``app``
from uavintercept.cli import (  # noqa: E402, F401
    animate,
    cache,
    experiment,
    info,
    replay,
    run,
    scenario,
    sweep,
)
