"""One line from pydantic's validation error: the field, the value and what is allowed.

Scenarios, sweep files and calibration files are validated by pydantic models; a user sees
the first error as ``<field>: <what is wrong> (got <value>)``, its location written with the
keys and indices of the file (not pydantic's union and validator tags).
"""

from __future__ import annotations

from pydantic import ValidationError

from uavintercept.errors import shown

UNION_MEMBERS = {
    "float": "a number",
    "int": "an integer",
    "str": "a string",
    "bool": "true or false",
}


def _is_tag(part: object) -> bool:
    """A part of pydantic's error location that names a union member or a validator
    (``float``, ``list[float]``, ``function-after[...]``), not a key."""
    return isinstance(part, str) and (
        part in ("float", "int", "str", "bool", "list", "dict", "tuple", "none")
        or "[" in part
        or part.startswith(("function-", "literal", "json-or-python", "lax-or-strict"))
    )


def _data_loc(loc: tuple, data: object) -> list[str]:
    """The parts of pydantic's error location that are keys or indices (the tags of union
    members and validators left out; a missing key is kept: it is what the error names)."""
    parts, node = [], data
    for p in loc:
        if isinstance(node, dict) and p in node:
            parts.append(str(p))
            node = node[p]
        elif isinstance(node, list) and isinstance(p, int) and 0 <= p < len(node):
            parts.append(f"[{p}]")
            node = node[p]
        elif not _is_tag(p):
            parts.append(f"[{p}]" if isinstance(p, int) else str(p))
            node = None
    return parts


def describe_error(
    err: ValidationError, data: object = None, schema: str = "uavintercept scenario schema"
) -> str:
    """One line naming the field, the value and what is allowed, from pydantic's first error
    (for a value that fits none of a union's members: what each member takes; for missing
    keys: every key missing beside the first). ``schema`` is the command printing the file's
    schema, named after an unknown key."""
    errors = err.errors()
    first = errors[0]
    if first["type"] == "missing":
        return _missing(errors, first, data)
    if isinstance(first.get("input"), list):  # a list in a union: the list member's error
        first = next((e for e in errors if any("list" in str(p) for p in e["loc"])), first)
    parts = _data_loc(first["loc"], data) if data is not None else [str(p) for p in first["loc"]]
    loc = ".".join(parts).replace(".[", "[")
    if first["type"] == "extra_forbidden":
        return f"unknown key '{loc}' (check the spelling; see `{schema}`)"
    msg = first["msg"].removeprefix("Value error, ")
    same = [
        e
        for e in errors
        if e.get("input") == first.get("input") and len(e["loc"]) == len(first["loc"])
    ]
    if len(same) > 1 and first["type"] != "finite_number":  # a union: say what it takes
        kinds = [UNION_MEMBERS.get(str(e["loc"][-1]), "a list" if "list" in str(e["loc"][-1])
                                   else str(e["loc"][-1])) for e in same]  # fmt: skip
        msg = "must be " + " or ".join(dict.fromkeys(kinds))
    value = first.get("input")
    got = (
        ""
        if isinstance(value, dict) or first["type"] == "value_error"
        else f" (got {shown(value)})"
    )
    return f"{loc}: {msg}{got}" if loc else f"{msg}{got}"


def _missing(errors: list, first: dict, data: object) -> str:
    """``<table>: missing <key>, <key> and <key>`` for the keys missing beside ``first``."""
    parent = first["loc"][:-1]
    names = [
        str(e["loc"][-1]) for e in errors if e["type"] == "missing" and e["loc"][:-1] == parent
    ]
    where = ".".join(_data_loc(parent, data)).replace(".[", "[") if data is not None else ""
    keys = [f"'{n}'" for n in dict.fromkeys(names)]
    listed = keys[0] if len(keys) == 1 else f"{', '.join(keys[:-1])} and {keys[-1]}"
    what = "a required key" if len(keys) == 1 else "required keys"
    return f"{where + ': ' if where else ''}missing {what}: {listed}"


FILE_KINDS = {  # the kinds of TOML file the project reads: a key only it has at the top
    "sweep file": ("sweep",),
    "calibration file": ("target", "param", "budget", "fig8"),
    "scenario file": ("defenders", "attackers", "region", "protected_area", "dt_s", "t_max_s"),
}
RUN_WITH = {
    "sweep file": "uavintercept sweep FILE",
    "calibration file": "uavintercept calibrate FILE",
    "scenario file": "uavintercept run FILE",
}


def other_kind(data: object, expected: str) -> str | None:
    """When ``data`` (a file's top-level table) has the keys of another kind of file than
    ``expected`` and none of ``expected``'s: a sentence saying which and how to use it."""
    if not isinstance(data, dict):
        return None
    keys = set(data)
    if keys & set(FILE_KINDS.get(expected, ())):
        return None
    for kind, marks in FILE_KINDS.items():
        found = sorted(keys & set(marks))
        if kind != expected and found:
            return (
                f"this looks like a {kind} (it has {found[0]!r}), not a {expected}; run it "
                f"with `{RUN_WITH[kind]}`"
            )
    return None
