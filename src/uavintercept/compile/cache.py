"""Where compiled code is kept, and the check that keeps it true to the package's sources.

Numba caches a ``cache=True`` function beside its source (``__pycache__``), or under
``NUMBA_CACHE_DIR`` where that is set, and keys the entry by that one file's time and size:
after an edit of a module that others import (and inline), the importers would load stale
code. So every function of the package is registered (:func:`check_sources`, called by the
decorators of ``compile.jit``): the directory Numba caches it in holds a stamp of the
package's kernel sources (:func:`package_stamp`), and when the stamp is not the running
sources', the directory's Numba files (``*.nbi``, ``*.nbc``) are removed first, under a
lock, once per directory and process. No edit can run stale compiled code; Numba's own
cache machinery is used as it is.

Generated drivers (``compile.compose``) are written under :func:`drivers_dir`, named by a
hash of their text (which names the hashes of the sources they call), and Numba caches them
beside themselves. :func:`mark_compiled` leaves a marker when one has been compiled, which
the command line reads before importing anything heavy (:func:`anything_compiled`).

Nothing here imports Numba.
"""

from __future__ import annotations

import contextlib
import fcntl
import functools
import hashlib
import os
import sys
import threading
from pathlib import Path

from uavintercept.files import write_atomically

PACKAGE_DIR = Path(__file__).resolve().parents[1]
KERNEL_SOURCES = ("compile", "config", "state", "rules", "strategies", "game", "hj", "defaults.py")
"""What kernels are compiled from: an edit of any of these starts the cache afresh."""
STAMP = "uavintercept-sources.txt"
PLACES = "places.txt"  # the directories holding the package's compiled code
NUMBA_FILES = ("*.nbi", "*.nbc")
_CHECKED: set[str] = set()
_LOCK = threading.Lock()


def cache_dir() -> Path:
    """Where uavintercept keeps generated drivers, solved tables and its markers.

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
    (with different sources) keep their drivers apart."""
    return hashlib.sha1(str(PACKAGE_DIR).encode()).hexdigest()[:10]


def compiled_root() -> Path:
    """The drivers and markers of every installation (one directory each)."""
    return cache_dir() / "compiled"


def installation_dir() -> Path:
    """This installation's drivers and markers."""
    return compiled_root() / checkout_key()


def drivers_dir() -> Path:
    """Where generated drivers are written (``compile.compose``)."""
    return installation_dir() / "drivers"


@functools.cache
def package_stamp() -> str:
    """A hash of every source file kernels can be compiled from (:data:`KERNEL_SOURCES`) and
    of the Python version (Numba checks its own version in every index it reads)."""
    digest = hashlib.sha256(sys.version.encode())
    for name in KERNEL_SOURCES:
        top = PACKAGE_DIR / name
        files = [top] if top.is_file() else sorted(top.rglob("*.py"))
        for path in files:
            digest.update(str(path.relative_to(PACKAGE_DIR)).encode())
            digest.update(path.read_bytes())
    return digest.hexdigest()


def check_sources(cache_path: str | os.PathLike | None) -> None:
    """Make a cache directory of the package's functions true to the running sources.

    Where its stamp is missing or another, remove its Numba files and write the running
    sources' stamp; once per directory and process, under a lock that other processes
    respect. A directory that cannot be written is left alone (Numba then compiles without
    caching there).

    Args:
        cache_path: the directory Numba caches one of the package's functions in (its
            dispatcher's ``stats.cache_path``); None: nothing cached.
    """
    if cache_path is None:
        return
    where = str(cache_path)
    with _LOCK:
        if where in _CHECKED:
            return
        _CHECKED.add(where)
        directory = Path(where)
        stamp = package_stamp()
        with contextlib.suppress(OSError), _locked(directory):
            mark = directory / STAMP
            if _read(mark) == stamp:
                return
            for pattern in NUMBA_FILES:
                for path in directory.glob(pattern):
                    path.unlink(missing_ok=True)
            write_atomically(mark, stamp + "\n")
            _remember(directory)


def places() -> list[Path]:
    """The directories that have held the package's compiled code (for ``uavintercept cache
    info`` and ``clear``), those that still exist."""
    listed = _read(installation_dir() / PLACES).splitlines()
    return [Path(p) for p in dict.fromkeys(listed) if p and Path(p).is_dir()]


def mark_compiled(key: str) -> None:
    """Note that the driver ``key`` has been compiled into the cache."""
    with contextlib.suppress(OSError):
        installation_dir().mkdir(parents=True, exist_ok=True)
        (installation_dir() / f"{key}.compiled").touch()


def was_compiled(key: str) -> bool:
    """Whether the driver ``key`` has been compiled into the cache here (:func:`mark_compiled`)."""
    return (installation_dir() / f"{key}.compiled").exists()


def anything_compiled() -> bool:
    """Whether this installation has compiled any driver yet (no Numba import)."""
    return installation_dir().is_dir() and any(installation_dir().glob("*.compiled"))


@contextlib.contextmanager
def _locked(directory: Path):
    with open(directory / ".uavintercept.lock", "a") as handle:
        fcntl.flock(handle, fcntl.LOCK_EX)
        try:
            yield
        finally:
            fcntl.flock(handle, fcntl.LOCK_UN)


def _read(path: Path) -> str:
    try:
        return path.read_text(encoding="utf-8").strip()
    except (OSError, UnicodeDecodeError):
        return ""


def _remember(directory: Path) -> None:
    with contextlib.suppress(OSError):
        installation_dir().mkdir(parents=True, exist_ok=True)
        if str(directory) not in _read(installation_dir() / PLACES).splitlines():
            with open(installation_dir() / PLACES, "a", encoding="utf-8") as handle:
                handle.write(f"{directory}\n")
