"""Rendering one episode in play with the snapshot's look (``viz.snapshot``).

The environment keeps the rows of its episode as ``Recorder`` would (state, detections,
tracks at every step) and draws them with ``viz.snapshot.draw_frame`` and ``legend``: the
region, the protected area, the tracks so far, the fans now and the first-detection marks.
``"rgb_array"`` draws off screen (Matplotlib's Agg canvas, no display needed);
``"human"`` shows the same picture in a window, where a display exists.
"""

from __future__ import annotations

import os

import numpy as np

from uavintercept.config.scenario import Scenario
from uavintercept.state import Outcome

MODES = ("rgb_array", "human")
FPS = 10


def has_display() -> bool:
    """A display to open a window on (X11 or Wayland)."""
    return bool(os.environ.get("DISPLAY") or os.environ.get("WAYLAND_DISPLAY"))


def render_modes() -> list[str]:
    """The render modes available here: ``"human"`` only where a display exists."""
    return ["rgb_array", "human"] if has_display() else ["rgb_array"]


def check_mode(render_mode: str | None) -> None:
    """Raises ValueError for a mode that is not available here, saying why."""
    if render_mode is None or render_mode in render_modes():
        return
    if render_mode == "human":
        raise ValueError(
            "render_mode: 'human' needs a display (neither DISPLAY nor WAYLAND_DISPLAY is "
            "set); use 'rgb_array' to get frames as arrays (got 'human')"
        )
    names = ", ".join(MODES)
    raise ValueError(f"render_mode: expected one of {names} or None (got {render_mode!r})")


class Frames:
    """The recorded rows of one episode (row ``row`` of a batch), and its pictures.

    Args:
        scenario: the scenario (region, protected area, sensors).
        mode: ``"rgb_array"`` or ``"human"``.
        size_px: the picture's width and height, pixels.
    """

    def __init__(self, scenario: Scenario, mode: str, size_px: int = 600) -> None:
        self.scenario, self.mode, self.size_px = scenario, mode, size_px
        self.rows: list[dict[str, np.ndarray]] = []
        self.window = None

    def clear(self) -> None:
        """Forget the episode (a new one starts)."""
        self.rows = []

    def after(self, play, *, new_episode: bool) -> None:
        """What an environment's ``reset`` (``new_episode``) or ``step`` does for its
        rendering: record ``play``'s state, and in ``"human"`` mode draw it in the window."""
        if new_episode:
            self.clear()
        self.add(play)
        if self.mode == "human":
            self.show()

    def render(self) -> np.ndarray | None:
        """An environment's ``render()``: the episode so far as an (H, W, 3) uint8 array
        (``"rgb_array"``), or drawn in the window (``"human"``: None)."""
        if self.mode == "human":
            self.show()
            return None
        return self.rgb()

    def add(self, play, row: int = 0) -> None:
        """Record the current state of ``play``'s episode ``row`` with what was sensed."""
        s, b = play.state, row
        self.rows.append(
            {
                "time_s": s.time_s[b],
                "done": s.done[b],
                "def_pos": s.defenders.pos[b].astype(np.float32),
                "def_heading": s.defenders.heading[b].astype(np.float32),
                "def_active": s.defenders.active[b].copy(),
                "att_pos": s.attackers.pos[b].astype(np.float32),
                "att_heading": s.attackers.heading[b].astype(np.float32),
                "att_active": s.attackers.active[b].copy(),
                "seen_by_defenders": play.world.seen.by_defenders[b].copy(),
                "seen_by_attackers": play.world.seen.by_attackers[b].copy(),
                "tracked": play.world.tracks.tracked[b].copy(),
                "known": play.world.know.known[b].copy(),
                "outcome": np.int8(s.outcome[b]),
            }
        )

    def trajectories(self):
        """The rows so far as a one-episode ``Trajectories`` (episode 0)."""
        from uavintercept.records.trajectory import Trajectories

        keys = [k for k in self.rows[0] if k != "outcome"]
        data = {k: np.stack([r[k] for r in self.rows])[:, None] for k in keys}
        return Trajectories(data=data, episodes=np.array([0]))

    def rgb(self, title: str = "") -> np.ndarray:
        """The episode so far, (H, W, 3) uint8."""
        from matplotlib.backends.backend_agg import FigureCanvasAgg
        from matplotlib.figure import Figure

        from uavintercept.viz.snapshot import draw_frame
        from uavintercept.viz.style import legend_items

        dpi = 100
        fig = Figure(figsize=(self.size_px / dpi, self.size_px / dpi), dpi=dpi)
        canvas = FigureCanvasAgg(fig)
        ax = fig.add_subplot()
        if self.rows:
            traj = self.trajectories()
            draw_frame(ax, traj, self.scenario, 0)
            handles, labels = legend_items(ax)
            # (the learner flies no role: its tracks take the first role's colour)
            labels = ["defender track" if s.startswith("defender track:") else s for s in labels]
            ax.legend(handles, labels, loc="upper left", fontsize=7, framealpha=0.85)
            last = self.rows[-1]
            state = Outcome(int(last["outcome"])).label if last["done"] else "in play"
            ax.set_title(f"{title}t = {float(last['time_s']):.0f} s, {state}".strip(), fontsize=9)
        fig.tight_layout()
        canvas.draw()
        return np.asarray(canvas.buffer_rgba())[..., :3].copy()

    def show(self, title: str = "") -> None:
        """Draw the episode so far in the window (``"human"``), opening it if needed."""
        import matplotlib.pyplot as plt

        image = self.rgb(title)
        if self.window is None or not plt.fignum_exists(self.window[0].number):
            if plt.get_backend().lower() == "agg":
                plt.switch_backend("TkAgg")
            fig = plt.figure("uavintercept", figsize=(self.size_px / 100, self.size_px / 100))
            ax = fig.add_axes((0, 0, 1, 1))
            ax.set_axis_off()
            self.window = (fig, ax.imshow(image))
            plt.show(block=False)
        else:
            self.window[1].set_data(image)
        self.window[0].canvas.draw_idle()
        plt.pause(1.0 / FPS)

    def close(self) -> None:
        """Close the window, if one is open."""
        if self.window is not None:
            import matplotlib.pyplot as plt

            plt.close(self.window[0])
            self.window = None
