"""Figures of the reproduction report: the Fig. 8 panels and the Delta T distribution."""

from __future__ import annotations

from pathlib import Path
from textwrap import fill

import numpy as np

from uavintercept.config.scenario import Scenario
from uavintercept.experiments.calibration_verdict import tradeoff_points
from uavintercept.records.signed import signature
from uavintercept.records.trajectory import Trajectories
from uavintercept.viz.labels import place_labels
from uavintercept.viz.overlays import (
    draw_attacker_cell,
    draw_division,
    draw_evasion,
    evasion_moments,
    first_tracked_step,
)
from uavintercept.viz.snapshot import draw_frame, roles_used
from uavintercept.viz.style import figure, legend_items, note_role

PANEL_TITLES = (
    "(a) start",
    "(b) first detection and first evasion",
    "(c) second evasion",
    "(d) end",
)

# the words that mark the file as written by `uavintercept reproduce` (records.output)
PNG_METADATA = {"Software": signature("reproduce")}


def fig8_moments(traj: Trajectories, episode: int = 0) -> list[tuple[str, int]]:
    """The study's four moments: start; first detection (or first evasion); second evasion;
    the end. A moment that did not happen is left out."""
    last = traj.steps(episode) - 1
    moments = [(PANEL_TITLES[0], 0)]
    det = first_tracked_step(traj, episode)
    evasions = evasion_moments(traj, episode, count=3, gap_s=20.0)
    first = min(
        [k for k in (det, evasions[0] if evasions else None) if k is not None], default=None
    )
    if first is not None:
        moments.append((PANEL_TITLES[1], first))
    later = [k for k in evasions if first is None or k > first]
    if later:
        moments.append((PANEL_TITLES[2], later[0]))
    moments.append((PANEL_TITLES[3], last))
    return moments


def fig8_panels(traj: Trajectories, scenario: Scenario, path: Path, episode: int = 0) -> Path:
    """The four-panel snapshot figure (fans, trajectories coloured by strategy, division lines,
    protected area; each attacker's cell while tracked and its threat cones while it evades),
    with one legend beside the panels naming every mark drawn in any of them."""
    moments = fig8_moments(traj, episode)
    fig = figure(figsize=(15, 12), dpi=100)
    axes = fig.subplots(2, 2)
    fig.subplots_adjust(left=0.05, right=0.74, bottom=0.05, top=0.96, wspace=0.2, hspace=0.18)
    e = traj.column(episode)
    evading = traj.data.get("attackers.threats")
    names: dict = {}
    for ax, (title, k) in zip(axes.ravel(), moments, strict=False):
        names[ax] = []
        draw_division(ax, scenario)
        draw_frame(ax, traj, scenario, episode, step=k, labels=names[ax])
        for j in range(traj["att_pos"].shape[2]):
            if not (traj["att_active"][k, e, j] or k == 0):
                continue
            if traj["tracked"][k, e, j]:
                draw_attacker_cell(ax, traj, scenario, e, k, attacker=j, when=False)
            if evading is not None and evading[k, e, j].any():
                draw_evasion(ax, traj, scenario, e, k, attacker=j)
        ax.set_title(f"{title}: t = {traj['time_s'][k, e]:.1f} s", fontsize=10)
    for ax in axes.ravel()[len(moments) :]:
        ax.axis("off")
    key = axes.ravel()[0]
    for ax in axes.ravel()[1 : len(moments)]:  # one legend: every panel's marks
        for kind, (colors, labels) in ax.__dict__.get("_uav_marks", {}).items():
            book = key.__dict__.setdefault("_uav_marks", {}).setdefault(kind, (set(), []))
            book[0].update(colors)
            book[1].extend(s for s in labels if s not in book[1])
    for r in roles_used(traj, episode):
        note_role(key, r)
    handles, labels = legend_items(key)
    fig.legend(handles, labels, loc="upper left", bbox_to_anchor=(0.75, 0.96), fontsize=8,
               frameon=False)  # fmt: skip
    for ax, todo in names.items():
        place_labels(ax, todo)
    fig.savefig(path, metadata=PNG_METADATA)
    return path


def delta_t_plot(delta_s: np.ndarray, path: Path, study_max_s: float, study_p: float) -> Path:
    """Empirical CDF and histogram of Delta T = T(evasion) - T(no evasion), s."""
    fig = figure(figsize=(11, 4.2), dpi=100)
    cdf, hist = fig.subplots(1, 2)
    d = np.sort(np.asarray(delta_s, float))
    if len(d):
        cdf.step(d, np.arange(1, len(d) + 1) / len(d), where="post", color="#1f77b4", label="ours")
        hist.hist(d, bins=min(40, max(5, len(d) // 5)), color="#1f77b4", alpha=0.8)
    for ax in (cdf, hist):
        ax.axvline(0.0, color="#555555", lw=0.8)
        ax.axvline(
            study_max_s, color="#d62728", ls="--", lw=1.0, label=f"study: max {study_max_s} s"
        )
        ax.set_xlabel("ΔT = T(evasion) − T(no evasion) (s)")
    cdf.axhline(
        1 - study_p, color="#ff7f0e", ls=":", lw=1.0, label=f"study: P(ΔT > 0) = {study_p:.1%}"
    )
    cdf.set_ylabel("fraction of pairs captured in both")
    hist.set_ylabel("pairs")
    cdf.legend(fontsize=8)
    cdf.set_title("empirical CDF", fontsize=10)
    hist.set_title("histogram", fontsize=10)
    fig.tight_layout()
    fig.savefig(path, metadata=PNG_METADATA)
    return path


def tradeoff_plot(data: dict, path: Path) -> Path | None:
    """P(Delta T > 0) against max Delta T for the calibration's trials that meet the other
    targets, with the study's precision as a box (``tradeoff_points``); None without them."""
    t = tradeoff_points(data)
    if t is None:
        return None
    fig = figure(figsize=(11.0, 5.2), dpi=100)
    ax = fig.subplots()
    plo, phi = t["p"].get("range") or (None, None)
    mlo, mhi = t["max"].get("range") or (None, None)
    if plo is not None and mlo is not None:
        ax.fill_between([mlo, mhi], plo, phi, color="#2ca02c", alpha=0.15, lw=0,
                        label="the study's precision")  # fmt: skip
    if t["others"]:
        _, x, y = zip(*t["others"], strict=True)
        ax.scatter(x, y, s=14, color="#1f77b4", alpha=0.6,
                   label=fill(f"trials meeting {', '.join(t['rest'])} ({len(x)})", 36))  # fmt: skip
    if t["all"]:
        _, x, y = zip(*t["all"], strict=True)
        ax.scatter(x, y, s=30, facecolors="none", edgecolors="#2ca02c",
                   label=f"... and the two plotted ({len(x)})")  # fmt: skip
    if t["preset"]:
        x, y = zip(*t["preset"], strict=True)
        name = f"seed-calibrated (trial {t['preset_trial']}), each final seed"
        ax.scatter(x, y, marker="x", s=70, color="#d62728", label=name, zorder=6)
    study = f"the study: {t['max']['study']:.2f} s, {100 * t['p']['study']:.1f}%"
    ax.scatter([t["max"]["study"]], [t["p"]["study"]], marker="*", s=110, color="#000000",
               label=study, zorder=5)  # fmt: skip
    ax.set_xlabel(f"max ΔT (s), {t['pairs']} pairs")
    ax.set_ylabel("P(ΔT > 0)")
    right = 2 * (mhi if mhi is not None else t["max"]["study"])
    beyond = sum(x > right for _, x, _ in t["others"])
    ax.set_xlim(0, right)
    if beyond:
        ax.annotate(f"{beyond} trial(s) beyond {right:.1f} s →", xy=(0.99, 0.02),
                    xycoords="axes fraction", ha="right", fontsize=8)  # fmt: skip
    ax.yaxis.set_major_formatter(lambda v, _: f"{100 * v:.0f}%")
    ax.set_title(
        f"Calibration trials on {t['pairs']} pairs that meet the other targets", fontsize=10
    )
    ax.legend(fontsize=8, loc="upper left", bbox_to_anchor=(1.02, 1.0), frameon=False)
    fig.subplots_adjust(left=0.07, right=0.68, bottom=0.11, top=0.93)
    fig.savefig(path, metadata=PNG_METADATA)
    return path
