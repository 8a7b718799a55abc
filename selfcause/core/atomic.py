"""Replacing a file all at once: the one way selfcause writes a file a reader may be looking at.

The new content goes to a temporary file in the target's own folder (so the rename cannot cross
file systems), is flushed to disk, takes the target's permissions (or the umask's default for a
new file), and is renamed over the target. A reader sees the old file or the new one, never half
of either; a failure leaves the old file as it was and no temporary file behind.
"""

from __future__ import annotations

import contextlib
import os
import tempfile
from collections.abc import Callable
from pathlib import Path

__all__ = ["replace_atomically", "write_bytes_atomic", "write_text_atomic"]


def _mode_for(path: str) -> int:
    try:
        return Path(path).stat().st_mode & 0o7777
    except OSError:
        umask = os.umask(0)
        os.umask(umask)
        return 0o666 & ~umask


def replace_atomically(path: str | os.PathLike, write: Callable[[str], None]) -> None:
    """Call ``write(tmp)`` to fill a temporary file, then rename it over ``path``.

    ``write`` may be any writer that takes a path (``DataFrame.to_parquet``, ``Path.write_text``).
    An ``OSError`` names ``path``, not the temporary file; any other exception passes unchanged.
    """
    path = os.fspath(path)  # the name an OSError shows
    target = Path(path)
    folder = target.absolute().parent
    mode = _mode_for(path)
    try:
        fd, tmp = tempfile.mkstemp(dir=folder, prefix="." + target.name + ".", suffix=".tmp")
    except OSError as exc:
        raise OSError(exc.errno, exc.strerror, path) from None
    os.close(fd)
    try:
        write(tmp)
        with Path(tmp).open("rb+") as fh:
            os.fsync(fh.fileno())
        Path(tmp).chmod(mode)
        Path(tmp).replace(target)
    except BaseException as exc:
        with contextlib.suppress(OSError):
            Path(tmp).unlink()
        if isinstance(exc, OSError):
            raise OSError(exc.errno, exc.strerror or str(exc), path) from None
        raise
    # Make the rename itself durable where the platform allows opening a folder.
    with contextlib.suppress(OSError):
        dir_fd = os.open(folder, os.O_RDONLY)
        try:
            os.fsync(dir_fd)
        finally:
            os.close(dir_fd)


def write_bytes_atomic(path: str | os.PathLike, data: bytes) -> None:
    """Replace ``path`` by ``data`` at once."""

    def write(tmp: str) -> None:
        Path(tmp).write_bytes(data)

    replace_atomically(path, write)


def write_text_atomic(path: str | os.PathLike, text: str) -> None:
    """Replace ``path`` by ``text`` (UTF-8) at once."""
    write_bytes_atomic(path, text.encode("utf-8"))
