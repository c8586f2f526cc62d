"""The rules of the game (SPEC §0-§12), one folder or file per rule, each with its Numba
kernels beside it."""
