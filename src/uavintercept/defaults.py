"""Defaults shared by the library and the command line (a module with no heavy imports, so
that ``uavintercept --help`` stays quick)."""

DEFAULT_SCENARIO = "seed-fig8"  # what ``uavintercept run`` plays without arguments
DEFAULT_BATCH = 1024  # episodes simulated together
DEFAULT_CHUNK = 330  # episodes per chunk file of an experiment: one batch per arm for 330 pairs
RECORD_ALL_UP_TO = 10  # without ``record``, runs of at most this many episodes record them all

# the built-in strategy names, for the command line's help (``strategies.registry`` is the
# table; tests/test_help_docs.py checks that these lists name exactly its built-ins)
DEFENDER_STRATEGIES = ("voronoi-defense", "pierson", "area-reduction", "pure-pursuit")
ATTACKER_STRATEGIES = ("vo-evasion", "direct", "cell-centroid", "saturation")
