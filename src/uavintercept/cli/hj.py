"""``uavintercept hj ...``: solve the 1v1 game by HJ reachability, plot it, cross-check it,
compare the defences on the study's Monte Carlo.

Needs the extra uavintercept[hj] (hj-reachability, jax); JAX is imported only inside the
commands that solve, and nothing heavy is imported to answer --help.
"""

import math
from pathlib import Path
from typing import Annotated

import typer

from uavintercept.cli import app, light_app
from uavintercept.cli.errors import out, user_errors
from uavintercept.defaults import DEFAULT_SCENARIO

# the solve's defaults (``hj.spec``: DEFAULT_HORIZON_S, DEFAULT_SHAPE, DEFAULT_BOX_KM,
# DEFAULT_ACCURACY; tests/test_hj.py checks that they agree), here so --help stays light
HORIZON_S, GRID, BOX_KM, ACCURACY = 60.0, "61,61,36", 10.0, "high"

hj_app = light_app(
    help="Optimal 1v1 play from Hamilton-Jacobi reachability (extra hj): solve, plot, "
    "cross-check, compare the defences."
)
app.add_typer(hj_app, name="hj")

Scenario_ = Annotated[str, typer.Argument(help="preset name or TOML file (its kinematics)")]
Horizon = Annotated[float, typer.Option("--horizon", help="horizon T of the tube, s")]
GridOpt = Annotated[str, typer.Option("--grid", help="nodes along x, y and psi: NX,NY,NPSI")]
Box = Annotated[float, typer.Option("--box", help="half-width of the relative-position box, km")]
Accuracy = Annotated[
    str, typer.Option("--accuracy", help="hj_reachability accuracy: low, medium, high, very_high")
]
Sets = Annotated[
    list[str] | None,
    typer.Option("--set", help="scenario change KEY=VALUE (dotted key), e.g. "
                 "defenders.max_turn_rate_deg_s=25; repeatable"),
]  # fmt: skip


def _spec(scenario: str, sets, horizon: float, grid: str, box: float, accuracy: str):
    """The scenario (with ``--set`` changes) and the SolveSpec of its kinematics."""
    from uavintercept.hj.spec import GridSpec, Kinematics, SolveSpec

    sc = _scenario(scenario, sets or [])
    return sc, SolveSpec(
        Kinematics.from_scenario(sc), horizon, GridSpec(_shape(grid), box), accuracy
    )


def _scenario(name: str, sets: list[str]):
    import tomllib

    from uavintercept.config.loading import load_scenario
    from uavintercept.config.scenario import ScenarioError

    sc = load_scenario(name)
    changes = {}
    for item in sets:
        key, eq, text = item.partition("=")
        if not eq or not key:
            raise ScenarioError(f"--set: expected KEY=VALUE (got {item!r})")
        try:
            changes[key] = tomllib.loads(f"v = {text}")["v"]
        except tomllib.TOMLDecodeError:
            changes[key] = text
    try:
        return sc.replace(**changes) if changes else sc
    except ScenarioError as e:  # the field, the value and what is allowed, named by --set
        raise ScenarioError(f"--set: {e}") from None
    except (KeyError, TypeError):
        raise ScenarioError(f"--set: no such scenario field among {sorted(changes)}") from None


def _shape(grid: str) -> tuple[int, int, int]:
    from uavintercept.config.scenario import ScenarioError

    try:
        shape = tuple(int(v) for v in grid.split(","))
    except ValueError:
        shape = ()
    if len(shape) != 3:
        raise ScenarioError(f"--grid: three integers NX,NY,NPSI (got {grid!r})")
    return shape  # type: ignore[return-value]


def _table(spec, refresh: bool = False):
    """The cached table, or solved now (saying so on standard error)."""
    from uavintercept.cli.display import err_console
    from uavintercept.hj import cache

    table = None if refresh else cache.load(spec)
    if table is None:
        g = spec.grid
        err_console.print(
            f"solving {'x'.join(map(str, g.shape))} nodes, box +-{g.box_km:g} km, "
            f"T = {spec.horizon_s:g} s, accuracy {spec.accuracy} ...",
            highlight=False,
        )
        table, _ = cache.solve_cached(spec, refresh=True)
    return table


@hj_app.command("solve")
@user_errors
def hj_solve(
    scenario: Scenario_ = DEFAULT_SCENARIO,
    horizon: Horizon = HORIZON_S,
    grid: GridOpt = GRID,
    box: Box = BOX_KM,
    accuracy: Accuracy = ACCURACY,
    refresh: Annotated[bool, typer.Option(help="solve again even if cached")] = False,
    sets: Sets = None,
) -> None:
    """Solve the capture set of the scenario's 1v1 game (cached on disk) and describe it."""
    from uavintercept.hj import cache
    from uavintercept.hj.slices import touches_box

    _, spec = _spec(scenario, sets, horizon, grid, box, accuracy)
    table, cached = cache.solve_cached(spec, refresh=refresh)
    k, g = spec.kinematics, spec.grid
    area, times = table.area_km2, table.times_s
    back = max(0, len(times) - 1 - round(10.0 / spec.slice_s))
    how = "cached (solved in" if cached else "solved in"
    la = table.load_average
    load = f"load average {la[0]:.1f} at the start, {la[1]:.1f} at the end, {table.cores} cores"
    out(
        f"kinematics: {k.describe()}\n"
        f"grid: {'x'.join(map(str, g.shape))} nodes, x and y in +-{g.box_km:g} km "
        f"({g.spacing[0]:.3g} km), psi every {360 / g.shape[2]:.3g} deg; "
        f"T = {spec.horizon_s:g} s; accuracy {spec.accuracy}\n"
        f"{how} {table.solve_s:.1f} s wall, {table.cpu_s:.1f} s CPU, {load}"
        f"{')' if cached else ''}\n"
        f"capture set (psi-averaged area): {area[-1]:.2f} km^2 at T, "
        f"{area[back]:.2f} km^2 at {times[back]:g} s\n"
        f"file: {cache.table_path(spec, table.versions)}\n"
    )
    if touches_box(table):
        out("warning: the capture set reaches the box's edge; solve again with a larger --box\n")


@hj_app.command("plot")
@user_errors
def hj_plot(
    scenario: Scenario_ = DEFAULT_SCENARIO,
    out_path: Annotated[Path, typer.Option("--out", help="PNG file to write")] = Path(
        "hj-slices.png"
    ),
    horizon: Horizon = HORIZON_S,
    grid: GridOpt = GRID,
    box: Box = BOX_KM,
    accuracy: Accuracy = ACCURACY,
    psi: Annotated[str, typer.Option(help="relative headings of the slices, deg")] = (
        "0,45,90,135,180,-90"
    ),
    extent: Annotated[float | None, typer.Option(help="half-width plotted, km")] = None,
    sets: Sets = None,
    compare: Annotated[
        list[str] | None,
        typer.Option(help="a further row: the same scenario with KEY=VALUE[;KEY=VALUE]"),
    ] = None,
) -> None:
    """Draw capture-set slices at fixed relative headings, boundary marked (solves if needed)."""
    from uavintercept.config.scenario import ScenarioError
    from uavintercept.hj.slices import plot_slices

    try:
        angles = tuple(float(v) for v in psi.split(","))
    except ValueError:
        raise ScenarioError(f"--psi: comma-separated degrees (got {psi!r})") from None
    rows = []
    for extra in [None, *(compare or [])]:
        more = [] if extra is None else extra.split(";")
        _, spec = _spec(scenario, [*(sets or []), *more], horizon, grid, box, accuracy)
        rows.append((_label(spec.kinematics), _table(spec)))
    path = plot_slices(rows, out_path, psi_deg=angles, extent_km=extent)
    out(f"wrote {path}\n")


def _label(k) -> str:
    return (
        f"defender {k.defender_speed_km_s:g} km/s, {k.defender_turn_rate_deg_s:g} deg/s\n"
        f"attacker {k.attacker_speed_km_s:g} km/s, {k.attacker_turn_rate_deg_s:g} deg/s"
    )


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
    worst = 100.0
    out(
        "grid        res_km  states  clear_in  clear_out  agree_%  escaped_in  captured_out  "
        "near0  near0_agree\n"
    )
    for g in grid or [GRID]:
        sc, spec = _spec(scenario, sets, horizon, g, box, accuracy)
        table = _table(spec)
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
    episodes: Annotated[int, typer.Option(min=1, help="episodes of each pairing")] = 660,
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
    from uavintercept.config.loading import load_scenario
    from uavintercept.config.scenario import ScenarioError
    from uavintercept.hj.compare import compare
    from uavintercept.strategies import strategy_info

    sc = load_scenario(scenario)
    sides = {"defenders": tuple(defenders.split(",")), "attackers": tuple(attackers.split(","))}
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
