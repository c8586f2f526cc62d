"""The joint calibration's verdict for the report (section 4): the preset's figures against
the study's precision, which figures the trials meet together, the trade-off between
P(Delta T > 0) and max Delta T (the figure ``report_figures.tradeoff_plot`` draws), and the
verdict. ``report_calibration`` writes the section's other tables around them.
"""

from __future__ import annotations

from uavintercept.experiments.calibrate.distance import PROPORTIONS
from uavintercept.experiments.report_format import pct, sec
from uavintercept.experiments.stats import wilson_interval

TRADEOFF = "calibration-tradeoff.png"  # in ``figures/`` (report_figures.tradeoff_plot)
P_STAT, MAX_STAT = "paired.p_positive", "paired.max"


def tradeoff_points(data: dict) -> dict | None:
    """The calibration's trade-off between P(Delta T > 0) and max Delta T: the trials on the
    last rung's pairs that meet every other target (``others``), those meeting all targets
    (``all``), the two targets' ranges and study values, and the preset's figures at each
    final seed (``preset``). None unless both figures are targets with points stored."""
    targets = {t["statistic"]: t for t in data.get("targets", [])}
    points = (data.get("feasibility") or {}).get("points")
    if P_STAT not in targets or MAX_STAT not in targets or not points:
        return None
    pair = {targets[P_STAT]["name"], targets[MAX_STAT]["name"]}
    names = [t["name"] for t in data["targets"]]
    rest = [n for n in names if n not in pair]

    def xy(v: dict) -> tuple[float, float] | None:
        x, y = v.get(MAX_STAT), v.get(P_STAT)
        return None if x is None or y is None else (float(x), float(y))

    others = [p for p in points if set(rest) <= set(p["met"]) and xy(p["values"])]
    best = (data.get("best") or [None])[0]
    return {
        "rest": rest,
        "others": [(p["trial"], *xy(p["values"])) for p in others],
        "all": [(p["trial"], *xy(p["values"])) for p in others if set(names) <= set(p["met"])],
        "pairs": data["feasibility"]["pairs"],
        "trials": data["feasibility"]["trials"],
        "p": targets[P_STAT],
        "max": targets[MAX_STAT],
        "preset": ([xy(s) for s in best["per_seed"] if xy(s)] if best else []),
        "preset_trial": best["trial"] if best else None,
    }


def target_format(t: dict):
    """The formatter of a target's figure: seconds, a share, or a number."""
    stat = t["statistic"]
    if stat.endswith("_s") or stat in ("paired.max", "paired.median", "paired.p92_4"):
        return lambda x: sec(x, 2)
    if stat in PROPORTIONS or stat.endswith("_share"):
        return pct
    return lambda x: "n/a" if x is None else f"{x:.4g}"


def misses(d: dict, rerun: dict) -> dict[str, list[int]]:
    """Each target with a range: the seeds at which the preset played again falls outside."""
    out = {}
    for t in d["targets"]:
        if t.get("range"):
            lo, hi = t["range"]
            out[t["name"]] = [
                seed
                for seed, s in zip(rerun["seeds"], rerun["per_seed"], strict=True)
                if s.get(t["statistic"]) is None or not lo <= s[t["statistic"]] <= hi
            ]
    return out


def precision_lines(d: dict, rerun: dict) -> list[str]:
    """The preset's figures played again against the study's precision, seed by seed."""
    ranged = [t for t in d["targets"] if t.get("range")]
    if not ranged:
        return []
    missed_at = misses(d, rerun)
    seeds = rerun["seeds"]
    lines = [
        "Against the study's precision (each target's range"
        + (
            "; the re-evaluation chose the preset on these seeds, so its figures here are in-sample"
            if list(seeds) == list(d["budget"]["final_seeds"])
            else ""
        )
        + "):",
        "",
        "| figure | study | precision | " + " | ".join(f"seed {s}" for s in seeds) + " |",
        "| --- | --- | --- | " + " | ".join("---" for _ in seeds) + " |",
    ]
    for t in ranged:
        f = target_format(t)
        cells = [
            f"{f(s.get(t['statistic']))} "
            f"({'**outside**' if seed in missed_at[t['name']] else 'in'})"
            for seed, s in zip(seeds, rerun["per_seed"], strict=True)
        ]
        lines.append(
            f"| {t['name']} | {f(t['study'])} | {f(t['range'][0])} to {f(t['range'][1])} | "
            + " | ".join(cells)
            + " |"
        )
    return lines + [""]


def feasibility_lines(d: dict) -> list[str]:
    f = d["feasibility"]
    checks = set(f["checks"])
    lines = [
        "### Which figures are met together",
        "",
        f"Of the {f['trials']} trials played on {f['pairs']} pairs, how many meet each figure "
        + (
            "(inside its range, or a gap at most *near*)"
            if f.get("range")
            else "(gap at most *near*)"
        )
        + " alone and in pairs"
        + (f"; {', '.join(sorted(checks))} are checks, counted but not searched" if checks else "")
        + ":",
        "",
        "| figures | trials |",
        "| --- | --- |",
    ]
    lines += [f"| {name} | {n} |" for name, n in f["alone"].items()]
    lines += [f"| {name} | {n} |" for name, n in f["together"].items()]
    lines += [f"| all {len(f['alone']) - len(checks)} targets | {f['all_targets']} |"]
    if checks:
        lines += [f"| all targets and checks | {f['all']} |"]
    lines += [
        "",
        "The closest each target comes among the trials that meet every other target:",
        "",
        "| target | study | trials meeting the others | closest value |",
        "| --- | --- | --- | --- |",
    ]
    study = {t["name"]: t["study"] for t in d["targets"]}
    for name, c in f["closest_given_the_others"].items():
        value = "n/a" if c["value"] is None else f"{c['value']:.4g}"
        lines.append(f"| {name} | {study[name]:.4g} | {c['trials']} | {value} |")
    lines.append("")
    t = tradeoff_points(d)
    if t is not None:
        lines += [
            f"P(ΔT > 0) against max ΔT for the {len(t['others'])} trials that meet "
            f"{' and '.join(t['rest']) or 'no other target'} ({len(t['all'])} of them inside "
            "both plotted ranges too), with `seed-calibrated` at each final seed "
            f"(`figures/{TRADEOFF}`):",
            "",
            f"![P(ΔT > 0) against max ΔT](figures/{TRADEOFF})",
            "",
        ]
    return lines


def _range_verdict(d: dict, rerun: dict) -> list[str]:
    """The verdict against the study's precision: every range met, or which gives way."""
    best, missed_at = d["best"][0], misses(d, rerun)
    seeds = ", ".join(map(str, rerun["seeds"]))
    changes = d["preset"]["changes"]
    radius = changes.get("capture_radius_km")
    opt_in = changes.get("allow_capture_radius_above_threat", False)
    where = (
        ""
        if radius is None
        else f"; capture radius {radius:.4g} km"
        + (", with allow_capture_radius_above_threat" if opt_in else ", no opt-in needed")
    )
    head = (
        f"**Joint verdict.** `seed-calibrated` (trial {best['trial']}{where}), played again "
        f"over {rerun['pairs']} pairs at seeds {seeds}, "
    )
    figures = "; ".join(
        f"{t['name']} {target_format(t)(best['spread'][t['statistic']]['mean'])} (range "
        f"{target_format(t)(t['range'][0])} to {target_format(t)(t['range'][1])})"
        for t in d["targets"]
        if t.get("range")
    )
    gone = [name for name, at in missed_at.items() if at]
    if not gone:
        return [head + f"has every figure inside the study's precision at every seed: "
                f"{figures} (means over the seeds).", ""]  # fmt: skip
    says = "; ".join(
        f"{name} falls outside its range at seed(s) {', '.join(map(str, missed_at[name]))}"
        for name in gone
    )
    lines = [
        head + f"does not reach the study's precision: {says}. Means over the seeds: {figures}."
    ]
    closest = d["feasibility"]["closest_given_the_others"]
    for name in gone:
        c = closest.get(name, {})
        t = next(t for t in d["targets"] if t["name"] == name)
        if c.get("trials"):
            lines[-1] += (
                f" Of the calibration's {d['feasibility']['trials']} trials on "
                f"{d['feasibility']['pairs']} pairs, {c['trials']} meet every other target; "
                f"among them {name} comes closest at {target_format(t)(c['value'])}."
            )
        else:
            lines[-1] += f" No trial on {d['feasibility']['pairs']} pairs meets every other target."
    lines[-1] += f" The target that gives way: {', '.join(gone)}."
    return lines + [""]


def verdict_lines(d: dict, rerun: dict) -> list[str]:
    if any(t.get("range") for t in d["targets"]):
        return _range_verdict(d, rerun)
    best = d["best"][0]
    near = {t["name"]: t["near"] for t in d["targets"]}
    missed = [name for name, g in best["gaps"].items() if g > near[name]]
    figures = ", ".join(
        f"{t['name']} {best['spread'][t['statistic']]['mean']:.4g} (study {t['study']:.4g})"
        for t in d["targets"]
    )
    head = (
        "meets every target within its *near*"
        if not missed
        else f"misses {', '.join(missed)} (beyond *near*)"
    )
    lines = [
        f"**Joint verdict.** The best configuration (trial {best['trial']}, mean distance "
        f"{best['mean_distance']:.2f} over seeds {', '.join(map(str, best['seeds']))}) {head}: "
        f"{figures}."
    ]
    s = rerun["per_seed"][0]
    p = s["paired.p_positive"]
    if p is not None and p == p:
        n = round(s["paired.both_captured_share"] * s["paired.pairs"])
        lo, hi = wilson_interval(round(p * n), n)
        study_p = next(
            (t["study"] for t in d["targets"] if t["statistic"] == "paired.p_positive"), None
        )
        if study_p is not None and not lo <= study_p <= hi:
            side = "below" if hi < study_p else "above"
            lines[-1] += (
                f" P(ΔT > 0) stays {side} the study's {pct(study_p)} beyond Monte Carlo error "
                f"(95% Wilson {pct(lo)} to {pct(hi)} at seed {rerun['seeds'][0]})."
            )
    return lines + [""]
