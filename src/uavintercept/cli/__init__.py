"""The command line (typer): every command is a thin call into the library.

Each command group lives in a module of its own and imports the heavy libraries (NumPy,
Numba, pandas, pydantic, matplotlib) only inside the commands that need them, so ``--help``
answers at once (``tests/test_cli_light.py`` keeps them out; ``benchmarks/first_contact.py``
times it). A user's mistake prints one line ``error: ...`` and exits with status 2; a problem of
the environment exits with status 1, a bug with status 3 (:mod:`uavintercept.cli.errors`, whose
group class also prints click's own usage errors on one line).

Help is formatted as plain text (``rich_markup_mode=None``): typer's rich help formatter
imports Markdown and syntax-highlighting libraries, some 0.25 s before the first line. The
command modules do not use ``from __future__ import annotations``: typer would then evaluate
every parameter's annotation string when it builds the commands, 20-50 ms of each ``--help``.
Help texts are plain text as well (no reST or Markdown markup: it would be printed as is).
"""

from __future__ import annotations

import warnings

import typer

from uavintercept.cli.errors import OneLineErrors


class LightGroup(OneLineErrors):
    """A command group whose ``--help`` option needs no value coercion when it is absent.

    Typer coerces every parameter value through a pydantic adapter except a flag that is
    already a bool; an absent ``--help`` of a group is None, so ``uavintercept run --help``
    would import pydantic (about 0.1 s) to coerce the group's own unused help flag. Its
    default False keeps it on the bool path.
    """

    def get_help_option(self, ctx):
        option = super().get_help_option(ctx)
        if option is not None and option.default is None:
            option.default = False
        return option


SETTINGS = {"help_option_names": ["-h", "--help"]}


def light_app(**kwargs) -> typer.Typer:
    """A typer app (or sub-app) with plain-text help and the light help flag."""
    return typer.Typer(
        cls=LightGroup,
        rich_markup_mode=None,
        pretty_exceptions_enable=False,
        add_completion=False,
        context_settings=SETTINGS,
        **kwargs,
    )


app = light_app(
    no_args_is_help=True,
    help="UAV swarm active interception: simulate, run experiments, reproduce the study.\n\n"
    "Start with: uavintercept run (the study's Fig. 8 case, written to results/seed-fig8). "
    "uavintercept COMMAND --help explains each command.",
)


@app.callback()
def _setup() -> None:
    """Set up the warnings' format (one line each)."""
    warnings.formatwarning = lambda message, *args, **kwargs: f"warning: {message}\n"


# each module adds its commands to ``app``, in the order of ``--help``
# isort: off
from uavintercept.cli import (  # noqa: E402, F401, I001
    run,
    animate,
    replay,
    experiment,
    sweep,
    leaderboard,
    calibrate,
    scenario,
    cache,
    hj,
    hj_play,
    info,
)
# isort: on
