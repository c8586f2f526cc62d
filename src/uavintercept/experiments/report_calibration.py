"""Markdown of the report's joint-calibration section, from ``calibration.json`` and the rerun.

Every number is formatted from the calibration's report data (``facts["calibration"]``, made
by ``uavintercept calibrate``) or from ``seed-calibrated`` played again by ``reproduce``
(``facts["joint"]["rerun"]``); the only typed figures are the study's, from ``stats.STUDY``.
"""

from __future__ import annotations

from uavintercept.experiments.calibration_verdict import (
    feasibility_lines,
    precision_lines,
    target_format,
    verdict_lines,
)
from uavintercept.experiments.report_format import pct, sec
from uavintercept.experiments.stats import wilson_interval


def _band(stat: dict, fmt) -> str:
    """mean (min to max) of a statistic over seeds."""
    if stat["mean"] is None:
        return "n/a"
    return f"{fmt(stat['mean'])} ({fmt(stat['min'])} to {fmt(stat['max'])})"


def _value(v: object) -> str:
    if isinstance(v, float):
        return f"{v:.4g}"
    if isinstance(v, list):
        return f"({len(v)} points)"
    return "none" if v is None else str(v)


def _header(d: dict) -> list[str]:
    tr, c, b = d["trials"], d["costs"], d["budget"]
    wall = sum(s["wall_s"] for s in c["sessions"].values())
    cpu = sum(s["cpu_s"] for s in c["sessions"].values())
    runs = sum(s["trials"] > 0 for s in c["sessions"].values())
    lines = [
        f"## 4. Joint calibration: {tr['finished']} trials",
        "",
        f"Made by `{d['command']}` (Optuna TPE, seed {d['sampler']['seed']}; data in "
        "`calibration.json`, the method in [calibration.md](calibration.md)). Every trial "
        f"plays the Fig. 8 case and {b['rungs'][0]} pairs; by successive halving "
        f"(the best 1/{b['reduction_factor']} at each rung) {tr['complete']} went on to "
        f"{b['rungs'][-1]} pairs, {tr['pruned'] - tr['invalid']} stopped earlier and "
        f"{tr['invalid']} were refused by validation. The best {b['final_top']} were played "
        f"again on {b['final_pairs']} pairs at seeds {', '.join(map(str, b['final_seeds']))} "
        + (
            "and ranked by their figures outside the targets' ranges, then by their mean distance"
            if any(t.get("range") for t in d["targets"])
            else "and ranked by their mean distance"
        )
        + f". Its processes used {cpu:.0f} s of CPU "
        f"({wall:.0f} s of wall time on a shared two-core machine; {runs} run(s) of the "
        f"command played trials, {len(c['sessions']) - runs} only the final stage); the "
        f"trials' games took {c['trial_cpu_s']:.0f} s of it, the re-evaluation and the "
        f"sensitivity runs {c['finish_cpu_s']:.0f} s.",
        "",
        _distance_text(d["targets"]),
        "",
        "| target | statistic | study | gap | standard error, at least | met |",
        "| --- | --- | --- | --- | --- | --- |",
    ]
    for t in d["targets"]:
        floor = _floor(t)
        lines.append(
            f"| {t['name']} | `{t['statistic']}` | {t['study']:.4g} | {t['gap']} | "
            f"{'' if t['gap'] != 'z' else f'{floor:.3g}'} | {_met_rule(t)} |"
        )
    return lines + [""]


GAP_TEXT = {
    "z": "z: |x − y| / SE, in standard errors of the figure as the trial played it: for a "
    "proportion the binomial sqrt(y (1 − y) / n) at the study's value over the n pairs it "
    "was counted on, never below the floor in the table; for any other figure the floor "
    "alone (the target's se, or a quarter of its range: the range read as ±2 standard "
    "errors)",
    "relative": "relative: |x − y| / y",
    "log": "log: |ln(x / y)|",
    "absolute": "absolute: |x − y|",
}


def _distance_text(targets: list[dict]) -> str:
    kinds = list(dict.fromkeys(t["gap"] for t in targets))
    ranged = any(t.get("range") for t in targets)
    return f"Distance = sum of the targets' gaps ({'; '.join(GAP_TEXT[k] for k in kinds)}). " + (
        "A target with a range (the study's precision) counts as met when its figure "
        "lies inside it; one without, when its gap is at most *near*."
        if ranged
        else "A target counts as met when its gap is at most *near*."
    )


def _floor(t: dict) -> float:
    if t.get("se") is not None:
        return t["se"]
    r = t.get("range")
    return (r[1] - r[0]) / 4 if r else 0.0


def _met_rule(t: dict) -> str:
    r = t.get("range")
    if r:
        f = target_format(t)
        return f"inside {f(r[0])} to {f(r[1])}"
    return f"gap at most {t['near']:.3g}"


SHOWN = 10  # re-evaluated configurations shown in the table


def _best(d: dict) -> list[str]:
    b = d["budget"]
    ranged = [t for t in d["targets"] if t.get("range")]
    order = (
        f"ranked by their figures outside the targets' ranges ({len(ranged)} targets x "
        f"{len(b['final_seeds'])} seeds), then by mean distance"
        if ranged
        else "ranked by mean distance"
    )
    shown = d["best"][:SHOWN]
    lines = [
        f"### Best configurations ({b['final_pairs']} pairs, seeds "
        f"{', '.join(map(str, b['final_seeds']))}: mean (min to max))",
        "",
        f"The {len(d['best'])} re-evaluated, {order}"
        + (f"; the first {len(shown)} shown" if len(shown) < len(d["best"]) else "")
        + ".",
        "",
        "| trial | distance |"
        + (" outside the ranges |" if ranged else "")
        + " Fig. 8 share | P(ΔT > 0) | max ΔT | captured in both arms "
        "| capture rate, evasion / none |",
        "| --- | --- |" + (" --- |" if ranged else "") + " --- | --- | --- | --- | --- |",
    ]
    for r in shown:
        s = r["spread"]
        dist = r["distances"]
        lines.append(
            f"| {r['trial']} | {r['mean_distance']:.2f} ({min(dist):.2f} to {max(dist):.2f}) |"
            + (f" {r.get('misses', 0)} |" if ranged else "")
            + f" {pct(s['fig8.engagement_share']['mean'])} | "
            f"{_band(s['paired.p_positive'], pct)} | "
            f"{_band(s['paired.max'], lambda x: sec(x, 2))} | "
            f"{_band(s['paired.both_captured_share'], pct)} | "
            f"{pct(s['paired.capture_rate_evasion']['mean'])} / "
            f"{pct(s['paired.capture_rate_no_evasion']['mean'])} |"
        )
    return lines + [""]


def _preset(d: dict, rerun: dict) -> list[str]:
    best = d["best"][0]
    lines = [
        f"### `seed-calibrated`: trial {best['trial']}",
        "",
        "The best configuration ships as the preset `seed-calibrated` (`seed-montecarlo` "
        "stays the literal reading). Its changes to `seed-montecarlo`:",
        "",
        "| key | value |",
        "| --- | --- |",
    ]
    for key, value in d["preset"]["changes"].items():
        lines.append(f"| `{key}` | {_value(value)} |")
    f8 = rerun["fig8"]
    lines += [
        "",
        f"Played again by this command ({rerun['pairs']} pairs per seed); the preset "
        + ("is" if rerun["matches_best"] else "is **not**")
        + " the calibration's best, and its figures "
        + ("are exactly those stored" if rerun["reproduces"] else "**differ** from those stored")
        + f". Fig. 8 case: {'captured' if f8['fig8.captured'] else 'not captured'} at "
        f"{sec(f8['fig8.end_time_s'])}, first detection at {sec(f8['fig8.first_detection_s'])} "
        f"with the attacker {f8['fig8.attacker_range_at_detection_km']:.1f} km from O, "
        f"engagement {sec(f8['fig8.engagement_s'])} = {pct(f8['fig8.engagement_share'])} of "
        "the total.",
        "",
        "| seed | P(ΔT > 0) (95% Wilson) | max ΔT | median ΔT | captured in both arms "
        "| capture rate, evasion / none | breach rate, evasion / none |",
        "| --- | --- | --- | --- | --- | --- | --- |",
    ]
    for seed, s in zip(rerun["seeds"], rerun["per_seed"], strict=True):
        lines.append(
            f"| {seed} | {pct(s['paired.p_positive'])} ({_wilson(s)}) | "
            f"{sec(s['paired.max'], 2)} | "
            f"{sec(s['paired.median'], 2)} | {pct(s['paired.both_captured_share'])} | "
            f"{pct(s['paired.capture_rate_evasion'])} / "
            f"{pct(s['paired.capture_rate_no_evasion'])} | "
            f"{pct(s['paired.breach_rate_evasion'])} / {pct(s['paired.breach_rate_no_evasion'])} |"
        )
    return lines + ["", *precision_lines(d, rerun)]


def _wilson(s: dict) -> str:
    """The 95% Wilson interval of P(Delta T > 0) from a rerun's statistics."""
    p = s["paired.p_positive"]
    if p is None or p != p:
        return "n/a"
    n = round(s["paired.both_captured_share"] * s["paired.pairs"])
    lo, hi = wilson_interval(round(p * n), n)
    return f"{pct(lo)} to {pct(hi)}"


def _importances(d: dict) -> list[str]:
    imp = d.get("importances") or {}
    if not imp:
        return []
    lines = [
        "### Parameter importances",
        "",
        f"Optuna's {imp['evaluator']} over the {imp['trials']} trials at {imp['pairs']} pairs "
        f"(how much each parameter's values differ between the best "
        f"{pct(imp['target_quantile'])} of the trials and all of them; they add up to 1).",
        "",
        "| parameter | importance |",
        "| --- | --- |",
    ]
    for name, value in imp["importances"].items():
        lines.append(f"| {name} | {value:.3f} |")
    return lines + [""]


def _sensitivity(d: dict) -> list[str]:
    sens = d.get("sensitivity")
    if not sens:
        return []
    c = sens["centre"]
    spread = d["best"][0]["spread"]["paired.max"]
    lines = [
        f"### Sensitivity around trial {sens['trial']} (one change at a time)",
        "",
        f"{sens['pairs']} pairs at seed {sens['seed']}. At the best point: max ΔT "
        f"{sec(c['paired.max'], 2)}, Fig. 8 share {pct(c['fig8.engagement_share'])}; over the "
        f"seeds its max ΔT ranges {sec(spread['min'], 2)} to {sec(spread['max'], 2)}, the "
        "Monte Carlo yardstick for the changes below.",
        "",
        "| parameter | best → changed | max ΔT (change) | Fig. 8 share (change) | "
        "captured in both arms | distance |",
        "| --- | --- | --- | --- | --- | --- |",
    ]
    for r in sens["rows"]:
        head = f"| {r['param']} | {_value(r['best_value'])} → {_value(r['value'])} |"
        if "invalid" in r:
            lines.append(f"{head} refused: {r['invalid']} | | | |")
            continue
        s = r["stats"]
        dm = r["delta_max_s"]
        lines.append(
            f"{head} {sec(s['paired.max'], 2)} ({'n/a' if dm is None else f'{dm:+.2f} s'}) | "
            f"{pct(s['fig8.engagement_share'])} ({100 * r['delta_share']:+.1f} points) | "
            f"{pct(s['paired.both_captured_share'])} | {r['distance']:.2f} |"
        )
    return lines + [""]


def calibration_section(facts: dict) -> list[str]:
    """Section 4 of the report (empty without the calibration's data)."""
    d = facts.get("calibration")
    if not d or not d.get("best"):
        return []
    rerun = facts["joint"]["rerun"]
    return [
        *_header(d),
        *_best(d),
        *_preset(d, rerun),
        *_importances(d),
        *_sensitivity(d),
        *feasibility_lines(d),
        *verdict_lines(d, rerun),
    ]
