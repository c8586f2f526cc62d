"""The slots of the driver templates: the strategy kernels a generated driver calls.

``compile.compose`` writes a driver from a template (``game/fused_template.py``,
``compile/runner_template.py``) by replacing the import of these names with the imports of
the kernels of one pairing. The template itself is never compiled: calling a slot is an
error.
"""

from __future__ import annotations


def _slot(*args):
    raise RuntimeError("a driver template's slot was called: use uavintercept.compile.compose")


decide_defenders = decide_attackers = decide = _slot
