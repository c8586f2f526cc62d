"""``uavintercept hj ...``: solve the 1v1 game by HJ reachability and plot it; the options
and the cached table the other ``hj`` commands share (``cli.hj_play``: cross-check, compare).

Needs the extra uavintercept[hj] (hj-reachability, jax); JAX is imported only inside the
commands that solve, and nothing heavy is imported to answer --help.
"""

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


def solve_spec(scenario: str, sets, horizon: float, grid: str, box: float, accuracy: str):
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


def _shape(grid: str) -> tuple[int, int, int]:
    from uavintercept.config.scenario import ScenarioError

    try:
        shape = tuple(int(v) for v in grid.split(","))
    except ValueError:
        shape = ()
    if len(shape) != 3:
        raise ScenarioError(f"--grid: three integers NX,NY,NPSI (got {grid!r})")
    return shape  # type: ignore[return-value]


def cached_table(spec, refresh: bool = False):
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

    _, spec = solve_spec(scenario, sets, horizon, grid, box, accuracy)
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
        _, spec = solve_spec(scenario, [*(sets or []), *more], horizon, grid, box, accuracy)
        rows.append((_label(spec.kinematics), cached_table(spec)))
    path = plot_slices(rows, out_path, psi_deg=angles, extent_km=extent)
    out(f"wrote {path}\n")


def _label(k) -> str:
    return (
        f"defender {k.defender_speed_km_s:g} km/s, {k.defender_turn_rate_deg_s:g} deg/s\n"
        f"attacker {k.attacker_speed_km_s:g} km/s, {k.attacker_turn_rate_deg_s:g} deg/s"
    )
