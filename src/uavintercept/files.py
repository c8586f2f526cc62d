"""Files written whole or not at all: each is written into a hidden temporary beside it,
renamed onto it only when complete, so a killed command leaves the old file or the new one,
never half of one (standard library only: every layer may use it)."""

from __future__ import annotations

import os
import re
import threading
from collections.abc import Iterator
from contextlib import contextmanager
from pathlib import Path

_TEMPORARY = re.compile(r"\.tmp(\.[A-Za-z0-9]+)?$|\.tmp-")


def temporary_beside(path: Path, keep_suffix: bool = False) -> Path:
    """``.<name>.<pid>-<thread>.tmp`` beside ``path`` (unique to this process and thread);
    with ``keep_suffix`` it ends in ``path``'s suffix too (for writers that choose the format
    by the file name's ending)."""
    path = Path(path)
    end = ".tmp" + (path.suffix if keep_suffix else "")
    return path.with_name(f".{path.name}.{os.getpid()}-{threading.get_ident()}{end}")


def is_temporary(name: str) -> bool:
    """Whether a file or directory name is one of the package's hidden temporaries (of
    :func:`temporary_beside`, or ``records.output.staged``'s ``.<out>.tmp-XXXXXX``), which an
    interrupted command can leave behind."""
    return name.startswith(".") and bool(_TEMPORARY.search(name))


@contextmanager
def replacing(path: Path | str, keep_suffix: bool = False) -> Iterator[Path]:
    """A hidden temporary path beside ``path`` to write; renamed onto ``path`` if the block
    succeeds, removed if it fails."""
    path = Path(path)
    tmp = temporary_beside(path, keep_suffix)
    try:
        yield tmp
        os.replace(tmp, path)
    except BaseException:
        tmp.unlink(missing_ok=True)
        raise


def write_atomically(path: Path | str, data: str | bytes) -> None:
    """Write ``data`` (text as UTF-8, or bytes) to ``path`` whole or not at all."""
    with replacing(path) as tmp:
        if isinstance(data, bytes):
            tmp.write_bytes(data)
        else:
            tmp.write_text(data, encoding="utf-8")
