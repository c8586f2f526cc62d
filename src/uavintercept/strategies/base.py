"""The strategy interface: what every strategy provides, built-in or a user's.

A strategy is a small frozen object of its own parameters, built for a scenario
(``from_scenario``). The drivers call it through this interface only:

- ``init_memory(game, start, rngs)``: its batched memory for the episodes of ``start`` (a
  NamedTuple of arrays with the episode axis first, or an empty tuple);
- ``act(game, view, memory)``: the desired headings theta* (B, count) in radians, before
  the turn limit (the simulator applies it), from what the team knows at time t (a
  ``DefenderView`` or ``AttackerView``), and the next memory;
- optionally ``kernel(game)``: a :class:`StrategyKernel`, the same decision as a
  per-episode Numba function that the fused driver plays inside its loop (the fast path;
  ``docs/writing-a-strategy.md`` gives the contract). A strategy with a kernel needs no
  ``act`` of its own: :class:`StrategyBase` plays the kernel over the batch;
- ``record``: memory fields saved with the trajectory at every step;
- ``episode_columns(memory)``: per-episode summary columns of the results table;
- optionally ``initial_headings(game, start)``: start headings (B, count), used where the
  scenario gives none.
"""

from __future__ import annotations

from collections.abc import Callable, Sequence
from dataclasses import dataclass
from typing import Any, ClassVar, Protocol, runtime_checkable

import numpy as np

from uavintercept.compile.runner import KernelRunner
from uavintercept.config.options import RoleCode
from uavintercept.config.params import GameParams
from uavintercept.state import AttackerView, DefenderView, GameState

__all__ = [
    "AttackerView",
    "DefenderView",
    "Memory",
    "RoleCode",
    "Strategy",
    "StrategyBase",
    "StrategyKernel",
    "View",
]

Memory = Any  # a NamedTuple of batched arrays (episode axis first), or () for none
View = DefenderView | AttackerView
TEAMS = ("defenders", "attackers")


@dataclass(frozen=True)
class StrategyKernel:
    """A strategy's decision as a per-episode Numba kernel (the fused driver's fast path).

    Attributes:
        decide: a function compiled with :data:`uavintercept.kernel` (``numba.njit`` with
            ``cache=True, nogil=True, _nrt=False, forceinline=True``), defined at the top
            level of an importable module, called as
            ``decide(b, game, view, memory, options, scratch, heading)`` for each running
            episode ``b`` at each step. It reads row ``b`` of ``view`` and ``memory``, may
            update row ``b`` of ``memory`` and any of ``scratch``, and writes the desired
            headings of the team's agents into ``heading[b, :]`` (B, count) rad. It must
            not allocate (Numba's reference counting is off) and must not touch other rows.
        options: a NamedTuple of constants the kernel reads (scalars and arrays), or ().
        scratch: ``scratch(game, batch)`` -> a NamedTuple of arrays the kernel may use
            freely; each thread of the fused driver gets its own. Its contents on entry are
            unspecified (a kernel writes before it reads). Default: no scratch.
    """

    decide: Any
    options: Any = ()
    scratch: Callable[[GameParams, int], Any] | None = None

    def make_scratch(self, game: GameParams, batch: int) -> Any:
        """One thread's scratch for a batch of ``batch`` episodes."""
        return () if self.scratch is None else self.scratch(game, batch)


@runtime_checkable
class Strategy(Protocol):
    """What the simulator needs of a strategy (see the module docstring).

    Attributes:
        team: ``"defenders"`` or ``"attackers"``.
        record: memory fields saved with the trajectory at every step (each (B, count) or
            (B, count, ...)), e.g. roles or the evasion rule that decided.
    """

    team: ClassVar[str]
    record: ClassVar[tuple[str, ...]]

    def init_memory(
        self, game: GameParams, start: GameState, rngs: Sequence[np.random.Generator]
    ) -> Memory:
        """Batched memory for the episodes of ``start`` (one generator per episode)."""
        ...

    def act(self, game: GameParams, view: View, memory: Memory) -> tuple[np.ndarray, Memory]:
        """Desired headings (B, count), rad, and the next memory."""
        ...

    def episode_columns(self, memory: Memory) -> dict[str, np.ndarray]:
        """Per-episode summary columns (each (B,)) added to the results table."""
        ...


class StrategyBase:
    """Defaults for the optional parts of the protocol, and ``act`` for kernel strategies.

    A subclass either overrides ``act`` (NumPy over the batch) or provides ``kernel``;
    then ``act`` plays that kernel for every running episode of the batch
    (``compile.runner``), with the same numbers as the fused driver (the simulator itself
    plays the kernel, in its driver or over the batch, and calls ``act`` only where a
    strategy has its own).
    """

    team: ClassVar[str]
    record: ClassVar[tuple[str, ...]] = ()

    @classmethod
    def from_scenario(cls, scenario, **options):
        """The strategy for a scenario: by default its own fields set from the scenario's
        ``<team>.strategy_options`` (a subclass reads what it needs of the scenario)."""
        return cls(**options)

    def init_memory(
        self, game: GameParams, start: GameState, rngs: Sequence[np.random.Generator]
    ) -> Memory:
        """No memory."""
        return ()

    def kernel(self, game: GameParams) -> StrategyKernel | None:
        """No per-episode kernel (the batch ``act`` runs)."""
        return None

    def act(self, game: GameParams, view: View, memory: Memory) -> tuple[np.ndarray, Memory]:
        """Play the strategy's kernel over the batch (a strategy without one overrides this)."""
        k = self.kernel(game)
        if k is None:
            raise NotImplementedError(
                f"{type(self).__name__} provides neither act() nor kernel(): a strategy must "
                "implement one of them (see docs/writing-a-strategy.md)"
            )
        return KernelRunner(k, game).act(view, memory)

    def episode_columns(self, memory: Memory) -> dict[str, np.ndarray]:
        """No extra columns."""
        return {}
