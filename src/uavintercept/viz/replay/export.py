"""``write_replay``: recorded episodes of a results directory as one self-contained HTML page.

Downstream like the snapshot and the animation: it reads a directory written by
``uavintercept run`` (its streamed ``trajectories/``, ``scenario.toml``, and for the outcomes
``episodes.parquet`` and ``attackers.parquet``), never runs the simulation, and computes what the
page draws with the figures' own functions (``viz.overlays``, ``SearchPlan``).
"""

from __future__ import annotations

import warnings
from collections.abc import Sequence
from pathlib import Path

import numpy as np

from uavintercept.config.limits import MAX_REPLAY_AGENT_STEPS, MAX_REPLAY_EPISODES
from uavintercept.config.scenario import Scenario
from uavintercept.records.output import OutputError
from uavintercept.records.run_reader import RecordedRun, open_run
from uavintercept.records.signed import check_replaceable, replacing, signature
from uavintercept.strategies.base import RoleCode
from uavintercept.version import __version__
from uavintercept.viz.overlays import CASE_NAMES
from uavintercept.viz.replay.episode import episode_arrays
from uavintercept.viz.replay.events import episode_events
from uavintercept.viz.replay.page import FORMAT, FORMAT_VERSION, render_page
from uavintercept.viz.style import ATTACKER_COLORS, DEFENDER_COLOR, ROLE_COLORS, ROLE_LABELS

DEFAULT_EPISODES = 10  # without --episode, the page holds at most this many recorded episodes
SUFFIXES = (".html", ".htm")


def write_replay(
    results_dir: Path | str,
    out: Path | str,
    *,
    episodes: Sequence[int] | None = None,
    command: str = "replay",
    force: bool = False,
) -> Path:
    """Write the replay page of recorded episodes of ``results_dir`` to ``out``.

    Args:
        results_dir: a directory written by ``uavintercept run``.
        out: the page, ending in .html; written to a hidden file beside it and renamed, so an
            interrupted export leaves nothing that looks done.
        episodes: episode numbers to put in the page (each must have been recorded). Default:
            the recorded episodes, at most ``DEFAULT_EPISODES`` of them (a warning says so when
            more were recorded).
        command: the command writing the page, whose words ``written by uavintercept
            <command>`` it carries (a comment after the doctype; ``records.output``).
        force: overwrite ``out`` even if it is not a page that ``command`` wrote.

    Returns:
        ``out``.

    Raises:
        OutputError: not a results directory, nothing recorded, an episode not recorded, an
            unusable ``out``, or ``out`` a file that ``command`` did not write; one line
            naming what is wrong.
    """
    out = Path(out)
    if out.suffix.lower() not in SUFFIXES:
        raise OutputError(f"--out {out}: the page must end in .html (got '{out.suffix}')")
    if out.is_dir():
        raise OutputError(f"--out {out}: is a directory; give a file name ending in .html")
    check_replaceable(out, command, force)
    payload = replay_payload(results_dir, episodes=episodes)
    title = f"{payload['scenario']['name']}: replay"
    text = render_page(payload, title=title)
    doctype = "<!DOCTYPE html>\n"
    if text.startswith(doctype):  # (a comment before the doctype would change the rendering)
        text = f"{doctype}<!-- {signature(command)} -->\n{text[len(doctype) :]}"
    with replacing(out, command, force) as tmp:
        tmp.write_text(text, encoding="utf-8")
    return out


def replay_payload(results_dir: Path | str, *, episodes: Sequence[int] | None = None) -> dict:
    """The page's data: the scenario's geometry, the legend's colours and every episode.

    Raises:
        OutputError: as ``write_replay``.
    """
    run = open_run(results_dir)
    scenario = run.scenario
    chosen = _choose(run, episodes)
    _check_size(run, chosen)
    attackers = run.table("attackers")
    parts, searched = [], False
    for k in chosen:
        traj = run.episode(k)
        row = run.episode_row(k)
        outcomes = _outcomes(attackers, k, traj["att_active"].shape[2])
        part = {
            "episode": k,
            "seed": row.get("seed"),
            "outcome": row.get("outcome"),
            "end_time_s": row.get("end_time_s", float(traj["time_s"][-1, 0])),
            "capturing_defender": row.get("capturing_defender", -1),
            "steps": traj.steps(k),
            "arrays": episode_arrays(traj, scenario, k),
            "events": episode_events(
                traj, k, outcomes=outcomes, timeout=row.get("outcome") == "timeout"
            ),
            "attackers": outcomes,
        }
        parts.append(part)
        roles = traj.data.get("defenders.role")
        searched |= roles is not None and bool((roles == RoleCode.SEARCH).any())
    return {
        "format": FORMAT,
        "version": FORMAT_VERSION,
        "package_version": __version__,
        "source": str(results_dir),
        "scenario": _scenario(scenario),
        "style": _style(),
        "search": _search(scenario) if searched else None,
        "episodes": parts,
    }


def _choose(run: RecordedRun, episodes: Sequence[int] | None) -> list[int]:
    """The episodes to export, in the order given (duplicates once), or the default."""
    recorded = [int(k) for k in run.store.episodes]
    if episodes is None:
        if len(recorded) > DEFAULT_EPISODES:
            warnings.warn(
                f"{run.directory}: {len(recorded)} episodes recorded; the page holds the "
                f"first {DEFAULT_EPISODES} (choose others with --episode K)",
                stacklevel=3,
            )
        return recorded[:DEFAULT_EPISODES]
    chosen = list(dict.fromkeys(int(k) for k in episodes))
    if len(chosen) > MAX_REPLAY_EPISODES:
        raise OutputError(
            f"--episode: at most {MAX_REPLAY_EPISODES} episodes a page (got {len(chosen)}); "
            "write several pages"
        )
    run.check_recorded(chosen)
    return chosen


def _check_size(run: RecordedRun, chosen: list[int]) -> None:
    """Refuse a page whose episodes hold more than ``MAX_REPLAY_AGENT_STEPS`` agent-steps
    (the page would be too large for a browser), before any episode is read."""
    sc = run.scenario
    agents = sc.defenders.count + sc.attackers.count
    steps = sum(int(run.store.steps(k)) for k in chosen)
    if steps * agents > MAX_REPLAY_AGENT_STEPS:
        raise OutputError(
            f"--episode: {len(chosen)} episodes of {steps:,} steps in all x {agents:,} agents "
            f"= {steps * agents:,} agent-steps; a page holds at most {MAX_REPLAY_AGENT_STEPS:,} "
            "(docs/model.md#limits): choose fewer episodes with --episode"
        )


def _outcomes(attackers, episode: int, M: int) -> list[dict] | None:
    """Per attacker ``{"outcome", "time_s", "capturer"}`` from attackers.parquet, or None."""
    if attackers is None:
        return None
    rows = attackers[attackers["episode"] == episode].set_index("attacker")
    if sorted(rows.index) != list(range(M)):
        return None
    return [
        {
            "outcome": str(rows.loc[j, "outcome"]),
            "time_s": float(rows.loc[j, "end_time_s"]),
            "capturer": int(rows.loc[j, "capturing_defender"]),
        }
        for j in range(M)
    ]


def _scenario(s: Scenario) -> dict:
    """The geometry and constants the page draws with (km, s, deg)."""
    return {
        "name": s.name,
        "dt_s": s.dt_s,
        "t_max_s": s.t_max_s,
        "region_km": s.region.as_array().tolist(),
        "protected_area": {
            "center_km": list(s.protected_area.center_km),
            "radius_km": s.protected_area.radius_km,
        },
        "threat_radius_km": s.threat_radius_km,
        "capture_radius_km": s.capture_radius_km,
        "defenders": {"count": s.defenders.count, "strategy": s.defenders.strategy},
        "attackers": {"count": s.attackers.count, "strategy": s.attackers.strategy},
        "sensors": {
            "defenders": [s.defenders.sensor.range_km, s.defenders.sensor.half_angle_deg],
            "attackers": [s.attackers.sensor.range_km, s.attackers.sensor.half_angle_deg],
        },
        # the defenders' links (SPEC 12.3): range None = any distance (every pair linked)
        "comms": {"range_km": s.comms.range_km, "limited": s.comms.limited},
    }


def _style() -> dict:
    """The snapshot's colours and names, so the page and the figures agree."""
    return {
        "roles": {int(r): [ROLE_LABELS[r], ROLE_COLORS[r]] for r in RoleCode},
        "attackers": list(ATTACKER_COLORS),
        "defender": DEFENDER_COLOR,
        "cases": {int(c): name for c, name in CASE_NAMES.items()},
    }


def _search(s: Scenario) -> dict | None:
    """The anchored division of the search region and each defender's planned sweep."""
    from uavintercept.rules.search.plan import SearchPlan

    try:
        plan = SearchPlan.from_scenario(s)
    except ValueError:  # (a ScenarioError) a scenario whose search cannot be planned
        return None
    return {
        "pieces_km": [np.asarray(p).tolist() for p in plan.pieces],
        "sweeps_km": [
            plan.waypoints[i, : plan.counts[i]].tolist() for i in range(len(plan.pieces))
        ],
    }
