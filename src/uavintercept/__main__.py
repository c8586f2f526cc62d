"""``python -m uavintercept``: the command line."""

from uavintercept.cli import app

app(prog_name="uavintercept")
