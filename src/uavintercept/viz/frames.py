"""The frames of ``uavintercept animate``: the map of one recorded episode at step k, with the
legend, time and outcome beside it, drawn by blitting onto a fixed background.
"""

from __future__ import annotations

from collections.abc import Callable

import numpy as np

from uavintercept.config.scenario import Scenario
from uavintercept.records.trajectory import Trajectories
from uavintercept.viz.labels import Label, place_labels
from uavintercept.viz.overlays import (
    draw_attacker_cell,
    draw_division,
    draw_evasion,
    evasion_moments,
    first_tracked_step,
)
from uavintercept.viz.snapshot import draw_frame, roles_used
from uavintercept.viz.style import (
    CELL_EDGE,
    DEFENDER_COLOR,
    attacker_color,
    legend_items,
    note,
    note_role,
)

FIGSIZE_IN = (10.4, 8.0)  # the map on the left; legend, time and outcome on the right
AXES_RECT = (0.06, 0.06, 0.64, 0.88)  # figure fractions: a square map


def frame_renderer(
    fig, traj: Trajectories, scenario: Scenario, episode: int
) -> Callable[[int, str], np.ndarray]:
    """A function drawing step k (with an optional caption) and returning RGB (H, W, 3).

    What never changes (axes, search division, legend) is drawn once and restored for each
    frame (blitting); only the artists of step k are drawn on it, in matplotlib's order.
    """
    ax = fig.add_axes(AXES_RECT)
    draw_division(ax, scenario)
    base = set(ax.get_children())
    _side_legend(ax, traj, scenario, episode)
    _clear(ax, base | {ax.get_legend()})
    ax.set_title("")  # draw_frame's time stamp; ours goes beside the map
    ax.set_title(f"{scenario.name}, episode {episode}", loc="left", fontsize=10)
    fig.canvas.draw()
    background = fig.canvas.copy_from_bbox(fig.bbox)
    base = set(ax.get_children())
    e = traj.column(episode)
    tracked, threats = traj.data.get("tracked"), traj.data.get("attackers.threats")
    side = dict(transform=ax.transAxes, clip_on=False, ha="left", va="bottom")

    def render(k: int, caption: str) -> np.ndarray:
        _clear(ax, base)
        names: list[Label] = []
        draw_frame(ax, traj, scenario, episode, step=k, labels=names)
        for j in range(traj["att_pos"].shape[2]):  # every attacker in play: its cell, evasion
            if not traj["att_active"][k, e, j]:
                continue
            if tracked is not None and tracked[k, e, j]:
                draw_attacker_cell(ax, traj, scenario, e, k, attacker=j, when=False)
            if threats is not None and threats[k, e, j].any():
                draw_evasion(ax, traj, scenario, e, k, attacker=j)
        place_labels(ax, names, box=False)
        ax.text(1.03, 0.1, f"t = {traj['time_s'][k, e]:.1f} s", fontsize=15, **side)
        if caption:
            box = dict(fc="white", ec="#333333", boxstyle="round,pad=0.4")
            ax.text(1.03, 0.0, caption, fontsize=12, weight="bold", bbox=box, **side)
        fig.canvas.restore_region(background)
        children = ax.get_children()
        order = {id(a): n for n, a in enumerate(children)}
        new = [a for a in children if a not in base]
        for artist in sorted(new, key=lambda a: (a.get_zorder(), order[id(a)])):
            ax.draw_artist(artist)
        rgb = np.asarray(fig.canvas.buffer_rgba())[..., :3]
        h, w = rgb.shape[0] // 2 * 2, rgb.shape[1] // 2 * 2  # H.264 in yuv420p needs even sizes
        return rgb[:h, :w].copy()

    return render


def _clear(ax, keep: set) -> None:
    """Remove every line, patch, collection and text of ``ax`` that is not in ``keep``."""
    for artist in [*ax.lines, *ax.patches, *ax.collections, *ax.texts]:
        if artist not in keep:
            artist.remove()


def _side_legend(ax, traj: Trajectories, scenario: Scenario, episode: int) -> None:
    """The legend of the whole episode beside the map: every mark that some frame draws.

    It draws the whole episode (for the axis limits and the entries); the caller clears it.
    """
    draw_frame(ax, traj, scenario, episode, labels=[])
    for r in roles_used(traj, episode):
        note_role(ax, r)
    for j in range(traj["att_pos"].shape[2]):
        if first_tracked_step(traj, episode, attacker=j) is not None:
            note(ax, "cell", CELL_EDGE, "an attacker's Voronoi cell, while tracked")
        if evasion_moments(traj, episode, count=1, attacker=j):
            for kind in ("threat", "cone", "heading", "chosen"):
                note(ax, kind, attacker_color(j))
            note(ax, "threat heading", DEFENDER_COLOR)
    handles, labels = legend_items(ax)
    ax.legend(handles, labels, loc="upper left", bbox_to_anchor=(1.02, 1.0), fontsize=7)
