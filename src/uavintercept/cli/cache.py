"""``uavintercept cache ...``: where compiled code is kept, compile it ahead of time, clear it."""

from typing import Annotated

import typer

from uavintercept.cli import app, light_app
from uavintercept.cli.errors import user_errors
from uavintercept.defaults import DEFAULT_SCENARIO

cache_app = light_app(help="Compiled code: where it is, compile it ahead of time, clear it.")
app.add_typer(cache_app, name="cache")


def _size(path) -> tuple[int, int]:
    files = [p for p in path.rglob("*") if p.is_file()] if path.exists() else []
    return len(files), sum(p.stat().st_size for p in files)


@cache_app.command("info")
def cache_info() -> None:
    """Print where compiled kernels and drivers are kept, and how much is there."""
    from uavintercept.cache_paths import cache_dir, compiled_dir, compiled_root

    root = cache_dir()
    n, size = _size(compiled_root())
    print(f"cache directory: {root} (UAVINTERCEPT_CACHE_DIR overrides it)")
    print(f"this installation's compiled code: {compiled_dir()}")
    print(f"compiled code of every installation: {n} files, {size / 1e6:.1f} MB")


@cache_app.command("clear")
def cache_clear() -> None:
    """Remove all compiled code (the next run compiles afresh)."""
    import shutil

    from uavintercept.cache_paths import compiled_root

    target = compiled_root()
    n, size = _size(target)
    shutil.rmtree(target, ignore_errors=True)
    print(f"removed {n} files ({size / 1e6:.1f} MB) from {target}")


@cache_app.command("warmup")
@user_errors
def cache_warmup(
    scenarios: Annotated[
        list[str] | None, typer.Argument(help="presets or TOML files (default: seed-fig8)")
    ] = None,
) -> None:
    """Compile what runs of these scenarios need, ahead of time (for clusters and CI)."""
    import time

    from uavintercept.config.loading import load_scenario
    from uavintercept.game.simulate import simulate

    for name in scenarios or [DEFAULT_SCENARIO]:
        sc = load_scenario(name)
        started = time.perf_counter()
        simulate(sc.replace(t_max_s=min(sc.t_max_s, 10 * sc.dt_s)), episodes=1, record=1)
        print(
            f"{name}: {sc.defenders.strategy} against {sc.attackers.strategy} compiled "
            f"in {time.perf_counter() - started:.1f} s"
        )
