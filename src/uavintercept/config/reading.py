"""Reading the TOML files the project reads (scenarios, a run's ``scenario.toml``), safely.

Before anything is parsed: the path must be a regular file (a directory, a device such as
``/dev/null``, a named pipe or a socket is named for what it is, and never opened), at most
``MAX_CONFIG_BYTES`` long, UTF-8 text (a leading byte-order mark is accepted) with LF or CRLF
line breaks: a lone carriage return is refused, as TOML does not count it as a line break.
Tables and arrays may nest ``MAX_CONFIG_DEPTH`` deep. Every value is then held to the
documented limits (``plain_config``): integers within int64, floats finite and at most
``MAX_MAGNITUDE``, no dates or times. Each refusal is one line naming the file and the place.
"""

from __future__ import annotations

import errno
import math
import numbers
import os
import re
import stat
import tomllib
from datetime import date, datetime, time
from enum import Enum
from pathlib import Path
from typing import Any

from uavintercept.config.limits import (
    MAX_CONFIG_BYTES,
    MAX_CONFIG_DEPTH,
    MAX_CONFIG_VALUES,
    MAX_MAGNITUDE,
    SEED_BOUND,
)
from uavintercept.errors import PlaceError, ScenarioError, shown, shown_path

NOT_FILES = (  # what a path can be other than a regular file, in words
    (stat.S_ISDIR, "is a directory"),
    (stat.S_ISCHR, "is a character device (like /dev/null)"),
    (stat.S_ISBLK, "is a block device"),
    (stat.S_ISFIFO, "is a named pipe (FIFO)"),
    (stat.S_ISSOCK, "is a socket"),
)


def read_config_text(path: Path | str, what: str = "scenario file") -> str:
    """The text of the TOML file at ``path``, checked as the module docstring says.

    Raises:
        ScenarioError: no such file, not a regular file, too large, not UTF-8, lone CRs.
        PlaceError: the file exists but cannot be read (permissions, I/O).
    """
    name = shown_path(path)
    try:
        info = os.stat(path)
    except OSError as err:
        raise _missing(err, name, what) from None
    for test, words in NOT_FILES:
        if test(info.st_mode):
            raise ScenarioError(f"{name}: {words}, not a {what}")
    if info.st_size > MAX_CONFIG_BYTES:
        raise ScenarioError(
            f"{name}: {info.st_size:,} bytes; a {what} is at most {MAX_CONFIG_BYTES:,}"
        )
    try:
        with open(path, "rb") as f:
            raw = f.read(MAX_CONFIG_BYTES + 1)
    except OSError as err:
        raise PlaceError(err.errno, f"cannot read the {what}: {err.strerror}", name) from None
    if len(raw) > MAX_CONFIG_BYTES:
        raise ScenarioError(
            f"{name}: more than {MAX_CONFIG_BYTES:,} bytes; a {what} is at most that"
        )
    try:
        text = raw.decode("utf-8")
    except UnicodeDecodeError as err:
        line = raw[: err.start].count(b"\n") + 1
        raise ScenarioError(
            f"{name}: line {line}: not UTF-8 text (byte 0x{raw[err.start]:02x}); save the file "
            "as UTF-8"
        ) from None
    text = text.removeprefix("\ufeff")
    lone_cr = re.search("\r(?!\n)", text)
    if lone_cr:
        line = text.count("\n", 0, lone_cr.start()) + text.count("\r", 0, lone_cr.start()) + 1
        raise ScenarioError(
            f"{name}: line {line}: a carriage return alone (old Mac line ending) is not a line "
            "break in TOML; save the file with LF or CRLF line endings"
        )
    return text


def _missing(err: OSError, name: str, what: str) -> Exception:
    """The error for a path that cannot even be looked at."""
    if err.errno == errno.ENOENT:
        return ScenarioError(f"{name}: the {what} does not exist")
    if err.errno == errno.ENOTDIR:
        return ScenarioError(
            f"{name}: a part of the path before the last is a file, not a directory"
        )
    if err.errno == errno.ENAMETOOLONG:
        return ScenarioError(
            f"{name}: the path, or a name in it, is longer than this system allows (a name is "
            "at most 255 bytes, a path 4,096)"
        )
    if err.errno == errno.ELOOP:
        return ScenarioError(f"{name}: too many levels of symbolic links")
    return PlaceError(err.errno, f"cannot look at the {what}: {err.strerror}", name)


# what the depth scan looks at: line breaks, comments, string openings and brackets
_TOKEN = re.compile(r"""\n|#|\"\"\"|'''|"|'|[\[\]{}]""")
_CLOSE = {
    '"""': re.compile(r'\\.|"""', re.DOTALL),
    "'''": re.compile(r"'''"),
    '"': re.compile(r'\\.|"|\n'),
    "'": re.compile(r"'|\n"),
}


def nesting_line(text: str, limit: int = MAX_CONFIG_DEPTH) -> int | None:
    """The line where arrays and inline tables first nest deeper than ``limit``, or None.

    A scan of the brackets outside strings and comments, so that a deeply nested file is
    refused before the parser recurses into it.
    """
    depth, line, i = 0, 1, 0
    while (m := _TOKEN.search(text, i)) is not None:
        tok, i = m.group(), m.end()
        if tok == "\n":
            line += 1
        elif tok == "#":
            end = text.find("\n", i)
            i = len(text) if end < 0 else end
        elif tok in _CLOSE:  # skip the string (escapes included); count its line breaks
            closer, j = _CLOSE[tok], i
            while (c := closer.search(text, j)) is not None and c.group() not in (tok, "\n"):
                j = c.end()
            # the end: after the closing quotes, or before the line break that ends an
            # unterminated one-line string (the parser reports it), or the end of the text
            j = len(text) if c is None else (c.start() if c.group() == "\n" else c.end())
            line += text.count("\n", i, j)
            i = j
        elif tok in "[{":
            depth += 1
            if depth > limit:
                return line
        else:
            depth -= 1
    return None


def parse_toml(text: str, source: str) -> dict:
    """Parse TOML text after the nesting check; one-line ``ScenarioError`` on failure."""
    line = nesting_line(text)
    if line is not None:
        raise ScenarioError(
            f"{source}: line {line}: arrays or tables nested more than {MAX_CONFIG_DEPTH} deep"
        )
    try:
        return tomllib.loads(text)
    except tomllib.TOMLDecodeError as err:
        raise ScenarioError(f"{source}: not valid TOML: {err}") from None
    except RecursionError:  # (the scan above prevents it; kept as the last guard)
        raise ScenarioError(f"{source}: nested too deep to parse") from None


def plain_config(data: object, source: str) -> object:
    """``data`` as plain JSON-ready values (dict, list, str, int, float, bool, None), held to
    the limits: at most ``MAX_CONFIG_DEPTH`` deep and ``MAX_CONFIG_VALUES`` values, integers in
    [-2**63, 2**63), floats finite and at most ``MAX_MAGNITUDE`` in magnitude, no dates.

    Raises:
        ScenarioError: ``<source>: <key>: <what is wrong> (got <value>)``.
    """
    count = [0]

    def walk(value: object, key: str, depth: int) -> object:
        where = f"{source}: {key}" if key else source
        if depth > MAX_CONFIG_DEPTH:
            raise ScenarioError(
                f"{where}: tables and arrays nested more than {MAX_CONFIG_DEPTH} deep"
            )
        count[0] += 1
        if count[0] > MAX_CONFIG_VALUES:
            raise ScenarioError(f"{source}: more than {MAX_CONFIG_VALUES:,} values")
        if isinstance(value, dict):
            out = {}
            for k, v in value.items():
                if not isinstance(k, str):
                    raise ScenarioError(f"{where}: keys must be strings (got {shown(k)})")
                out[k] = walk(v, f"{key}.{k}" if key else k, depth + 1)
            return out
        if isinstance(value, list | tuple):
            return [walk(v, f"{key}[{n}]", depth + 1) for n, v in enumerate(value)]
        if isinstance(value, Enum):
            return walk(value.value, key, depth)
        if isinstance(value, str):
            try:
                value.encode("utf-8")
            except UnicodeEncodeError:  # (undecodable bytes of a command line)
                raise ScenarioError(f"{where}: not UTF-8 text (got {shown(value)})") from None
            return value
        if value is None or isinstance(value, bool):
            return value
        if isinstance(value, numbers.Integral):
            if not -SEED_BOUND <= int(value) < SEED_BOUND:
                raise ScenarioError(f"{where}: an integer beyond 64 bits (got {shown(value)})")
            return int(value)
        if isinstance(value, numbers.Real):
            x = float(value)
            if not math.isfinite(x):
                hint = '; no limit is written "inf"' if key.endswith("turn_rate_deg_s") else ""
                raise ScenarioError(f"{where}: must be a finite number (got {shown(value)}){hint}")
            if abs(x) > MAX_MAGNITUDE:
                raise ScenarioError(
                    f"{where}: must be at most 1e9 in magnitude (got {shown(value)})"
                )
            return x
        if isinstance(value, datetime | date | time):
            raise ScenarioError(f"{where}: a date or time is not a value uavintercept reads "
                                f"(got {value})")  # fmt: skip
        raise ScenarioError(f"{where}: not a value a scenario can hold (got {shown(value)})")

    return walk(data, "", 0)


def flatten(table: dict, prefix: str = "") -> dict[str, Any]:
    """Nested TOML tables as dotted keys: ``{"search": {"region": "whole"}}`` ->
    ``{"search.region": "whole"}``."""
    out = {}
    for key, value in table.items():
        path = f"{prefix}{key}"
        if isinstance(value, dict):
            out.update(flatten(value, f"{path}."))
        else:
            out[path] = value
    return out
