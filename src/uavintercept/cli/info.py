"""``uavintercept strategies`` and ``uavintercept version``."""

from uavintercept.cli import app


@app.command()
def strategies() -> None:
    """List the strategies: built in, and from installed plug-ins, one line each."""
    from rich.markup import escape
    from rich.table import Table

    from uavintercept.cli.display import console
    from uavintercept.strategies import known_strategies

    t = Table(show_header=True, header_style="bold")
    for col in ("name", "team", "from", "what it does"):
        t.add_column(col)
    table = known_strategies()
    for name, info in sorted(table.items(), key=lambda kv: (kv[1].team, kv[0])):
        # (as text, not markup: 'pip install "uavintercept[hj]"' keeps its [hj])
        t.add_row(*(escape(c) for c in (name, info.team, info.origin, info.summary)))
    console.print(t)


@app.command()
def version() -> None:
    """Print the package version."""
    from uavintercept.version import __version__

    print(f"uavintercept {__version__}")
