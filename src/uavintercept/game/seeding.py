"""The first draws of every episode's generator, for a whole batch at once (NumPy).

Episode k draws from ``default_rng(SeedSequence([seed, k]))``: NumPy's ``SeedSequence``
hashes the entropy words into a pool of four 32-bit words, ``PCG64`` is seeded from the
pool's first four 64-bit outputs, and ``Generator.random`` turns each 64-bit output x into
(x >> 11) 2^-53. Making those objects costs some 10 us an episode in Python (7 ms of a
660-episode run); :func:`first_uniforms` follows the same arithmetic on arrays, one element
per episode, and equals ``.random(count)`` bit for bit (``tests/test_initial.py``).

All arithmetic is on uint64 arrays, which wrap modulo 2^64: 32-bit words are kept masked,
and a 128-bit PCG state is a (high, low) pair. (Plain NumPy, not Numba: it takes under a
millisecond and compiles nothing.)
"""

from __future__ import annotations

import numpy as np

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
S11, S32, S58, S63, S64 = (np.uint64(n) for n in (11, 32, 58, 63, 64))
TO_UNIT = 1.0 / 9007199254740992.0  # 2^-53


def int_words(n: int) -> list[int]:
    """A non-negative int as SeedSequence's entropy words: 32-bit, least significant first."""
    if n < 0:
        raise ValueError(f"expected a non-negative integer, got {n}")  # (as SeedSequence)
    out = [n & 0xFFFFFFFF]
    n >>= 32
    while n:
        out.append(n & 0xFFFFFFFF)
        n >>= 32
    return out


def _pool(entropy: list[np.ndarray]) -> list[np.ndarray]:
    """SeedSequence's mix_entropy: the pool (4 words, each (B,)) of the entropy words."""
    h = INIT_A

    def hashmix(value):
        nonlocal h
        value = value ^ h
        h = (h * MULT_A) & U32
        value = (value * h) & U32
        return value ^ (value >> XSHIFT)

    def mix(x, y):
        result = (MIX_MULT_L * x - MIX_MULT_R * y) & U32
        return result ^ (result >> XSHIFT)

    zero = np.zeros_like(entropy[0])
    pool = [hashmix(entropy[i] if i < len(entropy) else zero) for i in range(POOL_SIZE)]
    for src in range(POOL_SIZE):
        for dst in range(POOL_SIZE):
            if src != dst:
                pool[dst] = mix(pool[dst], hashmix(pool[src]))
    for word in entropy[POOL_SIZE:]:
        for dst in range(POOL_SIZE):
            pool[dst] = mix(pool[dst], hashmix(word))
    return pool


def _mul_hi(a: np.ndarray, b: np.uint64) -> np.ndarray:
    """The high 64 bits of the 128-bit products a b."""
    a0, a1 = a & U32, a >> S32
    b0, b1 = b & U32, b >> S32
    t = a1 * b0 + ((a0 * b0) >> S32)
    t2 = a0 * b1 + (t & U32)
    return a1 * b1 + (t >> S32) + (t2 >> S32)


def _step(hi, lo, inc_hi, inc_lo):
    """One PCG64 step: state * multiplier + increment, mod 2^128."""
    new_hi = _mul_hi(lo, PCG_MULT_LO) + lo * PCG_MULT_HI + hi * PCG_MULT_LO
    new_lo = lo * PCG_MULT_LO
    out_lo = new_lo + inc_lo
    return new_hi + inc_hi + (out_lo < new_lo), out_lo


def _state_words(pool: list[np.ndarray], n: int) -> list[np.ndarray]:
    """SeedSequence.generate_state(n, uint32) of the pool: n 32-bit words, each (B,)."""
    h = INIT_B
    words = []
    for i in range(n):
        v = pool[i % POOL_SIZE] ^ h
        h = (h * MULT_B) & U32
        v = (v * h) & U32
        words.append(v ^ (v >> XSHIFT))
    return words


def _uniforms(entropy: list[np.ndarray], count: int) -> np.ndarray:
    """(B, count) draws of the generators of equally long entropy words (each (B,))."""
    words = _state_words(_pool(entropy), 8)  # generate_state(4, uint64)
    seed_hi = words[0] | (words[1] << S32)  # PCG64: state from words 0-3, stream from 4-7
    seed_lo = words[2] | (words[3] << S32)
    seq_hi = words[4] | (words[5] << S32)
    seq_lo = words[6] | (words[7] << S32)
    inc_hi = (seq_hi << ONE) | (seq_lo >> S63)
    inc_lo = (seq_lo << ONE) | ONE
    zero = np.zeros_like(seed_hi)
    hi, lo = _step(zero, zero, inc_hi, inc_lo)
    lo_sum = lo + seed_lo
    hi, lo = _step(hi + seed_hi + (lo_sum < lo), lo_sum, inc_hi, inc_lo)
    out = np.empty((seed_hi.shape[0], count))
    for j in range(count):
        hi, lo = _step(hi, lo, inc_hi, inc_lo)
        x = hi ^ lo  # XSL-RR output
        rot = hi >> S58
        x = (x >> rot) | (x << ((S64 - rot) & S63))
        out[:, j] = (x >> S11).astype(np.float64) * TO_UNIT
    return out


def _by_entropy(seed: int, episodes: np.ndarray, tail: list[int], make, out: np.ndarray):
    """``out[b] = make(entropy words of [seed, k_b, *tail])`` for every episode, in two
    groups: k takes one entropy word below 2^32, else two (separate hash sequences)."""
    k = np.asarray(episodes, np.int64).astype(np.uint64)
    seed_words = [np.full(k.shape, w, np.uint64) for w in int_words(int(seed))]
    tail_words = [w for t in tail for w in int_words(t)]
    short = k <= U32
    for rows, extra in ((short, []), (~short, [k[~short] >> S32])):
        if rows.any():
            entropy = [w[rows] for w in seed_words] + [k[rows] & U32] + extra
            entropy += [np.full(int(rows.sum()), w, np.uint64) for w in tail_words]
            out[rows] = make(entropy)
    return out


def stream_keys(seed: int, episodes: np.ndarray, stream: int) -> np.ndarray:
    """``SeedSequence([seed, k, stream]).generate_state(1, uint64)[0]`` for every episode k:
    the 64-bit key of episode k's stream number ``stream`` (1: sensing, SPEC 12.1),
    independent of its start draws (``SeedSequence([seed, k])``).

    Args:
        seed: the run's seed, a non-negative int of any size.
        episodes: (B,) episode indices k, 0 <= k < 2^63.
        stream: the stream's number, a non-negative int.

    Returns:
        (B,) uint64.
    """

    def key(entropy: list[np.ndarray]) -> np.ndarray:
        lo, hi = _state_words(_pool(entropy), 2)
        return lo | (hi << S32)

    out = np.empty(len(episodes), np.uint64)
    return _by_entropy(seed, episodes, [stream], key, out)


def first_uniforms(seed: int, episodes: np.ndarray, count: int) -> np.ndarray:
    """``default_rng(SeedSequence([seed, k])).random(count)`` for every episode k.

    Args:
        seed: the run's seed, a non-negative int of any size.
        episodes: (B,) episode indices k, 0 <= k < 2^63.
        count: draws per episode.

    Returns:
        (B, count) float64 in [0, 1).
    """
    out = np.empty((len(episodes), count))
    return _by_entropy(seed, episodes, [], lambda entropy: _uniforms(entropy, count), out)
