"""Text labels that do not overlap: each label takes the first nearby spot that is free.

Labels (d1, A2, E1: 183 s, ...) are placed once the axes' limits and position are final, in
display coordinates: for each label, offsets around its point are tried nearest first, and the
first whose box overlaps no label placed before, covers no other labelled point and stays in
the axes is kept; a label that finds no free spot is drawn at its farthest spot with a thin
leader line. A box is estimated from the text's length and font size (a little larger than
the glyphs of DejaVu Sans, matplotlib's default), so placing costs no text rendering: an
animation places its labels anew in every frame.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

RADII_PT = (5.0, 11.0, 18.0, 26.0, 36.0)  # distances tried from the point, points
DIRECTIONS = 12  # angles tried at each distance
POINT_PT = 2.5  # half-size of the box kept free round each labelled point, points
CHAR_EM = 0.68  # estimated advance of one character, em (DejaVu Sans digits: 0.64)
LINE_EM = 1.3  # estimated height of a line, em
BOX = dict(boxstyle="square,pad=0.1", fc="white", ec="none", alpha=0.75)  # readable on lines


@dataclass(frozen=True)
class Label:
    """A label to place: its text, the data point it belongs to and its colour."""

    text: str
    xy: tuple[float, float]
    color: str
    fontsize: float = 7.0
    weight: str = "normal"


def _offsets():
    for r in RADII_PT:
        for n in range(DIRECTIONS):
            a = math.radians(45.0 + 360.0 * n / DIRECTIONS)  # up-right first
            yield r * math.cos(a), r * math.sin(a)


def _overlaps(a: tuple, b: tuple) -> bool:
    return a[0] < b[2] and b[0] < a[2] and a[1] < b[3] and b[1] < a[3]


def place_labels(ax, labels: list[Label], box: bool = True) -> list[tuple]:
    """Draw ``labels`` on ``ax`` without overlaps; returns their boxes (display pixels).

    Call it once the axes' limits are set; the axes' position is fixed here
    (``apply_aspect``), so no layout engine may move the axes afterwards. ``box``: a
    translucent white box behind each label (off for animation frames, whose small labels
    would hide more of the tracks than they gain).
    """
    ax.apply_aspect()
    px = ax.figure.dpi / 72.0  # pixels per point
    frame = ax.get_window_extent()
    points = [ax.transData.transform(lab.xy) for lab in labels]
    half = POINT_PT * px
    taken = [(x - half, y - half, x + half, y + half) for x, y in points]
    placed = []
    for lab, (x, y) in zip(labels, points, strict=True):
        w = CHAR_EM * lab.fontsize * len(lab.text) * px * (1.1 if lab.weight == "bold" else 1.0)
        h = LINE_EM * lab.fontsize * px
        spot = None
        for dx, dy in _offsets():
            x0 = x + dx * px - (w if dx < 0 else 0.0)
            y0 = y + dy * px - (h if dy < 0 else 0.0)
            cand = (x0, y0, x0 + w, y0 + h)
            inside = frame.x0 <= cand[0] and cand[2] <= frame.x1
            inside = inside and frame.y0 <= cand[1] and cand[3] <= frame.y1
            if inside and not any(_overlaps(cand, t) for t in taken):
                spot = (dx, dy, cand)
                break
        extra = {}
        if spot is None:  # no free spot: the farthest one, tied to its point by a line
            r = RADII_PT[-1]
            spot = (r, r, (x + r * px, y + r * px, x + r * px + w, y + r * px + h))
            extra["arrowprops"] = dict(arrowstyle="-", color=lab.color, lw=0.5)
        dx, dy, cand = spot
        ax.annotate(
            lab.text, lab.xy, xytext=(dx, dy), textcoords="offset points",
            ha="left" if dx >= 0 else "right", va="bottom" if dy >= 0 else "top",
            fontsize=lab.fontsize, color=lab.color, weight=lab.weight,
            bbox=BOX if box else None, annotation_clip=True, **extra,
        )  # fmt: skip
        taken.append(cand)
        placed.append(cand)
    return placed
