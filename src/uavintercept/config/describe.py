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


def describe_error(err: ValidationError, data: object = None) -> str:
    """One line naming the field, the value and what is allowed, from pydantic's first error
    (for a value that fits none of a union's members: what each member takes)."""
    errors = err.errors()
    first = errors[0]
    if isinstance(first.get("input"), list):  # a list in a union: the list member's error
        first = next((e for e in errors if any("list" in str(p) for p in e["loc"])), first)
    parts = _data_loc(first["loc"], data) if data is not None else [str(p) for p in first["loc"]]
    loc = ".".join(parts).replace(".[", "[")
    if first["type"] == "extra_forbidden":
        return f"unknown key '{loc}' (check the spelling; see `uavintercept scenario schema`)"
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
