"""The command line's error boundary: a user's mistake is one line and exit status 2."""

from __future__ import annotations

import sys
from functools import wraps

import typer


def user_errors(func):
    """Turn a user's mistake (a bad scenario, an unknown name, an unusable output directory)
    into one line ``error: ...`` on standard error and exit status 2."""

    @wraps(func)
    def wrapper(*args, **kwargs):
        from uavintercept.config.scenario import ScenarioError
        from uavintercept.records.output import OutputError

        try:
            return func(*args, **kwargs)
        except (ScenarioError, OutputError) as err:
            from rich.markup import escape

            from uavintercept.cli.display import err_console

            # (escaped: a message may hold brackets, e.g. pip install 'uavintercept[anim]')
            message = escape(str(err))
            err_console.print(f"[bold red]error:[/] {message}", highlight=False, soft_wrap=True)
            raise typer.Exit(2) from None

    return wrapper


def out(text: str) -> None:
    """Write text to standard output as it is (no markup)."""
    sys.stdout.write(text)
