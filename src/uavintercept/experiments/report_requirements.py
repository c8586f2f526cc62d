"""Markdown of the report's account of what the study's figures require (section 5).

Formatted from ``facts["requirements"]`` (``requirements.kinematic_requirements``), the runs
of ``reproduce`` (``first_pass`` of seed-montecarlo and of seed-calibrated) and the joint
calibration's feasibility counts; nothing is typed but the study's own figures.
"""

from __future__ import annotations

from uavintercept.experiments.report_format import km, pct, sec


def _table(r: dict) -> list[str]:
    v = r["speed_km_s"]
    rows = [
        ("total time of the Fig. 8 case", sec(r["total_s"]), "42 s / 22.5%"),
        ("first detection", sec(r["detection_s"]), "total − 42 s"),
        ("attacker's path until then", km(r["attacker_flown_km"]), f"{v:.4g} km/s × t_det"),
        (
            "attacker's distance from O at detection",
            km(r["attacker_range_at_detection_km"]),
            f"{km(r['attacker_start_range_km'])} − path, flying straight at O",
        ),
        (
            "the detecting defender's distance from O, at least",
            km(r["detector_range_from_o_km"]),
            f"within the fan range {km(r['sensor_range_km'])}",
        ),
        (
            "that defender's start, from O, at least",
            km(r["min_start_range_km"]),
            f"it flies at most {km(v * r['detection_s'])} by then",
        ),
        (
            "SPEC 4.2's start anchors on E's chord, from O, at most",
            km(r["chord_anchor_range_km"]),
            f"R_E = {km(r['protected_radius_km'])}",
        ),
        (
            "head-on closing from the fan range to capture",
            sec(r["head_on_s"]),
            f"({km(r['sensor_range_km'], 0)} − r_c {km(r['capture_radius_km'])}) / 2v",
        ),
        (
            "the study's engagement beyond a head-on closing",
            sec(r["engagement_beyond_head_on_s"]),
            "42 s − closing",
        ),  # fmt: skip
        ("one U-turn", sec(r["u_turn_s"]), f"180° at {r['turn_rate_deg_s']:.3g}°/s"),
        ("turn radius", km(r["turn_radius_km"], 2), "v / ω"),
        (
            "closing speed of an equal-speed tail chase",
            f"{r['tail_chase_closing_km_s']:.3g} km/s",
            "v_defender − v_attacker",
        ),
    ]
    lines = ["| quantity | value | how |", "| --- | --- | --- |"]
    return lines + [f"| {a} | {b} | {c} |" for a, b, c in rows] + [""]


def _first_pass_rows(facts: dict) -> list[tuple[str, dict]]:
    rows = [("seed-montecarlo", facts["montecarlo"].get("first_pass"))]
    joint = facts.get("joint")
    if joint:
        rows.append(("seed-calibrated", joint["rerun"]["first_pass"]))
    return [(name, fp) for name, fp in rows if fp]


def _first_pass_table(facts: dict, one_pass: float) -> list[str]:
    lines = [
        f"Captures within one pass (the head-on closing and one U-turn: {sec(one_pass)} after "
        "the first detection), and ΔT of the pairs captured in both arms:",
        "",
        "| configuration | captured within one pass, evasion / none | pairs within one pass "
        "in both arms: max (median) ΔT | other pairs: max (median) ΔT | pairs with ΔT = 0 |",
        "| --- | --- | --- | --- | --- |",
    ]
    for name, fp in _first_pass_rows(facts):
        lines.append(
            f"| {name} | {fp['within_one_pass_evasion']} of {fp['captured_evasion']} / "
            f"{fp['within_one_pass_no_evasion']} of {fp['captured_no_evasion']} | "
            f"{fp['one_pass_pairs']}: {sec(fp['one_pass_max_delta_s'], 2)} "
            f"({sec(fp['one_pass_median_delta_s'], 2)}) | {fp['longer_pairs']}: "
            f"{sec(fp['longer_max_delta_s'], 2)} ({sec(fp['longer_median_delta_s'], 2)}) | "
            f"{fp['zero_delta_pairs']} of {fp['both_captured']} |"
        )
    return lines + [""]


def _zero_delta(facts: dict) -> list[str]:
    joint = facts.get("joint")
    if not joint:
        return []
    fp = joint["rerun"]["first_pass"]
    p = joint["rerun"]["per_seed"][0]["paired.p_positive"]
    n, zero = fp["both_captured"], fp["zero_delta_pairs"]
    if not n or p is None or p != p:
        return []
    negative = n - round(p * n) - zero
    return [
        f"In seed-calibrated (seed {joint['rerun']['seeds'][0]}), {zero} of the {n} pairs "
        "captured in both arms end at the same instant with and without evasion (ΔT = 0: "
        f"the evasion changed nothing) and {negative} end sooner with it (ΔT < 0); together "
        f"they make P(ΔT > 0) {pct(p)}.",
        "",
    ]


def _capture_ratio(facts: dict) -> list[str]:
    d = facts.get("calibration")
    rows = (d or {}).get("by_capture_ratio")
    if not rows:
        return []
    n = sum(r["trials"] for r in rows)
    lines = [
        "The velocity-obstacle escape keeps a threatening defender at least the threat radius "
        "d away (SPEC 1). With a capture radius r_c below d, an escape that works avoids "
        "capture and a chase follows; the closer r_c comes to d, the less an escape buys. "
        f"Over the calibration's {n} trials played on {d['feasibility']['pairs']} pairs:",
        "",
        "| r_c / d | trials | smallest max ΔT | median max ΔT | median share captured in "
        "both arms |",
        "| --- | --- | --- | --- | --- |",
    ]
    for r in rows:
        lo, hi = r["ratio"]
        lines.append(
            f"| {lo:.2f} to {hi:.2f} | {r['trials']} | {sec(r['min_max_delta_s'], 2)} | "
            f"{sec(r['median_max_delta_s'], 2)} | {pct(r['median_both_captured'])} |"
        )
    return lines + [""]


def _conflicts(facts: dict, r: dict) -> list[str]:
    out = []
    if r["min_start_range_km"] > r["chord_anchor_range_km"]:
        out.append(
            f"- Defenders that take off from the protected area (SPEC 4.2's anchors, at most "
            f"{km(r['chord_anchor_range_km'])} from O) cannot see the attacker at "
            f"{sec(r['detection_s'])}: that needs a start at least "
            f"{km(r['min_start_range_km'])} from O, or an attacker that did not fly straight "
            "at O."
        )
    d = facts.get("calibration")
    if d:
        f = d["feasibility"]
        for pair, n in f["together"].items():
            a, b = pair.split(" & ")
            if n == 0 and f["alone"][a] and f["alone"][b]:
                out.append(
                    f"- {a} and {b}: {f['alone'][a]} and {f['alone'][b]} of the {f['trials']} "
                    f"calibration trials meet each alone, none both."
                )
        total = len(f["alone"]) - len(f["checks"])
        out.append(
            f"- All {total} targets at once: {f['all_targets']} of the {f['trials']} trials"
            + (
                " (none: the searched space cannot reproduce them together)."
                if not f["all_targets"]
                else "."
            )  # fmt: skip
        )
        if f["checks"]:
            out.append(
                f"- All targets and checks ({', '.join(f['checks'])}) at once: {f['all']} "
                f"of the {f['trials']} trials."
            )
    return out


def requirements_section(facts: dict) -> list[str]:
    """Section 5 of the report."""
    r = facts.get("requirements")
    if not r:
        return []
    f8 = facts["fig8"]
    lines = [
        "## 5. What the study's figures require",
        "",
        "From the study's figures and the Fig. 8 case's kinematics "
        "(`requirements.kinematic_requirements`):",
        "",
        *_table(r),
        f"**Max ΔT near 5.84 s with nearly every run captured.** At equal speeds a defender "
        f"behind the attacker closes at {r['tail_chase_closing_km_s']:.3g} km/s: once the "
        "first head-on pass fails, capture waits for the geometry to change, and an evasion "
        "that turns one capture into a chase adds minutes. A largest gain of a few seconds "
        "needs the first pass to end in capture in both arms of every pair.",
        "",
        *_first_pass_table(facts, r["one_pass_s"]),
        *_zero_delta(facts),
        *_capture_ratio(facts),
        f"**The Fig. 8 share.** Detection at {sec(r['detection_s'])} puts the attacker "
        f"{km(r['attacker_range_at_detection_km'])} from O. Our Fig. 8 case detects at "
        f"{sec(f8['first_detection_by_defenders_s'])} with the attacker "
        f"{km(f8.get('attacker_range_at_detection_km'))} from O",
    ]
    joint = facts.get("joint")
    if joint:
        g = joint["rerun"]["fig8"]
        lines[-1] += (
            f"; seed-calibrated at {sec(g['fig8.first_detection_s'])}, "
            f"{km(g['fig8.attacker_range_at_detection_km'])} from O, with its defenders "
            f"starting {km(joint['rerun']['start_range_km'])} from O: an engagement of "
            f"{sec(g['fig8.engagement_s'])} in {sec(g['fig8.end_time_s'])}, a share of "
            f"{pct(g['fig8.engagement_share'])} (the study: {sec(r['total_s'] - r['detection_s'])} "
            f"in {sec(r['total_s'])})"
        )
    lines[-1] += "."
    lines += ["", "**Statements that cannot hold together.**", "", *_conflicts(facts, r), ""]
    return lines
