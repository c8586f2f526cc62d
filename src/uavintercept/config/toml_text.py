"""A scenario as readable TOML: arrays on one line, every field, unset ones as comments.

``tomli_w`` writes nested arrays one number per line and has no way to write an absent
(None) value, so ``uavintercept scenario show`` printed each coordinate on its own line and
left the optional fields out. :func:`scenario_toml` writes the tables of a scenario's JSON
dump in their order, arrays inline, and each optional field that is not set as a comment
line ``# name: not set (optional)`` in its table. ``tomllib`` reads the text back to the same
data (the unset fields, being comments, come back absent, which is their default).
"""

from __future__ import annotations

import math

import tomli_w

UNSET = "not set (optional)"


def _value(v: object) -> str:
    """One TOML value, arrays and tables inline."""
    if isinstance(v, bool):
        return "true" if v else "false"
    if isinstance(v, int):
        return str(v)
    if isinstance(v, float):
        if math.isinf(v):
            return "inf" if v > 0 else "-inf"
        if math.isnan(v):
            return "nan"
        return repr(v)
    if isinstance(v, str):
        return tomli_w.dumps({"x": v})[4:].rstrip("\n")
    if isinstance(v, list | tuple):
        return "[" + ", ".join(_value(x) for x in v) + "]"
    if isinstance(v, dict):
        return "{ " + ", ".join(f"{_key(k)} = {_value(x)}" for k, x in v.items()) + " }"
    raise TypeError(f"cannot write {type(v).__name__} as TOML: {v!r}")


def _key(k: str) -> str:
    bare = k.replace("_", "").replace("-", "").isalnum() and k.isascii()
    return k if bare else _value(k)


def _table(data: dict, path: list[str], out: list[str]) -> None:
    """Append the table at ``path``: its plain fields, then its sub-tables."""
    if path:
        out.append(f"\n[{'.'.join(_key(p) for p in path)}]")
    subtables = []
    for k, v in data.items():
        if isinstance(v, dict):
            subtables.append((k, v))
        elif v is None:
            out.append(f"# {_key(k)}: {UNSET}")
        else:
            out.append(f"{_key(k)} = {_value(v)}")
    for k, v in subtables:
        _table(v, [*path, k], out)


def scenario_toml(data: dict, header: str = "") -> str:
    """TOML text of a scenario's ``model_dump(mode="json")`` (None marks an unset field).

    Args:
        data: the nested dict of fields; a None value is written as a comment.
        header: comment lines to put first (each without its ``#``), or "".
    """
    out = [f"# {line}" if line else "#" for line in header.splitlines()]
    _table(data, [], out)
    return "\n".join(out).lstrip("\n") + "\n"
