"""Template of the batch runner of one strategy kernel (``compile.runner``).

A kernel strategy's decision over a batch: the same kernel, in the same order of episodes,
as the fused driver plays it one episode at a time. It is called from Python only: no C
entry point (``no_cfunc_wrapper``).
"""

from uavintercept.compile.jit import njit
from uavintercept.compile.slots import decide  # slot: the strategy's kernel


@njit(nogil=True, no_cfunc_wrapper=True)
def run_batch(game, view, memory, options, scratch, heading):
    """``decide(b, ...)`` for every running episode ``b`` of ``view``: headings written into
    ``heading`` (B, count) rad, ``memory`` updated in place."""
    for b in range(heading.shape[0]):
        if not view.done[b]:
            decide(b, game, view, memory, options, scratch, heading)
