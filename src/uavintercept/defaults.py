"""Defaults shared by the library and the command line (a module with no heavy imports, so
that ``uavintercept --help`` stays quick)."""

DEFAULT_SCENARIO = "seed-fig8"  # what ``uavintercept run`` plays without arguments
DEFAULT_BATCH = 1024  # episodes simulated together
DEFAULT_CHUNK = 330  # episodes per chunk file of an experiment: one batch per arm for 330 pairs
