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
    from uavintercept.compile.cache import cache_dir, compiled_root, installation_dir, places

    n, size = _size(compiled_root())
    print(f"cache directory: {cache_dir()} (UAVINTERCEPT_CACHE_DIR overrides it)")
    print(f"this installation's drivers: {installation_dir()}")
    print(f"drivers of every installation: {n} files, {size / 1e6:.1f} MB")
    for where in places():
        n, size = _numba_files(where)
        print(f"the package's compiled functions: {where} ({n} files, {size / 1e6:.1f} MB)")


@cache_app.command("clear")
def cache_clear() -> None:
    """Remove all compiled code (the next run compiles afresh)."""
    import shutil

    from uavintercept.compile.cache import NUMBA_FILES, compiled_root, places

    n, size = 0, 0
    for where in places():  # (the package's functions, where Numba keeps them)
        count, nbytes = _numba_files(where)
        for pattern in NUMBA_FILES:
            for path in where.glob(pattern):
                path.unlink(missing_ok=True)
        n, size = n + count, size + nbytes
    target = compiled_root()
    count, nbytes = _size(target)
    shutil.rmtree(target, ignore_errors=True)
    print(f"removed {n + count} files ({(size + nbytes) / 1e6:.1f} MB) of compiled code")


def _numba_files(where) -> tuple[int, int]:
    from uavintercept.compile.cache import NUMBA_FILES

    files = [p for pattern in NUMBA_FILES for p in where.glob(pattern)]
    return len(files), sum(p.stat().st_size for p in files)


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
