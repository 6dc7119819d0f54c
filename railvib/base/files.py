"""Atomic file writing: the one helper behind every file railvib writes (CLI, figures, plots).

A file is written to a temporary name in its target folder, flushed to disk and renamed over the
target, so a failed or interrupted write leaves no partial file and an existing target unchanged.
"""

from __future__ import annotations

import os
import tempfile
from collections.abc import Callable
from pathlib import Path
from typing import BinaryIO


def write_atomically(path: str | os.PathLike[str], write: Callable[[BinaryIO], None]) -> Path:
    """Call ``write(stream)`` on a binary stream that becomes ``path`` only if it succeeds.

    Parameters
    ----------
    path : str or os.PathLike
        Target file; its folder must exist. An existing file keeps its permissions (new files
        get 0o644).
    write : callable
        Writes the content to the binary stream it is given.

    Returns
    -------
    pathlib.Path
        ``path``.
    """
    target = Path(path)
    mode = target.stat().st_mode & 0o777 if target.exists() else 0o644
    descriptor, temporary = tempfile.mkstemp(
        dir=target.parent, prefix=f".{target.name}.", suffix=".tmp"
    )
    try:
        with os.fdopen(descriptor, "wb") as stream:
            write(stream)
            stream.flush()
            os.fsync(stream.fileno())
        os.chmod(temporary, mode)
        os.replace(temporary, target)
    except BaseException:
        Path(temporary).unlink(missing_ok=True)
        raise
    return target


def write_text_atomically(path: str | os.PathLike[str], text: str) -> Path:
    """Write ``text`` (UTF-8, newlines as given) to ``path`` atomically; returns the path."""
    return write_atomically(path, lambda stream: stream.write(text.encode("utf-8")))
