"""Template of the fused driver: whole episodes of the step of ``game.step``, in one kernel.

``game.fused`` composes this file with the two strategy kernels of a pairing
(``compile.compose``: the slot import is replaced by the kernels' imports), and Numba
compiles that copy, cached beside it. :func:`run_steps` plays running episodes of a batch
for a window of steps: each step of episode ``b`` is ``game.step``'s, the strategies'
kernels deciding between its stages, so the numbers are the Python loop's, bit for bit
(``tests/test_fused.py``); what changes is that an episode runs to its end on one thread
with its data in cache, with no Python and no parallel region per step.

The kernel is serial and releases the GIL (``nogil``): ``game.fused`` calls it from as
many Python threads as Numba is set to use, the batch cut into one contiguous segment per
thread; each call takes the next unplayed episode from the front of its own segment, then
from the back of the others (``game.atomic``), until none is left, so long and short
episodes balance. The world's state, tracks, knowledge, log and detections are the batch's
arrays, updated in place (each episode's rows belong to the thread that took it); each
thread's heading memos, step scratch and strategy scratch are its own, allocated by the
caller, so the kernel allocates nothing and is compiled without reference counting
(``_nrt=False``, ``compile.jit``): with it, every array of the step loop cost an atomic
increment and decrement of its count per step. Nothing calls the kernel from C, so it has no
C entry point (``no_cfunc_wrapper``).
"""

from uavintercept.compile.jit import njit
from uavintercept.compile.slots import decide_attackers, decide_defenders  # slot: the kernels
from uavintercept.game.atomic import claim_back, claim_front
from uavintercept.game.step import (
    after_decisions,
    attacker_view_of,
    before_decisions,
    defender_view_of,
    hold_headings,
)


@njit(nogil=True, _nrt=False, no_cfunc_wrapper=True)
def run_steps(first_step, stop_step, segment, ranges, steps_played, world, scratch, d_side, a_side):
    """Play steps ``first_step`` .. ``stop_step - 1`` of the episodes this call takes, in place.

    Episodes are shared out between concurrent calls in T contiguous segments, packed in
    ``ranges`` ((T,) int64, ``game.atomic.pack_ranges``) and shared by the calls. A call
    takes the episodes of segment ``segment`` from the front, one at a time
    (``claim_front``), then helps with each other segment in turn from its back
    (``claim_back``). ``steps_played`` (B,) int64 is incremented by the steps each taken
    episode plays.

    Args:
        world: the batch's World, with this thread's heading memos.
        scratch: this thread's StepScratch.
        d_side, a_side: each team's (memory, options, scratch): the strategy's memory and
            constants, and this thread's scratch of the strategy.
    """
    d_memory, d_options, d_scratch = d_side
    a_memory, a_options, a_scratch = a_side
    game, done = world.game, world.state.done
    d_view, a_view = defender_view_of(world), attacker_view_of(world)
    T = ranges.shape[0]
    s = segment
    while True:
        b = claim_front(ranges, s) if s == segment else claim_back(ranges, s)
        if b < 0:  # this segment is used up: go on with the next one
            s = (s + 1) % T
            if s == segment:
                break
            continue
        for step in range(first_step, stop_step):
            before_decisions(b, world)
            if done[b]:
                break
            hold_headings(b, world, scratch)
            decide_defenders(b, game, d_view, d_memory, d_options, d_scratch, scratch.wish_d)
            decide_attackers(b, game, a_view, a_memory, a_options, a_scratch, scratch.wish_a)
            after_decisions(b, world, scratch, step + 1 >= game.steps)
            steps_played[b] += 1
