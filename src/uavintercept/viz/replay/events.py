"""The replay's timeline: the events of one recorded episode, found in its trajectory.

An event is a dict ``{"step", "time_s", "kind", "text"}`` (plus ``"attacker"`` where one
attacker is concerned). Kinds, in the order they are listed within a step:

- ``launch``: attacker j enters play at its launch time (``attackers.launch_s`` > 0, SPEC
  11.1);
- ``detect_by_defenders``: the first step a defender's fan holds attacker j (SPEC 5(b));
- ``detect_by_attacker``: the first step attacker j's fan holds a defender;
- ``roles``: one or more defenders change role (``defenders.role``, SPEC 2.6);
- ``evasion``: attacker j starts evading (some defender is a threat, SPEC 1.2), until the
  threats have been gone for ``EVASION_GAP_S``; the text names the threats and the rules used;
- ``track_lost`` / ``track_regained``: the defenders' track of attacker j ends or resumes
  while it is in the game (``tracking.defenders = "track_loss"``);
- ``capture`` / ``breach`` / ``leaves``: attacker j leaves the game (from ``attackers.parquet``
  when given; ``leaves`` where the outcome is not known);
- ``timeout``: the episode reached ``t_max_s``.
"""

from __future__ import annotations

import numpy as np

from uavintercept.records.trajectory import Trajectories
from uavintercept.strategies.base import RoleCode
from uavintercept.viz.overlays import CASE_NAMES
from uavintercept.viz.snapshot import ROLE_LABELS

EVASION_GAP_S = 10.0  # threat-free gaps shorter than this join two evasions into one
KIND_ORDER = (
    "launch",
    "detect_by_defenders",
    "detect_by_attacker",
    "roles",
    "evasion",
    "track_lost",
    "track_regained",
    "capture",
    "breach",
    "leaves",
    "timeout",
)


def names(prefix: str, mask: np.ndarray) -> str:
    """``"d1, d3"`` for the set entries of ``mask`` (1-based labels)."""
    return ", ".join(f"{prefix}{i + 1}" for i in np.flatnonzero(mask))


def role_name(code: int) -> str:
    """The snapshot's label of a role code."""
    try:
        return ROLE_LABELS[RoleCode(int(code))]
    except ValueError:
        return f"role {int(code)}"


def episode_events(
    traj: Trajectories, episode: int, *, outcomes: list[dict] | None, timeout: bool
) -> list[dict]:
    """The events of recorded episode ``episode``, ordered by step and ``KIND_ORDER``.

    Args:
        traj: the recording (any number of columns; only ``episode``'s rows to its end used).
        episode: the episode number.
        outcomes: per attacker ``{"outcome", "time_s", "capturer"}`` (``capturer`` a
            defender index or -1), or None when the run's tables are not at hand.
        timeout: the episode ended at its time limit.
    """
    e, n = traj.column(episode), traj.steps(episode)
    get = {k: v[:n, e] for k, v in traj.data.items()}
    time = get["time_s"]
    events: list[dict] = []

    def add(step: int, kind: str, text: str, attacker: int | None = None) -> None:
        event = {"step": int(step), "time_s": float(time[step]), "kind": kind, "text": text}
        if attacker is not None:
            event["attacker"] = int(attacker)
        events.append(event)

    M = get["att_active"].shape[1]
    for j in range(M):
        a = f"a{j + 1}"
        active = get["att_active"][:, j]
        entered = np.flatnonzero(~active[:-1] & active[1:]) + 1
        if len(entered) and not active[0]:  # (in play from the start: no launch event)
            add(entered[0], "launch", f"{a} launched at {time[entered[0]]:.1f} s", j)
        for key, kind, verb in (
            ("seen_by_defenders", "detect_by_defenders", "first detected by"),
            ("seen_by_attackers", "detect_by_attacker", "first detects"),
        ):
            if key in get:
                seen = get[key][:, :, j] if kind == "detect_by_defenders" else get[key][:, j]
                hits = np.flatnonzero(seen.any(axis=1))
                if len(hits):
                    who = names("d", seen[hits[0]])
                    add(hits[0], kind, f"{a} {verb} {who}", j)
        _evasions(get, j, add)
        _tracks(get, j, add)
        _departure(get, j, None if outcomes is None else outcomes[j], add)
    _roles(get, add)
    if timeout:
        add(n - 1, "timeout", f"time limit reached at {time[n - 1]:.1f} s")
    order = {kind: r for r, kind in enumerate(KIND_ORDER)}
    return sorted(events, key=lambda ev: (ev["step"], order[ev["kind"]], ev.get("attacker", -1)))


def _evasions(get: dict, j: int, add) -> None:
    """One event per evasion of attacker j: runs of steps with a threat, short gaps joined."""
    if "attackers.threats" not in get:
        return
    threats = get["attackers.threats"][:, j] & get["att_active"][:, j, None]  # (T, N)
    steps = np.flatnonzero(threats.any(axis=1))
    if not len(steps):
        return
    time = get["time_s"]
    gap = time[steps[1:]] - time[steps[:-1]]
    starts = np.concatenate([[0], np.flatnonzero(gap > EVASION_GAP_S) + 1])
    ends = np.concatenate([starts[1:], [len(steps)]]) - 1
    case = get.get("attackers.case")
    for s0, s1 in zip(starts, ends, strict=True):
        k0, k1 = steps[s0], steps[s1]
        span = threats[k0 : k1 + 1]
        rules = ""
        if case is not None:
            codes = sorted({int(c) for c in case[k0 : k1 + 1, j][span.any(axis=1)]})
            rules = " (" + ", ".join(CASE_NAMES.get(c, f"case {c}") for c in codes) + ")"
        until = f" until {time[k1]:.1f} s" if k1 > k0 else ""
        add(k0, "evasion", f"a{j + 1} evades {names('d', span.any(axis=0))}{rules}{until}", j)


def _tracks(get: dict, j: int, add) -> None:
    """Track lost / regained events of attacker j after its first detection."""
    if "tracked" not in get:
        return
    tracked, active = get["tracked"][:, j], get["att_active"][:, j]
    change = np.flatnonzero(tracked[1:] != tracked[:-1]) + 1
    first = np.flatnonzero(tracked)
    for k in change:
        if active[k] and len(first) and k > first[0]:
            if tracked[k]:
                add(k, "track_regained", f"a{j + 1} tracked again", j)
            else:
                add(k, "track_lost", f"a{j + 1} track lost", j)


def _departure(get: dict, j: int, outcome: dict | None, add) -> None:
    """Capture, breach or departure of attacker j, at the step it leaves the game."""
    time, active = get["time_s"], get["att_active"][:, j]
    left = np.flatnonzero(active[:-1] & ~active[1:]) + 1
    kind = None if outcome is None else outcome["outcome"]
    if kind in ("captured", "breached"):
        step = int(left[0]) if len(left) else int(np.searchsorted(time, outcome["time_s"] - 1e-9))
        step = min(step, len(time) - 1)
        at = f" at {outcome['time_s']:.1f} s"
        if kind == "captured":
            by = f" by d{outcome['capturer'] + 1}" if outcome["capturer"] >= 0 else ""
            add(step, "capture", f"a{j + 1} captured{by}{at}", j)
        else:
            add(step, "breach", f"a{j + 1} breaches the protected area{at}", j)
    elif len(left):
        add(left[0], "leaves", f"a{j + 1} leaves the game at {time[left[0]]:.1f} s", j)


def _roles(get: dict, add) -> None:
    """One event per step at which some defender's role changes."""
    roles = get.get("defenders.role")
    if roles is None:
        return
    for k in np.flatnonzero((roles[1:] != roles[:-1]).any(axis=1)) + 1:
        changed = np.flatnonzero(roles[k] != roles[k - 1])
        parts = [
            f"d{i + 1} {role_name(roles[k - 1, i])} \u2192 {role_name(roles[k, i])}"
            for i in changed
        ]
        add(k, "roles", "; ".join(parts))
