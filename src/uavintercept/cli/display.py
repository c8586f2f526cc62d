"""What the command line prints: progress bars and summary tables (rich)."""

from __future__ import annotations

import time

from rich.console import Console
from rich.progress import BarColumn, Progress, TextColumn, TimeRemainingColumn
from rich.table import Table

err_console = Console(stderr=True)
console = Console()


class LazyProgress:
    """A progress bar that appears only once a run has lasted more than ``delay_s``; with a
    ``notice``, a spinner says it at once, until the run reports its first progress (the
    notice of a first compilation, say). Where standard error is not a terminal, the notice
    is one line and there is no bar."""

    def __init__(self, label: str, delay_s: float = 1.0, notice: str | None = None):
        self.label, self.delay_s = label, delay_s
        self.start = time.perf_counter()
        self.bar: Progress | None = None
        self.task = None
        self.status = None
        if notice is not None and err_console.is_terminal:
            self.status = err_console.status(notice, spinner="dots")
            self.status.start()
        elif notice is not None:  # a log or a pipe: the notice as one line, at once
            err_console.print(notice, highlight=False, soft_wrap=True)

    def _stop_notice(self) -> None:
        if self.status is not None:
            self.status.stop()
            self.status = None

    def __call__(self, done: int, total: int) -> None:
        self._stop_notice()
        if not err_console.is_terminal:  # a log or a pipe: a bar would leave blank lines
            return
        if self.bar is None:
            if time.perf_counter() - self.start < self.delay_s:
                return
            self.bar = Progress(
                TextColumn("{task.description}"),
                BarColumn(),
                TextColumn("{task.percentage:>3.0f}%"),
                TimeRemainingColumn(),
                console=err_console,
                transient=True,
            )
            self.bar.start()
            self.task = self.bar.add_task(self.label, total=total)
        self.bar.update(self.task, completed=done, total=total)

    def close(self) -> None:
        self._stop_notice()
        if self.bar is not None:
            self.bar.stop()


def summary_table(summary: dict) -> Table:
    """A readable summary of a run."""
    t = Table(
        title=f"{summary['scenario_name']}: {summary['episodes']} episode(s), "
        f"seed {summary['seed']}",
        show_header=True,
        header_style="bold",
    )
    t.add_column("quantity")
    t.add_column("value", justify="right")
    for name, count in summary["outcomes"].items():
        t.add_row(name, f"{count} ({100 * count / summary['episodes']:.1f}%)")
    for key, label in (
        ("interception_time_s", "interception time (s)"),
        ("first_detection_by_defenders_s", "first detection by defenders (s)"),
        ("engagement_time_s", "engagement time (s)"),
        ("in_fan_time_s", "time in a defender fan (s)"),
        ("end_time_s", "episode end time (s)"),
    ):
        st = summary[key]
        if st.get("count"):
            value = (
                f"{st['median']:.2f}"
                if st["count"] == 1
                else f"median {st['median']:.2f} (min {st['min']:.2f}, max {st['max']:.2f})"
            )
            t.add_row(label, value)
    if summary.get("scenario", {}).get("attackers", {}).get("count", 1) > 1:  # a swarm (SPEC 11.5)
        for key in ("attackers_breached", "attackers_captured"):
            st = summary[key]
            lo, hi = st["ci95"]
            t.add_row(
                f"{key.replace('_', ' ')} per episode",
                f"mean {st['mean']:.2f} [{lo:.2f}, {hi:.2f}] (95%)",
            )
    t.add_row("wall time (s)", f"{summary['wall_s']:.2f}")
    if summary.get("compile_s", 0.0) >= 0.05:
        t.add_row("compiling kernels, once (s)", f"{summary['compile_s']:.2f}")
    return t


def paired_table(st: dict) -> Table:
    """The paired statistics of SPEC 6(c)-4 as a table."""
    a, b = st["arms"]
    t = Table(title=f"{st['n_pairs']} pairs, {a} vs {b}", header_style="bold")
    t.add_column("quantity")
    t.add_column("value", justify="right")
    for arm in (a, b):
        t.add_row(
            f"capture / breach rate, {arm}",
            f"{st['capture_rate'][arm]:.1%} / {st['breach_rate'][arm]:.1%}",
        )
    t.add_row("pairs captured in both", str(st["n_both_captured"]))
    if st["n_both_captured"]:
        lo, hi = st["p_positive_wilson95"]
        t.add_row("P(dT > 0)", f"{st['p_positive']:.1%} [{lo:.1%}, {hi:.1%}]")
        t.add_row(
            "dT max / median / mean (s)", f"{st['max']:.2f} / {st['median']:.2f} / {st['mean']:.2f}"
        )
        t.add_row(
            "dT percentiles 5/50/92.4/95 (s)",
            " / ".join(f"{v:.2f}" for v in st["percentiles"].values()),
        )
        t.add_row("P(dT <= 5.84 s)", f"{st['p_le_5_84']:.1%}")
    return t
