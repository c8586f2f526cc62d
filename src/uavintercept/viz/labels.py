"""Text labels that do not overlap: each label takes the first nearby spot that is free.

Labels (d1, A2, E1: 183 s, ...) are placed after the figure's layout is fixed, in display
coordinates: for each label, offsets around its point are tried nearest first, and the first
whose box overlaps no label placed before (nor leaves the axes) is kept; a label that finds no
free spot within ``MAX_RADIUS_PT`` is drawn at its farthest spot with a thin leader line.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

RADII_PT = (5.0, 11.0, 18.0, 26.0, 36.0)  # distances tried from the point, points
DIRECTIONS = 12  # angles tried at each distance
MAX_RADIUS_PT = RADII_PT[-1]
POINT_PT = 2.5  # half-size of the box kept free round each labelled point, points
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


def place_labels(ax, labels: list[Label], taken: list | None = None, box: bool = True) -> list:
    """Draw ``labels`` on ``ax`` without overlaps; returns the boxes taken (display units).

    Call it once the figure's layout and the axes' limits are final (a layout engine that
    moves the axes afterwards would move the points but not the text sizes). ``taken``: boxes
    already used (e.g. by an earlier call on the same axes), which are avoided too. ``box``:
    a translucent white box behind each label (off for animation frames, whose small labels
    would hide more of the tracks than they gain).
    """
    backing = BOX if box else None
    from matplotlib.transforms import Bbox

    fig = ax.figure
    renderer = fig.canvas.get_renderer()
    frame = ax.get_window_extent(renderer)
    taken = list(taken or [])
    half = POINT_PT * fig.dpi / 72.0  # no label covers another label's point
    for lab in labels:
        x, y = ax.transData.transform(lab.xy)
        taken.append(Bbox.from_extents(x - half, y - half, x + half, y + half))
    for lab in labels:
        best = None
        for dx, dy in _offsets():
            ha = "left" if dx >= 0 else "right"
            va = "bottom" if dy >= 0 else "top"
            text = ax.annotate(
                lab.text, lab.xy, xytext=(dx, dy), textcoords="offset points", ha=ha, va=va,
                fontsize=lab.fontsize, color=lab.color, weight=lab.weight, annotation_clip=True,
                bbox=backing,
            )  # fmt: skip
            box = text.get_window_extent(renderer).expanded(1.08, 1.15)
            inside = frame.contains(box.x0, box.y0) and frame.contains(box.x1, box.y1)
            if inside and not any(box.overlaps(t) for t in taken):
                best = (text, box)
                break
            text.remove()
        if best is None:  # no free spot: the farthest one, tied to its point by a line
            text = ax.annotate(
                lab.text, lab.xy, xytext=(MAX_RADIUS_PT, MAX_RADIUS_PT), textcoords="offset points",
                fontsize=lab.fontsize, color=lab.color, weight=lab.weight,
                arrowprops=dict(arrowstyle="-", color=lab.color, lw=0.5), bbox=backing,
            )  # fmt: skip
            best = (text, text.get_window_extent(renderer))
        taken.append(best[1])
    return taken
