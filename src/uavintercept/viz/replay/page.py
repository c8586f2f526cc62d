"""The replay page as one HTML file: the package's template, style and script, and the data.

The page's files live beside this module (``page.html``, ``replay.css``, ``SCRIPTS``) and are
inlined here, with the data as one JSON block, so the written file needs nothing else: no
network, no other file. The JSON is made safe to sit inside ``<script>`` (``</`` escaped).
"""

from __future__ import annotations

import html
import json
import re
from importlib.resources import files

from uavintercept.records.json_safe import finite

FORMAT = "uavintercept-replay"
FORMAT_VERSION = 1
# inlined in this order
SCRIPTS = ("data.js", "draw.js", "picture.js", "timeline.js", "panels.js", "ui.js")
_SLOT = re.compile(r"/\*@(TITLE|STYLE|SCRIPT|DATA)@\*/")


def asset(name: str) -> str:
    """The text of one of the page's package data files."""
    return (files("uavintercept.viz.replay") / name).read_text(encoding="utf-8")


def render_page(payload: dict, *, title: str) -> str:
    """The whole HTML text of a replay page for ``payload`` (see ``export.replay_payload``)."""
    data = json.dumps(finite(payload), separators=(",", ":"), allow_nan=False)
    parts = {
        "TITLE": html.escape(title),
        "STYLE": asset("replay.css"),
        "SCRIPT": "\n".join(asset(name) for name in SCRIPTS),
        "DATA": data.replace("</", "<\\/"),
    }
    for slot, end in (("STYLE", "</style"), ("SCRIPT", "</script")):
        if end in parts[slot].lower():  # it would close the element early
            raise ValueError(f"the replay page's {slot.lower()} holds '{end}'")
    # one pass, so nothing inserted is itself searched for slots
    return _SLOT.sub(lambda m: parts[m.group(1)], asset("page.html"))
