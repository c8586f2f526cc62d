"""``uavintercept hj ...``: solve the 1v1 game by HJ reachability and plot it; the options
and the cached table the other ``hj`` commands share (``cli.hj_play``: cross-check, compare).

Needs the extra uavintercept[hj] (hj-reachability, jax); JAX is imported only inside the
commands that solve, and nothing heavy is imported to answer --help.
"""

import math
from pathlib import Path
from typing import Annotated

import typer

from uavintercept.cli import app, light_app
from uavintercept.cli.errors import out, user_errors
from uavintercept.config.limits import MAX_HJ_SLICES, MAX_HJ_SOLVES
from uavintercept.defaults import DEFAULT_SCENARIO
from uavintercept.errors import ScenarioError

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
    kinematics = Kinematics.from_scenario(sc)
    try:
        return sc, SolveSpec(kinematics, horizon, GridSpec(_shape(grid), box), accuracy)
    except ScenarioError as err:  # (named by the spec's fields: say the options)
        text = str(err)
        for field, option in SPEC_OPTIONS.items():
            if text.startswith(field):
                text = option + text[len(field) :]
                break
        raise ScenarioError(text) from None


SPEC_OPTIONS = {  # the SolveSpec's fields (its messages' first words), as options
    "grid: ": "--grid: ",
    "grid ": "--grid, --horizon: grid ",
    "horizon_s: ": "--horizon: ",
    "box_km: ": "--box: ",
    "accuracy: ": "--accuracy: ",
}


def _scenario(name: str, sets: list[str]):
    import tomllib

    from uavintercept.config.loading import load_scenario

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
    from uavintercept.hj.slices import plot_slices

    angles = _angles(psi)
    if extent is not None and not (math.isfinite(extent) and extent > 0):
        raise ScenarioError(f"--extent: must be a positive number of km (got {extent:g})")
    figure_path(out_path)
    extras = [None, *(compare or [])]
    if len(extras) > MAX_HJ_SOLVES:
        raise ScenarioError(
            f"--compare: at most {MAX_HJ_SOLVES - 1} further rows, each a solve (got "
            f"{len(extras) - 1})"
        )
    specs = []  # every row checked (its scenario, its changes, its grid) before any solve
    for extra in extras:
        more = [] if extra is None else [m for m in extra.split(";") if m.strip()]
        if extra is not None and not more:
            raise ScenarioError(f"--compare: expected KEY=VALUE[;KEY=VALUE] (got {extra!r})")
        try:
            _, spec = solve_spec(scenario, [*(sets or []), *more], horizon, grid, box, accuracy)
        except ScenarioError as err:
            if extra is None:
                raise
            raise ScenarioError(
                f"--compare {extra!r}: {str(err).removeprefix('--set: ')}"
            ) from None
        specs.append(spec)
    rows = [(_label(spec.kinematics), cached_table(spec)) for spec in specs]
    path = plot_slices(rows, out_path, psi_deg=angles, extent_km=extent)
    out(f"wrote {path}\n")


def _angles(psi: str) -> tuple[float, ...]:
    """``--psi``: comma-separated finite degrees, at most ``MAX_HJ_SLICES`` of them."""
    try:
        angles = tuple(float(v) for v in psi.split(","))
    except ValueError:
        raise ScenarioError(f"--psi: comma-separated degrees (got {psi!r})") from None
    if not all(math.isfinite(a) for a in angles):
        raise ScenarioError(f"--psi: finite degrees (got {psi!r})")
    if len(angles) > MAX_HJ_SLICES:
        raise ScenarioError(f"--psi: at most {MAX_HJ_SLICES} headings (got {len(angles)})")
    return angles


FIGURE_SUFFIXES = (".png", ".pdf", ".svg")


def figure_path(path: Path) -> None:
    """Refuse a figure path of the wrong kind before any work: a suffix matplotlib would not
    write, a directory, or a file where its parent directory should be."""
    if path.suffix.lower() not in FIGURE_SUFFIXES:
        raise ScenarioError(
            f"--out {path}: the figure must end in {', '.join(FIGURE_SUFFIXES)} "
            f"(got {path.suffix or 'no suffix'!r})"
        )
    if path.is_dir():
        raise ScenarioError(f"--out {path}: is a directory; give a file name ending in .png")
    blocker = next((p for p in path.parents if p.exists() and not p.is_dir()), None)
    if blocker is not None:
        raise ScenarioError(f"--out {path}: {blocker} is a file, not a directory")


def _label(k) -> str:
    return (
        f"defender {k.defender_speed_km_s:g} km/s, {k.defender_turn_rate_deg_s:g} deg/s\n"
        f"attacker {k.attacker_speed_km_s:g} km/s, {k.attacker_turn_rate_deg_s:g} deg/s"
    )
