"""The kinds of failure a user can meet, and how each reaches the command line.

``UserError``: the input is wrong (a bad value, an unknown name, a damaged or foreign result
file). Its message is one line, ``<where>: <field or file>: <what is wrong> (got <value>)``;
the command line prints ``error: <message>`` and exits with status 2.

``PlaceError``: the environment refuses (a directory that cannot be created, no permission,
a full disk). The message names the path and the cause; exit status 1. Any ``OSError`` that
reaches the command line is reported the same way (``describe_os_error``).

Anything else is a bug: the command line says so, prints the traceback and exits with status 3
(:mod:`uavintercept.cli.errors`).
"""

from __future__ import annotations

import os

EXIT_USER = 2  # a mistake in the input
EXIT_ENVIRONMENT = 1  # the system refused (permissions, disk full, ...)
EXIT_BUG = 3  # an internal error: a bug to report


class UserError(ValueError):
    """A mistake in the input or a damaged input file; the message is one line."""


class ScenarioError(UserError):
    """A scenario, or an argument of a run, that cannot be used; the message names the field
    and the value (``uavintercept.ScenarioError``)."""


class DamagedFileError(UserError):
    """A file that should have been written by uavintercept is missing, truncated, altered or
    belongs to another run; the message names the file and what to do."""


class PlaceError(OSError):
    """A path that cannot be read, created or written for a reason of the environment."""


def shown(value: object, limit: int = 80) -> str:
    """``repr(value)`` cut to ``limit`` characters, for the ``(got ...)`` of a message (a
    boolean as TOML writes it: ``true``, ``false``)."""
    text = str(value).lower() if isinstance(value, bool) else repr(value)
    return text if len(text) <= limit else f"{text[: limit - 15]}... ({len(text)} chars)"


def shown_path(path: os.PathLike | str, limit: int = 120) -> str:
    """A path for a message: as given, cut in the middle when it is very long."""
    text = os.fspath(path)
    if len(text) <= limit:
        return text
    return f"{text[:40]}...{text[-40:]} ({len(text)} characters)"


def describe_os_error(err: OSError) -> str:
    """One line for an OSError: the path (or paths) and the cause in words."""
    cause = err.strerror or str(err) or type(err).__name__
    names = [n for n in (err.filename, err.filename2) if n is not None]
    where = " -> ".join(shown_path(n) for n in names)
    return f"{where}: {cause}" if where else cause
