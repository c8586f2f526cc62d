"""Griffe extension of the documentation site (mkdocs.yml, mkdocstrings ``extensions:``).

The package's docstrings document parameters (and attributes) that share a description in
one entry, ``attacker, defenders: strategies overriding the scenario's ...``,
``time_s, done: (B,) ...`` (the names may run on over a line). Griffe's Google parser takes
such an entry for one parameter named ``attacker, defenders`` that the signature lacks (a
warning, which fails a strict build), for an attribute ``time_s,`` of type ``done``, or, over
two lines, cannot read it. This extension gives each name its own entry, with the shared
description, before the docstring is parsed, so the API pages show every parameter and
attribute with its type (and default) from the code. It changes only what the site shows,
not the sources.

It also shows the Sphinx roles some docstrings hold (``:class:`~uavintercept.envs.InterceptEnv```)
as the code names they stand for (``InterceptEnv``), which Markdown would print with their
colons.
"""

from __future__ import annotations

import re

import griffe

SECTION = re.compile(
    r"^(\s*)(Args|Arguments|Params|Parameters|Keyword Args|Keyword Arguments|Other Parameters"
    r"|Attributes):\s*$"
)
NAMES = re.compile(r"^[A-Za-z_]\w*(\s*,\s*[A-Za-z_]\w*)+$")
ROLE = re.compile(r":(?:py:)?(?:func|class|meth|mod|attr|data|exc|obj|const):`(~?)([^`]+)`")


def plain_roles(text: str) -> str:
    """The docstring ``text`` with each Sphinx role shown as its name in code."""

    def name(found: re.Match) -> str:
        target = found.group(2)
        return f"``{target.rsplit('.', 1)[-1] if found.group(1) else target}``"

    return ROLE.sub(name, text)


def split_shared_entries(text: str) -> str:
    """The docstring ``text`` with each ``a, b: description`` parameter entry split in two."""
    lines = text.split("\n")
    out: list[str] = []
    header: int | None = None  # the indent of the current parameters section's header
    item: int | None = None  # the indent of its entries
    i = 0
    while i < len(lines):
        line = lines[i]
        found = SECTION.match(line)
        if found:
            header, item = len(found.group(1)), None
            out.append(line)
            i += 1
            continue
        indent = len(line) - len(line.lstrip())
        if header is not None and line.strip() and indent <= header:
            header = None  # the section ended
        if header is None or not line.strip():
            out.append(line)
            i += 1
            continue
        item = indent if item is None else item
        if indent != item:
            out.append(line)
            i += 1
            continue
        j, head = i, line.strip()
        while ":" not in head and head.endswith(",") and j + 1 < len(lines):
            j += 1
            head += " " + lines[j].strip()
        names, colon, description = head.partition(":")
        if not colon or not NAMES.match(names.strip().rstrip(",").strip()):
            out.append(line)
            i += 1
            continue
        k = j + 1
        while k < len(lines) and lines[k].strip() and len(lines[k]) - len(lines[k].lstrip()) > item:
            k += 1
        for name in names.strip().rstrip(",").split(","):
            out.append(f"{' ' * item}{name.strip()}:{description}")
            out.extend(lines[j + 1 : k])
        i = k
    return "\n".join(out)


class SiteDocstrings(griffe.Extension):
    """Splits shared entries and shows Sphinx roles as names, before a docstring is parsed."""

    def on_instance(self, *, obj: griffe.Object, **kwargs) -> None:
        if obj.docstring is not None:
            obj.docstring.value = plain_roles(split_shared_entries(obj.docstring.value))
