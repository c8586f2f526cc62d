"""Reproduce the reference study's Section 4: the Fig. 8 run, protocol P1, and a calibration.

``reproduce()`` runs everything and writes ``reproduction.md`` with its figures; every number
in the report is computed here from the run's tables (the ``facts`` dict, also saved as
``reproduction.json``), never typed. The study's own figures are in ``STUDY``.
"""

from __future__ import annotations

import json
import math
from collections.abc import Callable
from pathlib import Path

import numpy as np

from uavintercept.config.loading import load_scenario
from uavintercept.config.scenario import Scenario
from uavintercept.experiments.paired import run_experiment
from uavintercept.experiments.requirements import first_pass, kinematic_requirements, wide_pairs
from uavintercept.experiments.stats import STUDY
from uavintercept.experiments.variants import VARIANTS, variant_by_name
from uavintercept.files import is_temporary
from uavintercept.game.simulate import simulate
from uavintercept.records.output import (
    OutputError,
    directory_kind,
    make_dirs,
    mark_directory,
    writing_into,
)
from uavintercept.records.results import to_json
from uavintercept.records.signed import check_replaceable, replacing, signature
from uavintercept.version import __version__

COMMAND = "reproduce"  # what the report's files are signed with (``records.signed``)
REPORT, FACTS, REPLAY = "reproduction.md", "reproduction.json", "fig8-replay.html"
FIG8, DELTA_T = "fig8-panels.png", "delta-t.png"  # in ``figures/``


WORK_KIND = "reproduction"  # the kind of the work directory (``records.output``)


def work_names() -> set[str]:
    """What ``reproduce`` writes at the top of its work directory."""
    return {"fig8", "montecarlo", *(f"variant-{v.name}" for v in VARIANTS)}


def prepare_work(work: Path) -> None:
    """Create (or check) the work directory: absent, empty, or one that ``reproduce`` wrote
    (its marker, or, written before it had one, nothing but its own directories).

    Raises:
        OutputError: a directory of another kind, or one holding what reproduce did not
            write; a file where the directory should be.
        PlaceError: the system refuses to create it or to write into it.
    """
    if work.is_dir():
        kind = directory_kind(work)
        if kind is not None and kind != WORK_KIND:
            raise OutputError(
                f"--work {work}: holds a uavintercept {kind}, not a reproduction's work "
                "directory; choose another --work"
            )
        foreign = sorted(
            n
            for n in (p.name for p in work.iterdir())
            if n not in work_names() and not n.startswith(".") and not is_temporary(n)
        )
        if kind is None and foreign:
            raise OutputError(
                f"--work {work}: holds {foreign[0]!r}, which uavintercept reproduce did not "
                "write; choose another --work or empty it"
            )
    make_dirs(work, "the work directory")
    with writing_into(work, "cannot write into the work directory"):
        mark_directory(work, WORK_KIND)


def fig8_facts(scenario: Scenario) -> tuple[dict, object]:
    """Engagement figures of the Fig. 8 case (one episode, trajectory recorded)."""
    res = simulate(scenario, record=1)
    row = res.episodes.iloc[0]
    total = float(row["end_time_s"])
    engagement = float(row["engagement_time_s"])
    detect = float(row["first_detection_by_defenders_s"])
    at_detection = math.nan
    if math.isfinite(detect):  # the attacker's distance from O then
        k = int(np.argmin(np.abs(res.trajectories["time_s"][:, 0] - detect)))
        gap = res.trajectories["att_pos"][k, 0, 0] - np.asarray(scenario.protected_area.center_km)
        at_detection = float(np.hypot(*gap))
    return {
        "outcome": str(row["outcome"]),
        "end_time_s": total,
        "first_detection_by_defenders_s": float(row["first_detection_by_defenders_s"]),
        "first_detection_by_attacker_s": float(row["first_detection_by_attacker_s"]),
        "engagement_time_s": engagement,
        "engagement_share": engagement / total if total > 0 else math.nan,
        "in_fan_time_s": float(row["in_fan_time_s"]),
        "in_fan_share": float(row["in_fan_time_s"]) / total if total > 0 else math.nan,
        "capturing_defender": int(row["capturing_defender"]),
        "first_evasion_s": float(row.get("first_evasion_s", math.nan)),
        "attacker_range_at_detection_km": at_detection,
    }, res


def monte_carlo_facts(
    scenario: Scenario,
    out: Path,
    episodes: int,
    force: bool = False,
    one_pass_s: float | None = None,
) -> dict:
    """Protocol P1 statistics (paired evasion on/off), the per-arm breach rates, the
    breaches never detected (count and start bearings, deg), and with ``one_pass_s`` the
    captures within one pass (``requirements.first_pass``)."""
    res = run_experiment(scenario, out=out, episodes=episodes, force=force)
    st = dict(res.statistics)
    ep = res.episodes
    unseen = ep[(ep.outcome == "breached") & ep.first_detection_by_defenders_s.isna()]
    st["undetected_breaches"] = {
        arm: int((unseen.arm == arm).sum()) for arm in ("evasion", "no_evasion")
    }
    bearings = unseen.attacker_start_bearing_deg
    st["undetected_bearing_deg"] = [float(bearings.min()), float(bearings.max())]
    for arm in ("evasion", "no_evasion"):
        rows = ep[ep.arm == arm]
        st[f"median_engagement_s_{arm}"] = float(rows["engagement_time_s"].median())
        st[f"median_end_time_s_{arm}"] = float(rows["end_time_s"].median())
    if one_pass_s is not None:
        st["first_pass"] = first_pass(wide_pairs(ep), one_pass_s)
    return st


def distance_to_study(fig8: dict, mc: dict) -> float:
    """Sum of relative gaps to the study's three figures (engagement share, P, max Delta T)."""
    p = mc.get("p_positive", math.nan)
    mx = mc.get("max", math.nan)
    gaps = [
        abs(fig8["engagement_share"] - STUDY["engagement_share"]) / STUDY["engagement_share"],
        abs(p - STUDY["p_positive"]) / STUDY["p_positive"],
        abs(mx - STUDY["max_gain_s"]) / STUDY["max_gain_s"],
    ]
    return float(sum(g if np.isfinite(g) else 10.0 for g in gaps))


def reproduce(
    *,
    episodes: int = 330,
    out: Path = Path("docs"),
    work: Path = Path("results/reproduce"),
    variants: list[str] | None = None,
    calibration_episodes: int | None = None,
    calibration: Path | None = None,
    force: bool = False,
    on_progress: Callable[[str], None] | None = None,
) -> Path:
    """Run the Fig. 8 case, protocol P1 and the calibration grid; write the report.

    Args:
        episodes: pairs of the main Monte Carlo.
        out: directory of ``reproduction.md``, ``reproduction.json``, ``figures/`` and
            ``fig8-replay.html`` (the Fig. 8 case as a replay page).
        work: directory for the experiments' tables (resumable) and the Fig. 8 run (``fig8/``).
        variants: calibration variant names (default: all of ``VARIANTS``).
        calibration_episodes: pairs per calibration variant (default ``episodes``).
        calibration: the joint calibration's report data (default ``out/calibration.json``;
            its section is left out when that file does not exist).
        force: start afresh experiments in ``work`` that were run with other settings, and
            overwrite report files in ``out`` that ``reproduce`` did not write (without it,
            such a file is refused before anything runs: ``records.output``).
        on_progress: callback with a line describing the stage being run.

    Returns:
        The path of the report.
    """
    from uavintercept.experiments.calibration_verdict import TRADEOFF, tradeoff_points
    from uavintercept.experiments.report import write_report
    from uavintercept.experiments.report_figures import delta_t_plot, fig8_panels, tradeoff_plot
    from uavintercept.run_files import write_run
    from uavintercept.viz.replay import write_replay

    say = on_progress or (lambda msg: None)
    chosen = variant_by_name(variants)
    n_cal = calibration_episodes or episodes
    fig8, mc_base = load_scenario("seed-fig8"), load_scenario("seed-montecarlo")
    out = Path(out)
    figures = out / "figures"
    written = [out / REPORT, out / FACTS, out / REPLAY, figures / FIG8, figures / DELTA_T]
    cal_path = Path(calibration) if calibration is not None else out / "calibration.json"
    data = json.loads(cal_path.read_text()) if cal_path.exists() else None
    if data is not None and tradeoff_points(data) is not None:
        written.append(figures / TRADEOFF)
    for path in written:  # refuse a user's file, or a place that cannot be made, up front
        check_replaceable(path, COMMAND, force)
    make_dirs(figures, "the report's directory")
    prepare_work(Path(work))
    say("Fig. 8 case")
    f8, f8_res = fig8_facts(fig8)
    with replacing(figures / FIG8, COMMAND, force) as tmp:
        fig8_panels(f8_res.trajectories, fig8, tmp)
    write_run(f8_res, work / "fig8", snapshot=False)  # the replay reads a run directory
    write_replay(work / "fig8", out / REPLAY, command=COMMAND, force=force)
    need = kinematic_requirements(fig8)
    say(f"protocol P1, {episodes} pairs")
    mc = monte_carlo_facts(mc_base, work / "montecarlo", episodes, force, need["one_pass_s"])
    with replacing(figures / DELTA_T, COMMAND, force) as tmp:
        delta_t_plot(np.asarray(mc["delta_t_s"]), tmp, STUDY["max_gain_s"], STUDY["p_positive"])
    rows = []
    for v in chosen:
        say(f"calibration variant {v.name}, {n_cal} pairs")
        vf8, _ = fig8_facts(fig8.replace(**v.changes))
        vmc = monte_carlo_facts(
            mc_base.replace(**v.changes), work / f"variant-{v.name}", n_cal, force
        )
        rows.append(
            {
                "name": v.name,
                "description": v.description,
                "changes": v.changes,
                "fig8": vf8,
                "mc": {k: x for k, x in vmc.items() if k != "delta_t_s"},
                "distance": distance_to_study(vf8, vmc),
            }
        )
    closest = min(rows, key=lambda r: r["distance"]) if rows else None
    joint = None
    if data is not None:  # the joint calibration's data (uavintercept calibrate)
        from uavintercept.experiments.calibrate.rerun import rerun_preset

        say(f"joint calibration: {cal_path}, seed-calibrated played again")
        joint = {"file": cal_path.name, "rerun": rerun_preset(data, one_pass_s=need["one_pass_s"])}
        if figures / TRADEOFF in written:
            with replacing(figures / TRADEOFF, COMMAND, force) as tmp:
                tradeoff_plot(data, tmp)
    facts = {
        "written_by": signature(COMMAND),
        "version": __version__,
        "episodes": episodes,
        "calibration_episodes": n_cal,
        "study": STUDY,
        "fig8": f8,
        "montecarlo": mc,
        "variants": rows,
        "closest": closest["name"] if closest else None,
        "requirements": need,
        "joint": joint,
        "command": _command(episodes, variants, calibration_episodes),
        "settings": {  # what reproduce() was given: rerunning with these gives this report
            "episodes": episodes,
            "variants": variants,
            "calibration_episodes": calibration_episodes,
        },
    }
    with replacing(out / FACTS, COMMAND, force) as tmp:
        tmp.write_text(to_json(facts))
    return write_report({**facts, "calibration": data}, out / REPORT, force)


def _command(episodes: int, variants: list[str] | None, cal: int | None) -> str:
    parts = ["uavintercept reproduce", f"--episodes {episodes}"]
    if variants is not None:
        parts.append(f"--variants {','.join(variants)}")
    if cal is not None:
        parts.append(f"--calibration-episodes {cal}")
    return " ".join(parts)
