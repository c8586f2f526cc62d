"""Seconds spent compiling, from Numba's event API (``numba.core.event``)."""

from __future__ import annotations

import threading
import time


class CompileClock:
    """Seconds spent compiling (Numba's outermost compilations) while the clock is on::

    with CompileClock() as clock:
        ...
    clock.seconds
    """

    def __init__(self) -> None:
        self.seconds = 0.0
        self._depth = threading.local()
        self._listener = None

    def __enter__(self) -> CompileClock:
        from numba.core import event

        clock = self

        class Listener(event.Listener):
            def on_start(self, ev) -> None:
                depth = getattr(clock._depth, "n", 0)
                if depth == 0:
                    clock._depth.start = time.perf_counter()
                clock._depth.n = depth + 1

            def on_end(self, ev) -> None:
                clock._depth.n -= 1
                if clock._depth.n == 0:
                    clock.seconds += time.perf_counter() - clock._depth.start

        self._listener = Listener()
        event.register("numba:compile", self._listener)
        return self

    def __exit__(self, *exc) -> None:
        from numba.core import event

        event.unregister("numba:compile", self._listener)
