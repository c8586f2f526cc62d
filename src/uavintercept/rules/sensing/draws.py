"""Counter-based random draws of the sensing step (SPEC 12.1): a pure function of the
episode's sensing key and the draw's coordinates (step, kind, observer, target).

Each episode has a 64-bit sensing key (``game.initial.EpisodeRngs.sense_keys``: the first
word of ``SeedSequence([seed, k, 1])``, a stream apart from the start draws). A draw is
the SplitMix64 finaliser [Steele, Lea and Flood, "Fast splittable pseudorandom number
generators", OOPSLA 2014] applied twice, to the key offset by the (step, kind) counter and
then to that hash mixed with the (observer, target) pair, and its top 53 bits make a
uniform in [0, 1). Nothing is stored or advanced: a draw does not depend on which other
draws were made, on the batch an episode plays in, on the chunking or on the thread, so
the Python loop and the fused driver draw the same numbers.
"""

from __future__ import annotations

import math

import numpy as np

from uavintercept.compile.jit import njit

MIX_1 = np.uint64(0xBF58476D1CE4E5B9)  # SplitMix64's finaliser constants
MIX_2 = np.uint64(0x94D049BB133111EB)
GOLDEN = np.uint64(0x9E3779B97F4A7C15)  # 2^64 / golden ratio, SplitMix64's increment
S3, S11, S27, S30, S31, S32 = (np.uint64(n) for n in (3, 11, 27, 30, 31, 32))
TO_UNIT = 1.0 / 9007199254740992.0  # 2^-53
KINDS = 8  # draw kinds per step (3 bits of the counter)

DETECT_BY_DEFENDERS = 0  # the kinds of draw
DETECT_BY_ATTACKERS = 1
NOISE_BY_DEFENDERS = 2  # (and 3: a measurement takes two uniforms)
NOISE_BY_ATTACKERS = 4  # (and 5)
LOSS = 6  # a message between defenders lost (SPEC 12.3): (sender, receiver)


@njit(cache=True)
def mix64(z: np.uint64) -> np.uint64:
    """SplitMix64's finaliser: a bijection of the uint64 ``z`` that mixes every bit."""
    z = (z ^ (z >> S30)) * MIX_1
    z = (z ^ (z >> S27)) * MIX_2
    return z ^ (z >> S31)


@njit(cache=True)
def counter_uniform(key: np.uint64, step: int, kind: int, i: int, j: int) -> float:
    """The uniform in [0, 1) of draw ``kind`` (0 .. KINDS - 1) for the pair (observer ``i``,
    target ``j``, each < 2^32) at step ``step`` (>= 0) of the stream ``key`` (uint64)."""
    counter = (np.uint64(step) << S3) | np.uint64(kind)
    h = mix64(key + GOLDEN * (counter + np.uint64(1)))
    h = mix64((h ^ ((np.uint64(i) << S32) | np.uint64(j))) + GOLDEN)
    return float(h >> S11) * TO_UNIT


@njit(cache=True)
def counter_normals(key: np.uint64, step: int, kind: int, i: int, j: int) -> tuple[float, float]:
    """Two independent standard normals from the uniforms of kinds ``kind`` and
    ``kind + 1`` (Box-Muller: r = sqrt(-2 ln(1 - u1)), angle 2 pi u2)."""
    u1 = counter_uniform(key, step, kind, i, j)
    u2 = counter_uniform(key, step, kind + 1, i, j)
    r = math.sqrt(-2.0 * math.log(1.0 - u1))
    angle = 2.0 * math.pi * u2
    return r * math.cos(angle), r * math.sin(angle)


@njit(cache=True)
def step_index(t: float, dt: float) -> int:
    """The step number of time ``t`` (s) with time step ``dt`` (s): round(t / dt)."""
    return int(math.floor(t / dt + 0.5))
