"""How uavintercept compiles: where compiled code is kept, the decorators of its Numba
functions, the drivers composed for a pairing of strategy kernels, and a second process
that shares a first compilation.

Through Numba's public API only, and nothing changed for the rest of the process: importing
any of it sets no Numba or LLVM option, patches nothing, and leaves a user's own Numba
functions compiled exactly as without the package, also after the package has compiled and
played (``tests/test_house.py``).

- :mod:`~uavintercept.compile.cache`: where compiled code lives, and the check that keeps
  the package's cached code true to its sources (no Numba import: the command line asks it
  before any heavy import);
- :mod:`~uavintercept.compile.jit`: ``njit`` (the package's functions) and ``kernel``
  (per-episode functions a driver inlines, the strategy kernel contract);
- :mod:`~uavintercept.compile.settings`: LLVM's level 1 without the loop vectorizer, while
  the package's functions compile (and only then);
- :mod:`~uavintercept.compile.compose`: a template with its slots bound to strategy
  kernels, written out as a module of its own;
- :mod:`~uavintercept.compile.runner`: a strategy kernel played over a batch;
- :mod:`~uavintercept.compile.helper`: the second process of a first compilation;
- :mod:`~uavintercept.compile.clock`: seconds spent compiling.
"""
