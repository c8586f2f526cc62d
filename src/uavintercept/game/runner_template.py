"""Template of the batch runner of one strategy kernel (``game.compose.batch_runner``).

The Python loop (``game.loop``) calls a kernel strategy's ``act``, which plays its
per-episode kernel over the batch with this function: the same kernel, in the same order
of episodes, as the fused driver plays it one episode at a time. It is called from Python
only: no C entry point (``no_cfunc_wrapper``).
"""

from numba import njit

from uavintercept.game.slots import decide  # slot: the strategy's kernel


@njit(cache=True, nogil=True, no_cfunc_wrapper=True)
def run_batch(game, view, memory, options, scratch, heading):
    """``decide(b, ...)`` for every running episode ``b`` of ``view``: headings written into
    ``heading`` (B, count) rad, ``memory`` updated in place."""
    for b in range(heading.shape[0]):
        if not view.done[b]:
            decide(b, game, view, memory, options, scratch, heading)
