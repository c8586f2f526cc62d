"""The first draws of every episode's generator, for a whole batch at once (Numba).

Episode k draws from ``default_rng(SeedSequence([seed, k]))``: NumPy's ``SeedSequence``
hashes the entropy words into a pool of four 32-bit words, ``PCG64`` is seeded from the
pool's first four 64-bit outputs, and ``Generator.random`` turns each 64-bit output x into
(x >> 11) 2^-53. Making those objects costs some 10 us an episode in Python (7 ms of a
660-episode run); :func:`first_uniforms` follows the same arithmetic for every episode of a
batch in one call, and equals ``.random(count)`` bit for bit (``tests/test_initial.py``).

All arithmetic is on unsigned 64-bit integers: 32-bit words are kept masked, and a 128-bit
PCG state is a (high, low) pair.
"""

from __future__ import annotations

import numpy as np
from numba import njit

U32 = np.uint64(0xFFFFFFFF)
INIT_A = np.uint64(0x43B0D7E5)  # SeedSequence's hash constants
MULT_A = np.uint64(0x931E8875)
INIT_B = np.uint64(0x8B51F9DD)
MULT_B = np.uint64(0x58F38DED)
MIX_MULT_L = np.uint64(0xCA01F9DD)
MIX_MULT_R = np.uint64(0x4973F715)
XSHIFT = np.uint64(16)
POOL_SIZE = 4
PCG_MULT_HI = np.uint64(2549297995355413924)  # PCG64's 128-bit multiplier
PCG_MULT_LO = np.uint64(4865540595714422341)
ONE = np.uint64(1)
S11 = np.uint64(11)
S32 = np.uint64(32)
S58 = np.uint64(58)
S63 = np.uint64(63)
S64 = np.uint64(64)
TO_UNIT = 1.0 / 9007199254740992.0  # 2^-53


def int_words(n: int) -> np.ndarray:
    """A non-negative int as SeedSequence's entropy words: 32-bit, least significant first."""
    if n < 0:
        raise ValueError(f"seed = {n}: must be a non-negative integer")
    out = [n & 0xFFFFFFFF]
    n >>= 32
    while n:
        out.append(n & 0xFFFFFFFF)
        n >>= 32
    return np.array(out, np.uint64)


@njit(cache=True)
def _hashmix(value, hash_const):
    """SeedSequence's hashmix: (mixed value, next hash constant), 32-bit words."""
    value ^= hash_const
    hash_const = (hash_const * MULT_A) & U32
    value = (value * hash_const) & U32
    value ^= value >> XSHIFT
    return value, hash_const


@njit(cache=True)
def _mix(x, y):
    result = (MIX_MULT_L * x - MIX_MULT_R * y) & U32
    return result ^ (result >> XSHIFT)


@njit(cache=True)
def _pool(entropy: np.ndarray, pool: np.ndarray) -> None:
    """SeedSequence's mix_entropy: the (4,) pool of the entropy words."""
    h = INIT_A
    for i in range(POOL_SIZE):
        word = entropy[i] if i < entropy.shape[0] else np.uint64(0)
        pool[i], h = _hashmix(word, h)
    for src in range(POOL_SIZE):
        for dst in range(POOL_SIZE):
            if src != dst:
                mixed, h = _hashmix(pool[src], h)
                pool[dst] = _mix(pool[dst], mixed)
    for src in range(POOL_SIZE, entropy.shape[0]):
        for dst in range(POOL_SIZE):
            mixed, h = _hashmix(entropy[src], h)
            pool[dst] = _mix(pool[dst], mixed)


@njit(cache=True)
def _mul_hi(a, b):
    """The high 64 bits of the 128-bit product a b."""
    a0, a1 = a & U32, a >> S32
    b0, b1 = b & U32, b >> S32
    t = a0 * b0
    k = t >> S32
    t = a1 * b0 + k
    w1, w2 = t & U32, t >> S32
    t = a0 * b1 + w1
    return a1 * b1 + w2 + (t >> S32)


@njit(cache=True)
def _step(hi, lo, inc_hi, inc_lo):
    """One PCG64 step: state * multiplier + increment, mod 2^128."""
    new_hi = _mul_hi(lo, PCG_MULT_LO) + lo * PCG_MULT_HI + hi * PCG_MULT_LO
    new_lo = lo * PCG_MULT_LO
    out_lo = new_lo + inc_lo
    carry = ONE if out_lo < new_lo else np.uint64(0)
    return new_hi + inc_hi + carry, out_lo


@njit(cache=True)
def first_uniforms(seed_words: np.ndarray, episodes: np.ndarray, count: int) -> np.ndarray:
    """``default_rng(SeedSequence([seed, k])).random(count)`` for every episode k.

    Args:
        seed_words: the seed as ``int_words`` gives it (uint64 holding 32-bit words).
        episodes: (B,) int64 episode indices k >= 0.
        count: draws per episode.

    Returns:
        (B, count) float64 in [0, 1).
    """
    B = episodes.shape[0]
    n_seed = seed_words.shape[0]
    out = np.empty((B, count))
    entropy = np.empty(n_seed + 2, np.uint64)
    entropy[:n_seed] = seed_words
    pool = np.empty(POOL_SIZE, np.uint64)
    words = np.empty(8, np.uint64)
    for b in range(B):
        k = np.uint64(episodes[b])
        n = n_seed + 1
        entropy[n_seed] = k & U32
        if k >> S32:
            entropy[n_seed + 1] = k >> S32
            n += 1
        _pool(entropy[:n], pool)
        h = INIT_B  # SeedSequence.generate_state(4, uint64): eight 32-bit words
        for i in range(8):
            v = pool[i % POOL_SIZE] ^ h
            h = (h * MULT_B) & U32
            v = (v * h) & U32
            words[i] = v ^ (v >> XSHIFT)
        seed_hi = words[0] | (words[1] << S32)  # PCG64: state from words 0-1, stream 2-3
        seed_lo = words[2] | (words[3] << S32)
        seq_hi = words[4] | (words[5] << S32)
        seq_lo = words[6] | (words[7] << S32)
        inc_hi = (seq_hi << ONE) | (seq_lo >> S63)
        inc_lo = (seq_lo << ONE) | ONE
        hi, lo = _step(np.uint64(0), np.uint64(0), inc_hi, inc_lo)
        lo_sum = lo + seed_lo
        hi = hi + seed_hi + (ONE if lo_sum < lo else np.uint64(0))
        hi, lo = _step(hi, lo_sum, inc_hi, inc_lo)
        for j in range(count):
            hi, lo = _step(hi, lo, inc_hi, inc_lo)
            x = hi ^ lo  # XSL-RR output
            rot = hi >> S58
            x = (x >> rot) | (x << ((S64 - rot) & S63))
            out[b, j] = np.float64(x >> S11) * TO_UNIT
    return out
