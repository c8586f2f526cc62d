"""Where compiled code is kept, without importing Numba (the command line asks before any
heavy import whether this installation has compiled anything yet). ``uavintercept.jit``
re-exports these."""

from __future__ import annotations

import hashlib
import os
from pathlib import Path

PACKAGE_DIR = Path(__file__).resolve().parent


def cache_dir() -> Path:
    """Where uavintercept keeps compiled code and generated drivers.

    ``UAVINTERCEPT_CACHE_DIR`` if set; else ``<NUMBA_CACHE_DIR>/uavintercept`` if Numba's own
    cache directory is set; else ``$XDG_CACHE_HOME/uavintercept`` (``~/.cache/uavintercept``).
    """
    if os.environ.get("UAVINTERCEPT_CACHE_DIR"):
        return Path(os.environ["UAVINTERCEPT_CACHE_DIR"])
    if os.environ.get("NUMBA_CACHE_DIR"):
        return Path(os.environ["NUMBA_CACHE_DIR"]) / "uavintercept"
    base = os.environ.get("XDG_CACHE_HOME") or Path.home() / ".cache"
    return Path(base) / "uavintercept"


def checkout_key() -> str:
    """A short key of this installation's source directory: two checkouts of the project
    (with different sources) keep their compiled code apart instead of overwriting it."""
    return hashlib.sha1(str(PACKAGE_DIR).encode()).hexdigest()[:10]


def compiled_root() -> Path:
    """The compiled code of every installation (one directory each, see ``compiled_dir``)."""
    return cache_dir() / "compiled"


def compiled_dir() -> Path:
    """The directory of this installation's compiled code."""
    return compiled_root() / checkout_key()
