"""Markdown of the reproduction report, rendered from the ``facts`` of ``reproduce()``.

Every number below is formatted from ``facts``; the only typed figures are the study's own,
which come from ``stats.STUDY`` (passed in ``facts["study"]``).
"""

from __future__ import annotations

import math
from pathlib import Path

from uavintercept.experiments.report_calibration import calibration_section
from uavintercept.experiments.report_format import pct as _pct
from uavintercept.experiments.report_format import sec as _s
from uavintercept.experiments.report_requirements import requirements_section
from uavintercept.records.signed import replacing, signature

MATCH_DISTANCE = 0.3  # sum of relative gaps under which a variant "comes close" to the study


def _fig8_section(f: dict) -> list[str]:
    st = f["study"]
    g = f["fig8"]
    return [
        "## 1. The Fig. 8 case",
        "",
        "![Fig. 8 case at the study's four moments](figures/fig8-panels.png)",
        "",
        "| quantity | study | ours |",
        "| --- | --- | --- |",
        f"| outcome | captured | {g['outcome']} |",
        f"| total time (start to end) | {_s(st['total_s'])} (derived: "
        f"{st['engagement_s']:.0f} s / {_pct(st['engagement_share'])}) | "
        f"{_s(g['end_time_s'])} |",
        f"| first detection by the defenders | {_s(st['total_s'] - st['engagement_s'])} "
        f"(derived) | {_s(g['first_detection_by_defenders_s'])} |",
        f"| engagement time (end − first detection) | {_s(st['engagement_s'])} | "
        f"{_s(g['engagement_time_s'])} |",
        f"| engagement share of the total | {_pct(st['engagement_share'])} | "
        f"{_pct(g['engagement_share'])} |",
        f"| time inside a defender fan (τ_FOV) | — | {_s(g['in_fan_time_s'])} "
        f"({_pct(g['in_fan_share'])}) |",
        f"| first evasion by the attacker | — | {_s(g['first_evasion_s'])} |",
        "",
    ]


def _mc_section(f: dict) -> list[str]:
    st, mc = f["study"], f["montecarlo"]
    lines = [
        f"## 2. Protocol P1: {mc['n_pairs']} paired runs, evasion on and off",
        "",
        "ΔT = T(evasion) − T(no evasion) over the pairs captured in both arms.",
        "",
        "| quantity | study | ours |",
        "| --- | --- | --- |",
        f"| pairs | {st['pairs']} | {mc['n_pairs']} |",
        f"| pairs captured in both arms | — | {mc['n_both_captured']} |",
    ]
    if mc["n_both_captured"]:
        lo, hi = mc["p_positive_wilson95"]
        pc = mc["percentiles"]
        lines += [
            f"| P(ΔT > 0) | {_pct(st['p_positive'])} ({round(st['p_positive'] * st['pairs'])}/"
            f"{st['pairs']}, reading R1) | "
            f"{_pct(mc['p_positive'])} (95% Wilson {_pct(lo)} to {_pct(hi)}) |",
            f"| max ΔT | {_s(st['max_gain_s'], 2)} | {_s(mc['max'], 2)} |",
            f"| median / mean ΔT | — | {_s(mc['median'], 2)} / {_s(mc['mean'], 2)} |",
            f"| ΔT percentiles 5 / 50 / 92.4 / 95 | 92.4th ≈ {_s(st['max_gain_s'], 2)} "
            "(reading R2) | " + " / ".join(_s(pc[k], 2) for k in ("5", "50", "92.4", "95")) + " |",
            f"| P(ΔT ≤ {_s(st['max_gain_s'], 2)}) | — | {_pct(mc['p_le_5_84'])} |",
        ]
    lines += [
        f"| capture rate, evasion / none | — | {_pct(mc['capture_rate']['evasion'])} / "
        f"{_pct(mc['capture_rate']['no_evasion'])} |",
        f"| breach rate, evasion / none | — | {_pct(mc['breach_rate']['evasion'])} / "
        f"{_pct(mc['breach_rate']['no_evasion'])} |",
        "",
        "Outcomes of the pairs (rows: no evasion; columns: evasion):",
        "",
        "| no evasion \\ evasion | captured | breached | timeout |",
        "| --- | --- | --- | --- |",
    ]
    for row, cols in mc["outcome_table"].items():
        lines.append(f"| {row} | " + " | ".join(str(cols[c]) for c in cols) + " |")
    lines += ["", *_symmetry(mc), "", "![Delta T distribution](figures/delta-t.png)", ""]
    return lines + _seam(f)


def _seam(f: dict) -> list[str]:
    """The breaches no defender ever saw: the seam between two search pieces."""
    unseen = f["montecarlo"].get("undetected_breaches")
    if not unseen or not unseen["evasion"]:
        return []
    lo, hi = f["montecarlo"]["undetected_bearing_deg"]
    line = (
        f"**The seam.** {unseen['evasion']} of the {f['montecarlo']['n_pairs']} runs with "
        f"evasion ({unseen['no_evasion']} without) breach without ever being detected, all "
        f"from start bearings {lo:.1f}° to {hi:.1f}°: the attacker flies in along the seam "
        "between two search pieces, where the sweeps of the full swath (2 R sin 60° = "
        "34.64 km, SPEC 4.4, the default of `search.swath_km`) leave a moving target unseen."
    )
    by_name = {v["name"]: v for v in f["variants"]}
    if "swath-30" in by_name:
        other = by_name["swath-30"]["mc"].get("undetected_breaches", {})
        line += (
            f" With the conservative 30 km swath (variant `swath-30`) "
            f"{other.get('evasion', 'n/a')} do."
        )
    return [line, ""]


def _symmetry(mc: dict) -> list[str]:
    """Why the outcome table may come out symmetric: equal capture rates force it."""
    table, n = mc["outcome_table"], mc["n_pairs"]
    lost = sum(v for c, v in table["captured"].items() if c != "captured")  # captured w/o only
    won = sum(row["captured"] for r, row in table.items() if r != "captured")  # with only
    cap_none = sum(table["captured"].values())
    cap_evasion = sum(row["captured"] for row in table.values())
    symmetric = all(table[r][c] == table[c][r] for r in table for c in table[r])
    return [
        (
            "The table is symmetric, and that follows from the equal capture rates alone. "
            if symmetric
            else ""
        )
        + "Rows add up to the no-evasion arm's outcomes and columns to the evasion arm's, so "
        "the pairs captured only without evasion minus those captured only with it equal the "
        "no-evasion arm's captures minus the evasion arm's: here "
        f"{lost} − {won} = {cap_none} − {cap_evasion}. Equal capture rates therefore force "
        "the two off-diagonal counts to be equal; they do not mean that evasion leaves each "
        f"episode's outcome alone: {lost + won} of the {n} pairs end differently in the two "
        "arms.",
    ]


def _calibration_section(f: dict) -> list[str]:
    rows, st = f["variants"], f["study"]
    if not rows:
        return []
    lines = [
        f"## 3. Calibration: {len(rows)} variants, {f['calibration_episodes']} pairs each",
        "",
        "Distance = sum of the relative gaps to the study's three figures (engagement share, "
        "P(ΔT > 0), max ΔT); smaller is closer.",
        "",
        f"| variant | what changes | engagement share (study {_pct(st['engagement_share'])}) "
        f"| P(ΔT > 0) (study {_pct(st['p_positive'])}) | max ΔT (study "
        f"{_s(st['max_gain_s'], 2)}) | breach rate, evasion / none | distance |",
        "| --- | --- | --- | --- | --- | --- | --- |",
    ]
    for r in rows:
        mc = r["mc"]
        lines.append(
            f"| {r['name']} | {r['description']} | {_pct(r['fig8']['engagement_share'])} | "
            f"{_pct(mc.get('p_positive', math.nan))} | {_s(mc.get('max', math.nan), 2)} | "
            f"{_pct(mc['breach_rate']['evasion'])} / {_pct(mc['breach_rate']['no_evasion'])} | "
            f"{r['distance']:.2f} |"
        )
    return lines + [""] + _verdict(f) + [""]


def _verdict(f: dict) -> list[str]:
    rows, st = {r["name"]: r for r in f["variants"]}, f["study"]
    best = rows[f["closest"]]
    mc = best["mc"]
    close = best["distance"] < MATCH_DISTANCE
    head = (
        "comes close to the study"
        if close
        else "is the closest, but no variant reproduces the study"
    )
    return [
        f"**Verdict.** Variant `{best['name']}` ({best['description']}) {head}: engagement "
        f"share {_pct(best['fig8']['engagement_share'])} (study {_pct(st['engagement_share'])}), "
        f"P(ΔT > 0) {_pct(mc.get('p_positive', math.nan))} (study {_pct(st['p_positive'])}), "
        f"max ΔT {_s(mc.get('max', math.nan), 2)} (study {_s(st['max_gain_s'], 2)}), with "
        "breach rates "
        f"{_pct(mc['breach_rate']['evasion'])} (evasion) and "
        f"{_pct(mc['breach_rate']['no_evasion'])} (none)."
        + (
            " Single changes only: section 4 searches them jointly." if f.get("calibration") else ""
        ),
    ]


def write_report(facts: dict, path: Path, force: bool = False) -> Path:
    """Render the report and write it atomically (``records.signed.replacing``: a file
    ``reproduce`` did not write is refused unless ``force``)."""
    lines = [
        f"<!-- {signature('reproduce')}: rerun the command below to regenerate it -->",
        "# Reproducing the reference study",
        "",
        "J. Li, J. Zhu, Y. Liu, X. Fu, *Dynamic Evasive Strategy of UAV Swarm Active "
        "Interception*, Section 4. Made by",
        "",
        f"```bash\n{facts['command']}\n```",
        "",
        f"with uavintercept {facts['version']}. Every number is read from the run's tables "
        "(also in `reproduction.json`, with the settings); the study's figures are in the "
        "*study* columns. The model and its interpretations are in [model.md](model.md). "
        "`python3 -m pytest -m slow tests/test_report_is_current.py` reruns this command and "
        "fails if this report is not what the code produces.",
        "",
        *_fig8_section(facts),
        *_mc_section(facts),
        *_calibration_section(facts),
        *calibration_section(facts),
        *requirements_section(facts),
    ]
    with replacing(path, "reproduce", force) as tmp:
        tmp.write_text("\n".join(lines))
    return path
