"""The command line's one error boundary (see :mod:`uavintercept.errors` for the kinds).

Every command is wrapped in :func:`user_errors`; the application's group is
:class:`OneLineErrors`, which prints click's own usage errors (an unknown option, a value that
is not an integer, a count out of range) on one line too. What reaches the user:

- a mistake in the input: ``error: <where>: <field or file>: <what is wrong> (got <value>)``
  on standard error, exit status 2;
- a problem of the environment (permissions, a full disk, a path that cannot be created, out
  of memory): one line naming the path and the cause, exit status 1;
- Ctrl-C: ``error: interrupted``, exit status 130;
- a bug: a line saying so and how to report it, then the traceback, exit status 3.
"""

from __future__ import annotations

import sys
import traceback
from functools import wraps

import typer
from typer.core import TyperGroup

from uavintercept.errors import EXIT_BUG, EXIT_ENVIRONMENT, EXIT_USER

TRACEBACK_FRAMES = 40  # a bug's traceback shows at most this many innermost frames
# click's exception base, whether typer vendors click (typer >= 0.26) or uses it
ClickException = next(c for c in typer.BadParameter.__mro__ if c.__name__ == "ClickException")
PASSED_ON = (typer.Exit, typer.Abort, ClickException)  # typer's own signals and usage errors
MEMORY_ADVICE = {  # what to ask for less of, by command (its function's name)
    "run": "fewer --episodes, a smaller --batch-size or --record",
    "experiment": "fewer --episodes or a smaller --chunk-size",
    "reproduce": "fewer --episodes",
    "sweep": "fewer cells, a smaller sweep.block or fewer --workers",
    "sweep_plot": "a sweep of fewer cells",
    "calibrate": "smaller budget.rungs or budget.final_pairs",
    "hj_solve": "a smaller --grid or --horizon",
    "hj_plot": "a smaller --grid or --horizon, fewer --compare rows",
    "hj_crosscheck": "a smaller --grid, fewer starts (a larger --step)",
    "hj_compare": "fewer --episodes",
    "replay": "fewer --episode",
    "animate": "a smaller --dpi or fewer frames (a larger --step-stride)",
}


def printable(text: str) -> str:
    """``text`` on one line, with what the terminal cannot show (undecodable bytes of the
    command line, control characters) escaped."""
    one_line = " ".join(str(text).split())
    return "".join(c if c.isprintable() else ascii(c)[1:-1] for c in one_line)


def report(message: str) -> None:
    """Write ``error: <message>`` as one line on standard error (no markup, no wrapping)."""
    sys.stderr.write(f"error: {printable(message)}\n")
    sys.stderr.flush()


def _command_name(ctx: typer.Context | None) -> str:
    """The command as typed after the program's name (``run``, ``scenario validate``)."""
    if ctx is None:
        return "uavintercept"
    words = ctx.command_path.split()
    return " ".join(words[1:]) or words[0]


def user_errors(func):
    """Run a command inside the error boundary (see the module docstring)."""

    @wraps(func)
    def wrapper(*args, **kwargs):
        from uavintercept.errors import UserError, describe_os_error

        try:
            return func(*args, **kwargs)
        except PASSED_ON:
            raise
        except UserError as err:
            report(str(err))
            raise typer.Exit(EXIT_USER) from None
        except MemoryError:
            advice = MEMORY_ADVICE.get(func.__name__, MEMORY_ADVICE["run"])
            report(f"out of memory: ask for less at once ({advice}; the limits are in "
                   "docs/model.md#limits)")  # fmt: skip
            raise typer.Exit(EXIT_ENVIRONMENT) from None
        except OSError as err:
            report(describe_os_error(err))
            raise typer.Exit(EXIT_ENVIRONMENT) from None
        except KeyboardInterrupt:
            report("interrupted")
            raise typer.Exit(130) from None
        except Exception as err:
            bug(err)
            raise typer.Exit(EXIT_BUG) from None

    return wrapper


def bug(err: BaseException) -> None:
    """Say that ``err`` is a bug of uavintercept, how to report it, and show its traceback."""
    from uavintercept.version import __version__

    report(
        f"internal error in uavintercept {__version__}, a bug rather than a mistake in your "
        f"input ({type(err).__name__}: {err}); please report it to the maintainers with the "
        "command line, the scenario file and the traceback below"
    )
    lines = traceback.format_exception(err, limit=-TRACEBACK_FRAMES)
    sys.stderr.write(printable_lines("".join(lines)))


def printable_lines(text: str) -> str:
    """``text`` with undecodable characters escaped, line breaks kept."""
    return text.encode("utf-8", "backslashreplace").decode("utf-8")


class OneLineErrors(TyperGroup):
    """The application's group: click's usage errors as one ``error:`` line, exit status 2."""

    def main(self, args=None, prog_name=None, complete_var=None, standalone_mode=True, **extra):
        if not standalone_mode:
            return super().main(args, prog_name, complete_var, standalone_mode=False, **extra)
        try:
            code = super().main(args, prog_name, complete_var, standalone_mode=False, **extra)
        except ClickException as err:
            if type(err).__name__ == "NoArgsIsHelpError":  # (the help, as click shows it)
                err.show()
                sys.exit(err.exit_code)
            ctx = getattr(err, "ctx", None)
            hint = f" (see '{ctx.command_path} --help')" if ctx is not None else ""
            report(f"{_command_name(ctx)}: {err.format_message().rstrip('.')}{hint}")
            sys.exit(err.exit_code)
        except typer.Abort:
            report("aborted")
            sys.exit(EXIT_ENVIRONMENT)
        sys.exit(code if isinstance(code, int) else 0)


def out(text: str) -> None:
    """Write text to standard output as it is (no markup)."""
    sys.stdout.write(text)
