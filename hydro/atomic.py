"""Atomic writes: every file the project writes appears whole or not at all.

A writer is handed a temporary file beside the target (same folder, so the rename stays on one file system), and
only when it has finished without an exception is the file renamed over the target; otherwise the temporary file
is removed and the target is left as it was. Files are made readable by all (mkstemp makes them private; data,
reports and models are meant to be shared).
"""

from __future__ import annotations

import os
import tempfile
from collections.abc import Callable, Iterator
from contextlib import contextmanager
from pathlib import Path
from typing import IO, Any


@contextmanager
def atomic_path(path: str | Path) -> Iterator[Path]:
    """A temporary path beside ``path`` that is renamed over it when the block ends without an exception.

    The temporary name ends in ``.tmp`` plus the target's extension, so writers that choose their format by the
    extension (matplotlib, numpy's ``savez``, SB3's ``save``) write the right one. The folder is created.
    """
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    fd, tmp = tempfile.mkstemp(prefix=f".{path.name}.", suffix=".tmp" + path.suffix, dir=path.parent)
    os.close(fd)
    try:
        yield Path(tmp)
        os.chmod(tmp, 0o644)
        os.replace(tmp, path)
    finally:
        if os.path.exists(tmp):
            os.unlink(tmp)


def atomic_write(path: str | Path, write: Callable[[IO[Any]], Any], binary: bool = False) -> Path:
    """Call ``write(file)`` on a temporary file beside ``path``, then rename it over ``path``.

    Text files are opened with no newline translation (csv's own line ends pass through), else binary.
    """
    path = Path(path)
    with atomic_path(path) as tmp:
        fh: IO[Any]
        with (open(tmp, "wb") if binary else open(tmp, "w", newline="")) as fh:
            write(fh)
    return path


def atomic_text(path: str | Path, text: str) -> Path:
    """Write ``text`` to ``path`` atomically."""
    return atomic_write(path, lambda fh: fh.write(text))
