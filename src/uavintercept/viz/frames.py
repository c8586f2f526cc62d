"""The frames of ``uavintercept animate``: the map of one recorded episode at step k, with the
legend, time and outcome beside it, drawn by blitting onto a fixed background.
"""

from __future__ import annotations

from collections.abc import Callable

import numpy as np
from matplotlib.lines import Line2D
from matplotlib.patches import Patch

from uavintercept.config.scenario import Scenario
from uavintercept.records.trajectory import Trajectories
from uavintercept.viz.overlays import (
    draw_attacker_cell,
    draw_division,
    draw_evasion,
    evasion_moments,
    first_tracked_step,
)
from uavintercept.viz.snapshot import draw_frame, legend, roles_used

FIGSIZE_IN = (10.4, 8.0)  # the map on the left; legend, time and outcome on the right
AXES_RECT = (0.07, 0.06, 0.66, 0.88)  # figure fractions: a square map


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
        draw_frame(ax, traj, scenario, episode, step=k)
        alive = bool(traj["att_active"][k, e, 0])
        if alive and tracked is not None and tracked[k, e, 0]:
            draw_attacker_cell(ax, traj, scenario, e, k)
        if alive and threats is not None and threats[k, e, 0].any():
            draw_evasion(ax, traj, scenario, e, k)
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
    """The snapshot's legend of the whole episode beside the map, plus evasion and fans.

    It draws the whole episode (for the axis limits and the entries); the caller clears it.
    """
    e = traj.column(episode)
    draw_frame(ax, traj, scenario, episode)
    k = first_tracked_step(traj, episode)
    if k is not None:
        draw_attacker_cell(ax, traj, scenario, e, k)
    legend(ax, roles_used(traj, episode))
    snap = ax.get_legend()
    handles = list(snap.legend_handles)
    labels = [t.get_text() for t in snap.get_texts()]
    labels = [s.split(", t =")[0] + " (while tracked)" if "Voronoi" in s else s for s in labels]
    if evasion_moments(traj, episode):
        handles += [Line2D([], [], color="#d62728", ls=":"), Line2D([], [], color="#d62728")]
        labels += ["threat circle (attacker evading)", "velocity-obstacle cone"]
    handles += [Patch(fc="#1f77b4", alpha=0.3), Patch(fc="#d62728", alpha=0.3)]
    labels += ["defender fan", "attacker fan"]
    ax.legend(handles, labels, loc="upper left", bbox_to_anchor=(1.02, 1.0), fontsize=8)
