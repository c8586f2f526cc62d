"""The figures' one visual vocabulary: every colour and mark, and the legend that names them.

Colour means identity: a defender track's colour is the role it flew (the seed's Fig. 8: area
reduction green, distance reduction yellow, pursuit red), an attacker's colour is that attacker
(A1 black, A2 brown, ...), and every mark of an attacker (its track, fan, detection marks,
threat circles, cones, evasion tags) is drawn in its colour; the kind of mark is told by its
shape or line style. No colour is used for two kinds of mark. Each drawing function notes what
it drew (:func:`note`), so :func:`legend_items` names every mark on the axes and nothing else.
"""

from __future__ import annotations

from collections.abc import Callable

from matplotlib.backends.backend_agg import FigureCanvasAgg
from matplotlib.figure import Figure
from matplotlib.lines import Line2D
from matplotlib.patches import Patch

from uavintercept.strategies.base import RoleCode

ROLE_COLORS = {
    RoleCode.SEARCH: "#1f77b4",
    RoleCode.AREA_REDUCTION: "#2ca02c",
    RoleCode.DISTANCE_REDUCTION: "#e6b800",
    RoleCode.PURSUIT: "#d62728",
    RoleCode.PURE_PURSUIT: "#ff7f0e",
    RoleCode.LOITER: "#7f7f7f",
    RoleCode.OVERLAP_AREA_REDUCTION: "#9467bd",
}
ROLE_LABELS = {
    RoleCode.SEARCH: "search",
    RoleCode.AREA_REDUCTION: "area reduction (hunter)",
    RoleCode.DISTANCE_REDUCTION: "distance reduction (guard)",
    RoleCode.PURSUIT: "pursuit (Pierson)",
    RoleCode.PURE_PURSUIT: "pure pursuit",
    RoleCode.LOITER: "loiter",
    RoleCode.OVERLAP_AREA_REDUCTION: "guard, overlap mode",
}
# one colour per attacker, none of them a role's or another mark's; A7 takes A1's again
ATTACKER_COLORS = ("#000000", "#8c564b", "#e377c2", "#808000", "#5e3c99", "#17becf")
ATTACKER_COLOR = ATTACKER_COLORS[0]
DEFENDER_COLOR = "#1f3b73"  # defender positions, labels, fans and heading arrows
REGION_EDGE = "#333333"
PROTECTED_FILL, PROTECTED_EDGE = "#9ecae1", "#3182bd"
DIVISION_COLOR = "#a0a0a0"  # the search division, dotted light grey
SWEEP_COLOR = "#6baed6"  # the planned sweeps, thin dashed
CELL_FILL, CELL_EDGE = "#c7eae5", "#35978f"  # an attacker's Voronoi cell
NEUTRAL = "#555555"  # a legend entry that stands for marks in several attackers' colours


def figure(**kwargs) -> Figure:
    """A figure of its own on Matplotlib's Agg canvas, for a file or its pixels (``kwargs``:
    ``matplotlib.figure.Figure``'s, e.g. ``figsize``, ``dpi``).

    Not a pyplot figure: no backend is selected and pyplot never sees it, so drawing a file
    leaves the process's backend alone (a notebook's inline figures, a window's), needs no
    display, and the figure is freed with its last reference (no ``plt.close``).
    """
    fig = Figure(**kwargs)
    FigureCanvasAgg(fig)
    return fig


def attacker_color(j: int) -> str:
    """Attacker j's colour (0-based)."""
    return ATTACKER_COLORS[j % len(ATTACKER_COLORS)]


def attacker_name(j: int) -> str:
    """Attacker j's label in figures: A1, A2, ... (the tables count from 0)."""
    return f"A{j + 1}"


def defender_name(i: int) -> str:
    """Defender i's label in figures: d1, d2, ..."""
    return f"d{i + 1}"


def _line(**kw) -> Callable[[str], Line2D]:
    return lambda c: Line2D([], [], color=c, **kw)


def _patch(**kw) -> Callable[[str], Patch]:
    return lambda c: Patch(**{"fc": c, "ec": c, **kw})


# every kind of mark: (legend label, handle made from a colour), in the legend's order
MARKS: dict[str, tuple[str, Callable]] = {
    "region": ("region", _line(lw=1.2)),
    "protected": ("protected area", lambda c: Patch(fc=PROTECTED_FILL, ec=c, alpha=0.6)),
    "division": ("search division (pieces)", _line(ls=":", lw=1.3)),
    "sweep": ("planned search sweeps", _line(ls="--", lw=0.8)),
    "defender": ("defender, last position (d1, d2, ...)", _line(ls="", marker="o", ms=4)),
    "defender fan": ("defender fan", _patch(alpha=0.2)),
    "attacker fan": ("attacker fan", _patch(alpha=0.2)),
    "detected": ("first seen by a defender", _line(ls="", marker="*", ms=9, mfc="none")),
    "detects": ("attacker first saw a defender", _line(ls="", marker="D", ms=5, mfc="none")),
    "cell": ("attacker's Voronoi cell", lambda c: Patch(fc=CELL_FILL, ec=c, alpha=0.6)),
    "assignment": ("defender to its assigned attacker", _line(lw=0.7, alpha=0.7)),
    "threat": ("threat circle (radius d)", _line(ls=":", lw=1.0)),
    "cone": ("velocity-obstacle cone edges", _line(lw=0.7)),
    "heading": ("attacker's heading", _line(lw=1.1, marker=">", ms=4)),
    "chosen": ("heading the rule chose", _line(ls="--", lw=1.1, marker=">", ms=4)),
    "threat heading": ("threatening defender's heading", _line(lw=1.0, marker=">", ms=4)),
    "evasion": ("E1, E2, ...: the attacker's first evasions", _line(ls="", marker="$E$", ms=7)),
}


def note(ax, kind: str, color: str, label: str | None = None) -> None:
    """Record that a mark of ``kind`` was drawn on ``ax`` in ``color`` (for its legend);
    ``label`` replaces the kind's label (e.g. which attacker's cell, at what time)."""
    book = ax.__dict__.setdefault("_uav_marks", {})
    colors, labels = book.setdefault(kind, (set(), []))
    colors.add(color)
    if label and label not in labels:
        labels.append(label)


def note_role(ax, role: RoleCode) -> None:
    """Record that a defender flew ``role`` on ``ax``."""
    ax.__dict__.setdefault("_uav_roles", set()).add(RoleCode(role))


def note_attacker(ax, j: int) -> None:
    """Record that attacker j's track is on ``ax``."""
    ax.__dict__.setdefault("_uav_attackers", set()).add(int(j))


def legend_items(ax, skip: tuple[str, ...] = (), tracks: bool = True) -> tuple[list, list[str]]:
    """(handles, labels) naming every mark noted on ``ax``: the roles flown and each attacker
    (unless not ``tracks``: a close-up whose tracks another legend names), then each kind of
    mark in ``MARKS`` order (less the kinds in ``skip``). A kind drawn in several attackers'
    colours gets a grey handle and "(attacker's colour)"."""
    handles, labels = [], []
    book = {k: v for k, v in ax.__dict__.get("_uav_marks", {}).items() if k not in skip}
    head = [k for k in ("region", "protected", "division", "sweep") if k in book]
    tail = [k for k in MARKS if k in book and k not in head]
    for kind in head:
        _add(handles, labels, kind, *book[kind])
    for role in sorted(ax.__dict__.get("_uav_roles", ())) if tracks else ():
        handles.append(Line2D([], [], color=ROLE_COLORS[role], lw=2))
        labels.append(f"defender track: {ROLE_LABELS[role]}")
    for j in sorted(ax.__dict__.get("_uav_attackers", ())) if tracks else ():
        handles.append(Line2D([], [], color=attacker_color(j), ls="--", lw=1.2, marker="^"))
        labels.append(f"attacker {attacker_name(j)}: track, last position")
    for kind in tail:
        _add(handles, labels, kind, *book[kind])
    return handles, labels


def _add(handles: list, labels: list, kind: str, colors: set, custom: list[str]) -> None:
    label, make = MARKS[kind]
    several = len(colors) > 1 and kind not in ("protected", "cell")
    color = NEUTRAL if several else next(iter(colors))
    handles.append(make(color))
    text = "; ".join(custom) if custom else label
    labels.append(f"{text} (attacker's colour)" if several else text)
