"""The command line (typer): every command is a thin call into the library.

Each command group lives in a module of its own and imports the heavy libraries (NumPy,
Numba, pandas, matplotlib) only inside the commands that need them, so ``--help`` answers
at once. A user's mistake prints one line ``error: ...`` and exits with status 2
(:mod:`uavintercept.cli.errors`).
"""

from __future__ import annotations

import warnings

import typer

app = typer.Typer(
    add_completion=False,
    no_args_is_help=False,
    help="UAV swarm active interception: simulate, run experiments, reproduce the study.",
)


@app.callback()
def _setup() -> None:
    """UAV swarm active interception: simulate, run experiments, reproduce the study."""
    warnings.formatwarning = lambda message, *args, **kwargs: f"warning: {message}\n"


# each module adds its commands to ``app`` (order: the order of ``--help``)
from uavintercept.cli import (  # noqa: E402, F401
    animate,
    experiment,
    hj,
    info,
    run,
    scenario,
)
