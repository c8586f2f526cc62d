"""The command line's entry point: ``uavintercept`` and ``python -m uavintercept``."""

import gc

# A command imports NumPy, Numba and pandas: about a million objects that live as long as
# the process. With the default thresholds the garbage collector would scan them again and
# again while they are imported (some 0.2 s of a short command). The command line's process
# collects its youngest generation every 50,000 allocations instead of every 700, so that
# long-lived imports are rarely rescanned; what a command allocates is still collected.
GC_THRESHOLDS = (50_000, 20, 100)


def main() -> None:
    """Run the command line (``uavintercept.cli``)."""
    gc.set_threshold(*GC_THRESHOLDS)
    from uavintercept.cli import app

    try:
        app(prog_name="uavintercept")
    finally:
        # At exit the interpreter collects every generation before it tears the modules
        # down: after a first compilation, a scan of Numba's millions of objects (see
        # docs/performance.md). Frozen objects are left out of that scan (the
        # memory is the operating system's to take back either way).
        gc.freeze()


if __name__ == "__main__":
    main()
