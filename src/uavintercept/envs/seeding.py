"""Which episode an environment plays: a run's seed, the episode's number, the run's size.

Episode k of a run with seed s and T episodes is the one ``simulate(scenario, seed=s,
episodes=T)`` plays as its row k (its start drawn from ``SeedSequence([s, k])``, the
attacker's bearing in stratum k of T, SPEC 6(c)-1). ``reset``:

- ``reset(seed=s)``: episode 0 of a one-episode run with seed s, i.e. ``simulate(scenario,
  seed=s)``'s episode;
- ``reset(seed=s, options={"episode": k, "total_episodes": T})``: row k of
  ``simulate(scenario, seed=s, episodes=T)`` (T defaults to k + 1, as ``simulate(...,
  episodes=1, first_episode=k)``);
- ``reset()``: a new run whose seed is drawn from the environment's generator
  (``np_random``, seeded by the last ``reset(seed=...)``), episode 0 of 1 (the attacker's
  bearing uniform over the approach range); with ``options={"episode": k, ...}`` episode k of
  the current run.
"""

from __future__ import annotations

import warnings
from collections.abc import Mapping

import numpy as np

from uavintercept.config.limits import is_int

OPTIONS = ("episode", "total_episodes")
SEED_BOUND = 2**32  # drawn run seeds are below this


def _count(value, name: str, low: int) -> int:
    if not is_int(value) or value < low:
        where = "reset" if name == "seed" else "reset options"
        raise ValueError(f"{where}: {name}: expected an integer >= {low} (got {value!r})")
    return int(value)


def choose_episode(
    seed: int | None,
    options: Mapping | None,
    current_seed: int | None,
    np_random: np.random.Generator,
    strict: bool = True,
) -> tuple[int, int, int]:
    """(run seed, episode number, run size) of the episode a ``reset`` starts.

    Args:
        seed: the seed given to ``reset`` (None: none).
        options: ``reset``'s options: ``episode`` and ``total_episodes``.
        current_seed: the run seed of the previous episode (None: none yet).
        np_random: the environment's generator (already seeded by ``reset(seed=...)``).
        strict: refuse other option keys; else warn about them and use none (PettingZoo's
            API test resets with an option of its own).

    Raises:
        ValueError: a negative seed, or bad options.
    """
    options = dict(options or {})
    unknown = sorted(set(options) - set(OPTIONS))
    if unknown and strict:
        raise ValueError(f"reset options: unknown {unknown} (the options are {', '.join(OPTIONS)})")
    if unknown:
        warnings.warn(
            f"reset options: {unknown} are not options of this environment and are not used "
            f"(its options: {', '.join(OPTIONS)})",
            stacklevel=3,
        )
    if seed is not None:
        run = _count(seed, "seed", 0)
    elif "episode" in options and current_seed is not None:
        run = current_seed
    else:
        run = int(np_random.integers(SEED_BOUND))
    if "episode" not in options:
        if "total_episodes" in options:
            raise ValueError("reset options: total_episodes is given without an episode")
        return run, 0, 1
    k = _count(options["episode"], "episode", 0)
    total = _count(options.get("total_episodes", k + 1), "total_episodes", 1)
    if k >= total:
        raise ValueError(
            f"reset options: episode {k} is not in a run of total_episodes = {total} "
            f"(episodes 0..{total - 1})"
        )
    return run, k, total


def choose_run(seed: int | None, np_random: np.random.Generator) -> int:
    """A run's seed: ``seed`` itself, or drawn from ``np_random`` when None.

    Raises:
        ValueError: a negative or non-integer seed.
    """
    if seed is None:
        return int(np_random.integers(SEED_BOUND))
    return _count(seed, "seed", 0)
