"""The OpenBLAS kernels this process runs, for the checks that play committed reports again.

The committed reports were made with OpenBLAS's Haswell kernels. OpenBLAS picks its kernels
by the CPU, and another CPU's round the search plans' small matrix products otherwise
(``rules/search/sweep.py``), so on such a CPU every game ends a little elsewhere and a
report check would say "stale" of a report that is not. ``.ci/run`` sets
``OPENBLAS_CORETYPE=Haswell``; a check run without it says so instead (threadpoolctl reads
the kernels the loaded library chose).
"""

from __future__ import annotations

import numpy as np  # noqa: F401  (loads NumPy's OpenBLAS, which threadpoolctl then inspects)
import pytest
from threadpoolctl import threadpool_info

MADE_WITH = "Haswell"


def openblas_kernels() -> set[str]:
    """The architectures of the OpenBLAS libraries loaded in this process (e.g. {"Haswell"})."""
    return {i["architecture"] for i in threadpool_info() if i.get("internal_api") == "openblas"}


def require_the_reports_kernels() -> None:
    """Fail with the cause, before a report check, where OpenBLAS runs other kernels than the
    committed reports were made with."""
    found = openblas_kernels()
    if found and found != {MADE_WITH}:
        pytest.fail(
            f"the committed reports were made with OpenBLAS's {MADE_WITH} kernels and this "
            f"process runs {', '.join(sorted(found))}: run the check with "
            f"OPENBLAS_CORETYPE={MADE_WITH} set (README, Development), or it finds every "
            "report stale"
        )
