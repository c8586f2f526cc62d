"""The command line's entry point: ``uavintercept`` and ``python -m uavintercept``."""

import gc


def main() -> None:
    """Run the command line (``uavintercept.cli.app``)."""
    # The command imports NumPy, Numba and pandas: about a million objects that live as long
    # as the process. The garbage collector would scan them again and again while they are
    # imported and while the command runs, about a tenth of a short command's time. So it
    # collects nothing during the imports, and what they made is frozen out of every later
    # collection (gc.freeze); what the command itself allocates is collected as usual.
    gc.disable()
    try:
        from uavintercept.cli.app import app
    finally:
        gc.freeze()
        gc.enable()
    app(prog_name="uavintercept")


if __name__ == "__main__":
    main()
