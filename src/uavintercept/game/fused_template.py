"""Template of the fused driver: the whole game step in one kernel, whole episodes per thread.

``game.compose.fused_driver`` writes this file out with the slot import replaced by the
two strategy kernels of a pairing, and Numba compiles that copy (cached under a key of the
sources, ``uavintercept.jit``). :func:`play_batch` plays running episodes of a batch for a
window of steps. Each step of episode ``b`` is the step of ``game.loop`` for row ``b``, in
the same order and with the same per-episode functions: sense (``rules.sensing.tracks``),
the defenders' kernel, the attackers' kernel, both moves (``rules.motion``) and the events
(``rules.capture.resolve``). So the numbers are the loop's, bit for bit
(``tests/test_fused.py``); what changes is that an episode runs to its end on one thread
with its data in cache, with no Python and no parallel region per step.

The kernel is serial and releases the GIL (``nogil``): ``game.fused.play`` calls it from as
many Python threads as Numba is set to use, the batch cut into one contiguous segment per
thread; each call takes the next unplayed episode from the front of its own segment, then
from the back of the others (``game.atomic``), until none is left, so long and short
episodes balance. The state, tracks, knowledge, log and detections are the batch's arrays,
updated in place (each episode's rows belong to the thread that took it); each thread's
wishes, moved teams, heading memos, resolution scratch and strategy scratch are its own
(``bufs`` and the sides' scratch), allocated by the caller, so the kernel allocates nothing
and is compiled without reference counting (``_nrt=False``): with reference counting,
every array passed in the step loop cost an atomic increment and decrement of its count per
step, and the threads' atomics on the same counts slowed each other down. Nothing calls the
kernel from C, so it has no C entry point (``no_cfunc_wrapper``: Numba would otherwise build
one more wrapper over all its arguments, LLVM work on every first compilation).
"""

from numba import njit

from uavintercept.game.atomic import claim_back, claim_front
from uavintercept.game.slots import decide_attackers, decide_defenders  # slot: the kernels
from uavintercept.rules.capture.resolve import resolve_episode
from uavintercept.rules.motion import move_episode
from uavintercept.rules.sensing.tracks import sense_episode


@njit(cache=True, nogil=True, _nrt=False, no_cfunc_wrapper=True)
def play_batch(
    first_step, stop_step, segment, ranges, played, game, state, tracks, know, log, seen,
    d_side, a_side, bufs,
):  # fmt: skip
    """Play steps ``first_step`` .. ``stop_step - 1`` of the episodes this call takes, in place.

    Episodes are shared out between concurrent calls in T contiguous segments, packed in
    ``ranges`` ((T,) int64, ``game.atomic.pack_ranges``) and shared by the calls. A call
    takes the episodes of segment ``segment`` from the front, one at a time
    (``claim_front``), then helps with each other segment in turn from its back
    (``claim_back``). ``played`` (B,) int64 is incremented by the steps each taken episode
    plays.

    Args:
        game: GameParams; state: GameState; tracks: TrackState; know: AttackerKnowledge;
            log: EventLog; seen: Detections (the last step's; an ended episode's are zeros).
        d_side, a_side: each team's (view, memory, options, scratch): the view over the
            batch's arrays and this thread's heading memos, the strategy's memory and
            constants, and this thread's scratch of the strategy.
        bufs: this thread's (wish_d (B, N), wish_a (B, M), moved_d, moved_a (TeamState),
            memos (HeadingMemos), resolve scratch (ResolveScratch)).
    """
    d_view, d_memory, d_options, d_scratch = d_side
    a_view, a_memory, a_options, a_scratch = a_side
    wish_d, wish_a, moved_d, moved_a, memos, resolve_scratch = bufs
    d, a = state.defenders, state.attackers
    N = d.heading.shape[1]
    M = a.heading.shape[1]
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
            for i in range(N):  # an ended episode senses nothing (the loop's zeros)
                for j in range(M):
                    seen.by_defenders[b, i, j] = False
                    seen.by_attackers[b, j, i] = False
            if state.done[b]:
                break
            # 1. sense
            sense_episode(b, game, state, memos, seen, tracks, know)
            # 2. decide: each team's kernel, from the state at t (unwritten wishes: hold on)
            for i in range(N):
                wish_d[b, i] = d.heading[b, i]
            for j in range(M):
                wish_a[b, j] = a.heading[b, j]
            decide_defenders(b, game, d_view, d_memory, d_options, d_scratch, wish_d)
            decide_attackers(b, game, a_view, a_memory, a_options, a_scratch, wish_a)
            # 3. move both teams
            move_episode(b, game, d, game.defenders, wish_d, moved_d, memos.defenders)
            move_episode(b, game, a, game.attackers, wish_a, moved_a, memos.attackers)
            # 4. events: the state at t + dt, written in place
            last = step + 1 >= game.steps
            resolve_episode(
                b, game, state, moved_d, moved_a, seen.by_defenders, log, state, last,
                resolve_scratch,
            )  # fmt: skip
            played[b] += 1
