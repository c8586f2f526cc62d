"""``uavintercept hj crosscheck`` and ``hj compare``: optimal play in the simulator against
the sign of the value, and the hj defences beside the study's on its Monte Carlo."""

import math
from typing import Annotated

import typer

from uavintercept.cli.errors import out, user_errors
from uavintercept.cli.hj import (
    ACCURACY,
    BOX_KM,
    GRID,
    HORIZON_S,
    Accuracy,
    Box,
    Horizon,
    Scenario_,
    Sets,
    cached_table,
    hj_app,
    solve_spec,
)
from uavintercept.config.limits import MAX_EPISODES, MAX_HJ_SOLVES, MAX_PAIRINGS, check_seed
from uavintercept.defaults import DEFAULT_SCENARIO
from uavintercept.errors import ScenarioError


def _played(label: str, run, *args, **kwargs):
    """``run(*args, on_state=progress, **kwargs)`` with a progress bar on standard error."""
    from uavintercept.cli.display import LazyProgress

    progress = LazyProgress(label)
    try:
        return run(*args, on_state=progress, **kwargs)
    finally:
        progress.close()


@hj_app.command("crosscheck")
@user_errors
def hj_crosscheck(
    scenario: Scenario_ = DEFAULT_SCENARIO,
    horizon: Horizon = HORIZON_S,
    grid: Annotated[
        list[str] | None,
        typer.Option("--grid", help=f"NX,NY,NPSI; repeat to compare grids (default {GRID})"),
    ] = None,
    box: Box = BOX_KM,
    accuracy: Accuracy = ACCURACY,
    step: Annotated[float, typer.Option(help="spacing of the starts' x and y, km")] = 0.5,
    x_from: Annotated[float, typer.Option(help="starts' smallest x, km")] = -4.0,
    x_to: Annotated[float, typer.Option(help="starts' largest x, km")] = 10.0,
    y_to: Annotated[float, typer.Option(help="starts' largest y (from 0), km")] = 6.0,
    psi_count: Annotated[int, typer.Option(help="starts' relative headings")] = 8,
    heuristics: Annotated[
        bool, typer.Option(help="also play the heuristic strategies against hj-evasion/pursuit")
    ] = False,
    heuristics_band: Annotated[
        float, typer.Option(help="heuristics: only starts with |V| below this, km")
    ] = 2.0,
    min_agreement: Annotated[
        float, typer.Option(help="exit status 1 below this agreement, percent")
    ] = 97.0,
    sets: Sets = None,
) -> None:
    """Play hj-pursuit against hj-evasion from a grid of starts; print the agreement with V."""
    from uavintercept.hj.crosscheck import StartGrid, crosscheck, heuristic_pairs

    starts = StartGrid(step_km=step, x_km=(x_from, x_to), y_km=y_to, psi_count=psi_count)
    grids = grid or [GRID]
    if len(grids) > MAX_HJ_SOLVES:
        raise ScenarioError(f"--grid: at most {MAX_HJ_SOLVES}, each a solve (got {len(grids)})")
    if not 0 <= min_agreement <= 100:
        raise ScenarioError(f"--min-agreement: a percentage from 0 to 100 (got {min_agreement:g})")
    if not (math.isfinite(heuristics_band) and heuristics_band > 0):
        raise ScenarioError(
            f"--heuristics-band: must be a positive number of km (got {heuristics_band:g})"
        )
    specs = [(g, *solve_spec(scenario, sets, horizon, g, box, accuracy)) for g in grids]
    worst = 100.0
    out(
        "grid        res_km  states  clear_in  clear_out  agree_%  escaped_in  captured_out  "
        "near0  near0_agree\n"
    )
    for g, sc, spec in specs:  # (every grid checked before the first solve)
        table = cached_table(spec)
        a = _played(f"cross-check {g}", crosscheck, table, sc, starts)
        c, rate = a.counts(), 100 * a.rate()
        worst = min(worst, rate)
        out(
            f"{g:<11} {a.resolution_km:6.3f}  {c['states']:6d}  {c['clear_inside']:8d}  "
            f"{c['clear_outside']:9d}  {rate:7.2f}  {c['escaped_from_inside']:10d}  "
            f"{c['captured_from_outside']:12d}  {c['near_zero']:5d}  {c['near_zero_agree']:11d}\n"
        )
        bad = a.clear & ~a.agree
        for (x, y, p), v, cap in zip(a.states[bad], a.value[bad], a.captured[bad], strict=True):
            what = "captured" if cap else "escaped"
            out(f"  disagrees: x {x:g} km, y {y:g} km, psi {math.degrees(p):g} deg, V {v:.3f} km: "
                f"{what}\n")  # fmt: skip
    out(f"agreement: {worst:.2f}% of the clear states (|V| > grid resolution)\n")
    if heuristics:
        out(
            f"\nheuristics against the last grid's table, the clear starts with |V| < "
            f"{heuristics_band:g} km (captured: % of the starts played; optimal: 100 inside, "
            "0 outside):\n"
            "defenders        attacker        inside  captured_%  outside  captured_%\n"
        )
        for d, att in heuristic_pairs():
            row = f"{d:<16} {att:<15}"
            for where in ("inside", "outside"):
                a = _played(
                    f"{d} vs {att} ({where})", crosscheck, table, sc, starts,
                    defenders=d, attacker=att, only=where, band_km=heuristics_band,
                )  # fmt: skip
                pct = 100 * a.captured.mean() if len(a.value) else float("nan")
                row += f" {len(a.value):7d}  {pct:10.1f}"
            out(row + "\n")
    if worst < min_agreement:
        raise typer.Exit(1)


@hj_app.command("compare")
@user_errors
def hj_compare(
    scenario: Annotated[str, typer.Argument(help="preset name or TOML file")] = "seed-montecarlo",
    episodes: Annotated[
        int, typer.Option(min=1, max=MAX_EPISODES, help="episodes of each pairing")
    ] = 660,
    defenders: Annotated[
        str, typer.Option(help="defences, comma-separated")
    ] = "voronoi-defense,hj-voronoi,hj-pursuit,pure-pursuit",
    attackers: Annotated[
        str, typer.Option(help="attackers, comma-separated")
    ] = "direct,vo-evasion,hj-evasion",
    seed: Annotated[int | None, typer.Option(help="run seed (default: the scenario's)")] = None,
) -> None:
    """Play each defence against each attacker on the same episodes; print captures and holds.

    A hold is an episode in which a defender of an hj defence held a tracked attacker clearly
    inside its capture set (V below minus the grid's resolution; the episodes' column
    hj_first_inside_s). The hj strategies play the cached table for the scenario's kinematics.
    """
    from uavintercept.config import limits
    from uavintercept.config.loading import load_scenario
    from uavintercept.hj.compare import compare
    from uavintercept.strategies import strategy_info

    sc = load_scenario(scenario)
    if seed is not None:
        check_seed(seed, "--seed")
    sides = {"defenders": tuple(defenders.split(",")), "attackers": tuple(attackers.split(","))}
    pairings = len(sides["defenders"]) * len(sides["attackers"])
    if pairings > MAX_PAIRINGS:
        raise ScenarioError(
            f"--defenders, --attackers: {pairings} pairings; at most {MAX_PAIRINGS} "
            "(docs/model.md#limits)"
        )
    limits.warn_if_large(
        episodes=pairings * episodes,
        steps=sc.steps,
        agents=sc.defenders.count + sc.attackers.count,
        what="this comparison",
    )
    for team, names in sides.items():
        for name in names:
            try:
                strategy_info(name, team)
            except ScenarioError as err:
                message = str(err).removeprefix(f"{team}.strategy: ")
                raise ScenarioError(f"--{team}: {message}") from None
    out(
        f"{sc.name}: {episodes} episodes of each pairing\n"
        f"{'defenders':<16} {'attacker':<12} {'captured':<13}  {'breached':>8}  held  "
        "held_captured  captured_unheld  held_breached_after_s\n"
    )

    def row(c) -> None:
        pct = 100 * c.captured / c.episodes
        text = f"{c.defenders:<16} {c.attacker:<12} {c.captured:4d} ({pct:5.1f}%)  {c.breached:8d}"
        if c.held is not None:
            after = c.held_breach_after_s
            span = "-" if after is None else f"{after[0]:.1f}-{after[1]:.1f}"
            text += f"  {c.held:4d}  {c.held_captured:13d}  {c.captured_without_hold:15d}  {span}"
        out(text + "\n")

    compare(
        sc,
        episodes=episodes,
        defenders=sides["defenders"],
        attackers=sides["attackers"],
        seed=seed,
        on_cell=row,
    )
