"""What ``docs/swarms.md`` concludes from its figures (``swarm_report``): which method breaches
least in each layout (:func:`verdict`) and why (:func:`why`), each statement made only where
the figures bear it out.
"""

from __future__ import annotations

METHODS = ("roles", "nearest", "hungarian", "matching")


def figure(x, digits: int = 2) -> str:
    """A figure with ``digits`` decimals, or a dash for none."""
    return "—" if x is None else f"{x:.{digits}f}"


def verdict(facts: dict) -> list[str]:
    """Which method breaches least in each layout and against each attacker, said from the
    figures (a difference inside both intervals is called a tie)."""
    out = []
    for name in facts:
        for attacker, cells in facts[name].items():
            best = min(METHODS, key=lambda m: (cells[m]["breached_mean"], METHODS.index(m)))
            b = cells[best]
            tied = [
                m
                for m in METHODS
                if m != best and cells[m]["breached_ci95"][0] <= b["breached_ci95"][1]
            ]
            worst = max(METHODS, key=lambda m: cells[m]["breached_mean"])
            text = (
                f"- `{name}` against `{attacker}`: `{best}` breaches least "
                f"({figure(b['breached_mean'])} of {b['attackers']})"
            )
            if tied:
                text += ", within the intervals of " + ", ".join(f"`{m}`" for m in tied)
            else:
                text += ", clearly ahead of every other method"
            text += f"; `{worst}` most ({figure(cells[worst]['breached_mean'])})."
            out.append(text)
    return out


def _span(values) -> str:
    lo, hi = min(values), max(values)
    return f"{lo:.0%}" if f"{lo:.0%}" == f"{hi:.0%}" else f"{lo:.0%}–{hi:.0%}"


def why(facts: dict) -> list[str]:
    """What the figures say of the reasons, each statement made only where the figures
    bear it out (the page is regenerated, so a sentence that stops being true goes)."""
    cells = [c for name in facts for c in facts[name].values()]
    alone = {m: [c[m]["alone"] for c in cells] for m in METHODS}
    out = []
    if min(alone["matching"]) > max(alone["hungarian"]):
        out.append(
            "- **`matching` gives attackers up.** It assigns a defender only where the "
            "prediction of 11.2 says it arrives first, and sends the others to the attackers "
            "they dominate: an attacker no one is predicted to stop gets no defender. A "
            f"tracked attacker is alone in {_span(alone['matching'])} of its steps under "
            f"`matching`, against {_span(alone['hungarian'])} under `hungarian`, whose rounds "
            "give every attacker a defender before any gets a second."
        )
    over = [
        (name, a)
        for name in facts
        for a, c in facts[name].items()
        if c["matching"]["predicted_max"] > c["matching"]["captured_mean"] + 0.5
    ]
    under = [
        (name, a)
        for name in facts
        for a, c in facts[name].items()
        if c["matching"]["predicted_max"] < c["matching"]["captured_mean"] - 0.5
    ]
    if over or under:
        text = "- **The prediction is a prediction.** Straight flight, one turn and no evasion"
        text += " (11.2) misjudge who stops whom under turn limits:"
        if over:
            text += " the matching's largest predicted number stopped is above the number "
            text += "captured in " + ", ".join(f"`{n}` against `{a}`" for n, a in over)
        if over and under:
            text += ";"
        if under:
            text += " it is below it in " + ", ".join(f"`{n}` against `{a}`" for n, a in under)
            text += " (the Voronoi roles capture attackers the prediction gives up)"
        out.append(text + ".")
    far = [
        name
        for name in facts
        for a, c in facts[name].items()
        if a == "vo-evasion"
        and c["hungarian"]["median_interception_s"] is not None
        and c["nearest"]["median_interception_s"] is not None
        and c["hungarian"]["median_interception_s"] > c["nearest"]["median_interception_s"]
        and c["nearest"]["breached_ci95"][1] < c["hungarian"]["breached_ci95"][0]
    ]
    if far:
        out.append(
            "- **Few defenders: travel decides.** In "
            + ", ".join(f"`{n}`" for n in far)
            + " `nearest` breaches fewer than `hungarian` and captures sooner (median T). "
            "The figures show the effect, not its cause; the likely one is that each round "
            "of least total time gives every attacker a defender, so some cross the field to "
            "reach theirs, and with one or two defenders per attacker the time lost crossing "
            "is the margin the attackers need, where `nearest` keeps every defender on the "
            "attacker closest to it."
        )
    roles_first = [
        name
        for name in facts
        if all(
            c["roles"]["breached_ci95"][0] <= min(c[m]["breached_mean"] for m in METHODS)
            for c in facts[name].values()
        )
    ]
    if roles_first:
        paired = [c["roles"]["paired"] for n in roles_first for c in facts[n].values()]
        out.append(
            "- **Twice as many defenders: the roles hold.** In "
            + ", ".join(f"`{n}`" for n in roles_first)
            + " the roles of 10.1 breach least, or within the interval of the least: they "
            "give each attacker a hunter at its first detection and a guard (2.4, 2.6) "
            f"(two or more defenders on a tracked attacker in {_span(paired)} of its steps), "
            "without a prediction that could give one up."
        )
    return out
