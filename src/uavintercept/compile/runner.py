"""A strategy kernel (``StrategyKernel``) played over a batch of episodes, from Python.

The runner is the template ``runner_template.py`` composed with the kernel
(``compile.compose``); :class:`KernelRunner` finds it once and keeps the kernel's scratch
per batch size, so that a loop over the steps of one game builds neither again.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np

from uavintercept.compile.compose import compiled, compose

TEMPLATE = Path(__file__).resolve().parent / "runner_template.py"


def batch_runner(decide):
    """The batch runner's ``run_batch`` of one strategy kernel."""
    return compose(TEMPLATE, {"decide": decide}).run_batch


class KernelRunner:
    """A strategy kernel played over batches of one game.

    Args:
        kernel: the StrategyKernel (decide, options, scratch).
        game: the compiled scenario the kernel's options were made for.
    """

    def __init__(self, kernel, game) -> None:
        self.kernel, self.game = kernel, game
        self.run = batch_runner(kernel.decide)
        self.scratch: dict[int, object] = {}
        decide = kernel.decide.py_func
        self.what = f"kernel {decide.__module__}.{decide.__name__}"

    def decide(self, view, memory, heading: np.ndarray) -> None:
        """Overwrite ``heading`` (B, count) rad with the kernel's decisions for ``view``
        (episodes that have ended keep theirs); ``memory`` is updated in place."""
        B = heading.shape[0]
        if B not in self.scratch:
            self.scratch[B] = self.kernel.make_scratch(self.game, B)
        k, scratch = self.kernel, self.scratch[B]
        compiled(lambda: self.run(self.game, view, memory, k.options, scratch, heading), self.what)

    def act(self, view, memory) -> tuple[np.ndarray, object]:
        """The desired headings (B, count) rad for ``view`` (each agent's own heading where
        its episode has ended), and the memory (updated in place)."""
        heading = np.array(view.own.heading, dtype=np.float64, order="C", copy=True)
        self.decide(view, memory, heading)
        return heading, memory
