"""The command line: every command is a thin call into the library.

A user's mistake (a bad scenario, an unknown name, an unusable output directory) prints one
line ``error: ...`` and exits with status 2, never a traceback.
"""

from __future__ import annotations

import json
import sys
import time
from functools import wraps
from pathlib import Path
from typing import Annotated

import typer
from rich.console import Console
from rich.progress import BarColumn, Progress, TextColumn, TimeRemainingColumn
from rich.table import Table

from uavintercept import __version__
from uavintercept.api import simulate
from uavintercept.output import OutputError, write_run
from uavintercept.scenario import Scenario, ScenarioError, load_scenario, preset_names

app = typer.Typer(
    add_completion=False,
    no_args_is_help=False,
    help="UAV swarm active interception: simulate, sweep, reproduce.",
)
scenario_app = typer.Typer(help="Inspect, validate and describe scenarios.")
app.add_typer(scenario_app, name="scenario")
console = Console()
err_console = Console(stderr=True)
DEFAULT_SCENARIO = "seed-fig8"


def user_errors(func):
    """Turn a user's mistake into one clear line and exit status 2."""

    @wraps(func)
    def wrapper(*args, **kwargs):
        try:
            return func(*args, **kwargs)
        except (ScenarioError, OutputError) as err:
            err_console.print(f"[bold red]error:[/] {err}", highlight=False, soft_wrap=True)
            raise typer.Exit(2) from None

    return wrapper


class LazyProgress:
    """A progress bar that appears only once a run has lasted more than ``delay_s``."""

    def __init__(self, label: str, delay_s: float = 1.0):
        self.label, self.delay_s = label, delay_s
        self.start = time.perf_counter()
        self.bar: Progress | None = None
        self.task = None

    def __call__(self, done: int, total: int) -> None:
        if self.bar is None:
            if time.perf_counter() - self.start < self.delay_s:
                return
            self.bar = Progress(
                TextColumn("{task.description}"),
                BarColumn(),
                TextColumn("{task.percentage:>3.0f}%"),
                TimeRemainingColumn(),
                console=err_console,
                transient=True,
            )
            self.bar.start()
            self.task = self.bar.add_task(self.label, total=total)
        self.bar.update(self.task, completed=done, total=total)

    def close(self) -> None:
        if self.bar is not None:
            self.bar.stop()


def summary_table(summary: dict) -> Table:
    """A readable summary of a run."""
    t = Table(
        title=f"{summary['scenario_name']}: {summary['episodes']} episode(s), "
        f"seed {summary['seed']}",
        show_header=True,
        header_style="bold",
    )
    t.add_column("quantity")
    t.add_column("value", justify="right")
    for name, count in summary["outcomes"].items():
        t.add_row(name, f"{count} ({100 * count / summary['episodes']:.1f}%)")
    for key, label in (
        ("interception_time_s", "interception time (s)"),
        ("first_detection_by_defenders_s", "first detection by defenders (s)"),
        ("engagement_time_s", "engagement time (s)"),
        ("in_fan_time_s", "time in a defender fan (s)"),
        ("end_time_s", "episode end time (s)"),
    ):
        st = summary[key]
        if st.get("count"):
            value = (
                f"{st['median']:.2f}"
                if st["count"] == 1
                else f"median {st['median']:.2f} [{st['min']:.2f}, {st['max']:.2f}]"
            )
            t.add_row(label, value)
    t.add_row("wall time (s)", f"{summary['wall_s']:.2f}")
    return t


@app.command()
@user_errors
def run(
    scenario: Annotated[str, typer.Argument(help="preset name or TOML file")] = DEFAULT_SCENARIO,
    episodes: Annotated[int, typer.Option(min=1, help="number of episodes")] = 1,
    seed: Annotated[int | None, typer.Option(help="run seed (default: the scenario's)")] = None,
    attacker: Annotated[str | None, typer.Option(help="attacker strategy name")] = None,
    defenders: Annotated[str | None, typer.Option(help="defender strategy name")] = None,
    record: Annotated[int | None, typer.Option(help="episodes whose trajectories are kept")] = None,
    out: Annotated[Path | None, typer.Option(help="output directory")] = None,
) -> None:
    """Simulate a scenario and write its tables, summary, trajectories and snapshot."""
    sc = load_scenario(scenario)
    out = out or Path("results") / sc.name
    from uavintercept.output import check_output_dir

    check_output_dir(out)
    progress = LazyProgress(f"{sc.name}")
    try:
        results = simulate(
            sc,
            episodes=episodes,
            seed=seed,
            attacker=attacker,
            defenders=defenders,
            record=record,
            on_step=progress,
        )
    finally:
        progress.close()
    files = write_run(results, out)
    console.print(summary_table(results.summary()))
    console.print(
        f"wrote {len(files)} files to [bold]{out}[/]: " + ", ".join(p.name for p in files),
        highlight=False,
    )


@app.command()
@user_errors
def experiment(
    scenario: Annotated[str, typer.Argument(help="preset name or TOML file")],
    paired: Annotated[str, typer.Option(help="paired design")] = "evasion",
    episodes: Annotated[int | None, typer.Option(min=1, help="pairs (default: scenario)")] = None,
    seed: Annotated[int | None, typer.Option(help="design seed (default: scenario)")] = None,
    chunk_size: Annotated[int, typer.Option(min=1, help="episodes per chunk file")] = 66,
    out: Annotated[Path | None, typer.Option(help="experiment directory")] = None,
    force: Annotated[bool, typer.Option(help="start afresh over another experiment")] = False,
    attacker: Annotated[str | None, typer.Option(help="attacker strategy name")] = None,
    defenders: Annotated[str | None, typer.Option(help="defender strategy name")] = None,
) -> None:
    """Run (or resume) a paired Monte Carlo experiment, e.g. evasion on versus off."""
    from uavintercept.api import with_strategies
    from uavintercept.experiment import run_experiment

    sc = with_strategies(load_scenario(scenario), attacker, defenders)
    out = out or Path("results") / f"{sc.name}-{paired}"
    progress = LazyProgress(f"{sc.name} {paired}", delay_s=0.0)
    try:
        res = run_experiment(
            sc,
            out=out,
            paired=paired,
            episodes=episodes,
            seed=seed,
            chunk_size=chunk_size,
            force=force,
            on_chunk=progress,
        )
    finally:
        progress.close()
    console.print(paired_table(res.statistics))
    console.print(
        f"wrote {out}: episodes.parquet, pairs.parquet, statistics.json, chunks/", highlight=False
    )


def paired_table(st: dict) -> Table:
    """The paired statistics of SPEC 6(c)-4 as a table."""
    a, b = st["arms"]
    t = Table(title=f"{st['n_pairs']} pairs, {a} vs {b}", header_style="bold")
    t.add_column("quantity")
    t.add_column("value", justify="right")
    for arm in (a, b):
        t.add_row(
            f"capture / breach rate, {arm}",
            f"{st['capture_rate'][arm]:.1%} / {st['breach_rate'][arm]:.1%}",
        )
    t.add_row("pairs captured in both", str(st["n_both_captured"]))
    if st["n_both_captured"]:
        lo, hi = st["p_positive_wilson95"]
        t.add_row("P(dT > 0)", f"{st['p_positive']:.1%} [{lo:.1%}, {hi:.1%}]")
        t.add_row(
            "dT max / median / mean (s)", f"{st['max']:.2f} / {st['median']:.2f} / {st['mean']:.2f}"
        )
        t.add_row(
            "dT percentiles 5/50/92.4/95 (s)",
            " / ".join(f"{v:.2f}" for v in st["percentiles"].values()),
        )
        t.add_row("P(dT <= 5.84 s)", f"{st['p_le_5_84']:.1%}")
    return t


@app.command()
@user_errors
def reproduce(
    episodes: Annotated[int, typer.Option(min=1, help="pairs of the Monte Carlo")] = 330,
    out: Annotated[Path, typer.Option(help="report directory")] = Path("docs"),
    work: Annotated[Path, typer.Option(help="experiment tables")] = Path("results/reproduce"),
    variants: Annotated[str | None, typer.Option(help="comma-separated variant names")] = None,
    calibration_episodes: Annotated[int | None, typer.Option(min=1)] = None,
) -> None:
    """Reproduce the study: Fig. 8, the paired Monte Carlo, the calibration grid."""
    from uavintercept.reproduce import reproduce as run_reproduction

    names = [v.strip() for v in variants.split(",")] if variants else None
    report = run_reproduction(
        episodes=episodes,
        out=out,
        work=work,
        variants=names,
        calibration_episodes=calibration_episodes,
        on_progress=lambda msg: err_console.print(f"[dim]{msg}[/]"),
    )
    console.print(f"wrote [bold]{report}[/] and its figures", highlight=False)


@app.command()
@user_errors
def animate(
    results_dir: Annotated[Path, typer.Argument(help="a directory written by `run`")],
    episode: Annotated[int, typer.Option(help="recorded episode to render")] = 0,
    out: Annotated[Path, typer.Option(help="output .gif or .mp4")] = Path("episode.gif"),
    fps: Annotated[int, typer.Option(help="frames per second")] = 20,
    duration: Annotated[float | None, typer.Option(help="length of the clip, s")] = None,
    step_stride: Annotated[int | None, typer.Option(help="simulation steps per frame")] = None,
    dpi: Annotated[int, typer.Option(help="resolution")] = 100,
) -> None:
    """Render one recorded episode to a GIF or MP4, without a display."""
    from uavintercept.animation import animate as render

    progress = LazyProgress(f"rendering {out.name}", delay_s=0.0)
    try:
        path = render(
            results_dir,
            episode,
            out,
            fps=fps,
            duration_s=duration,
            step_stride=step_stride,
            dpi=dpi,
            on_frame=progress,
        )
    finally:
        progress.close()
    console.print(f"wrote [bold]{path}[/]", highlight=False)


@app.command()
def strategies() -> None:
    """List the registered strategies, one line each."""
    from uavintercept.strategies import REGISTRY

    t = Table(show_header=True, header_style="bold")
    for col in ("name", "team", "what it does"):
        t.add_column(col)
    for name, info in sorted(REGISTRY.items(), key=lambda kv: (kv[1].team, kv[0])):
        t.add_row(name, info.team, info.summary)
    console.print(t)


@app.command()
def version() -> None:
    """Print the package version."""
    console.print(f"uavintercept {__version__}")


@scenario_app.command("show")
@user_errors
def scenario_show(name: Annotated[str, typer.Argument(help="preset name or TOML file")]) -> None:
    """Print a scenario as TOML, every default filled in."""
    sys.stdout.write(load_scenario(name).to_toml())


@scenario_app.command("validate")
@user_errors
def scenario_validate(name: Annotated[str, typer.Argument(help="preset or TOML file")]) -> None:
    """Check a scenario; print 'ok' or the first problem."""
    sc = load_scenario(name)
    from uavintercept.strategies import build_strategy

    build_strategy(sc.defenders.strategy, "defenders", sc)
    build_strategy(sc.attackers.strategy, "attackers", sc)
    console.print(f"ok: {sc.name} ({name})", highlight=False)


@scenario_app.command("schema")
def scenario_schema(
    name: Annotated[str | None, typer.Argument(help="ignored; the schema is the same")] = None,
) -> None:
    """Print the JSON schema of scenario files."""
    sys.stdout.write(json.dumps(Scenario.model_json_schema(), indent=2) + "\n")


@scenario_app.command("list")
def scenario_list() -> None:
    """List the built-in presets."""
    for name in preset_names():
        console.print(name)


def main() -> None:  # pragma: no cover - console entry point
    app()
