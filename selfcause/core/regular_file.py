"""Reading a file selfcause wrote itself (a run folder's or a sweep's): a regular file of bounded size only.

A run folder is a place others can write to, so a name there may be a FIFO (a reader would wait for
ever), ``/dev/zero`` (it would fill memory) or a file of any size. :func:`read_regular_file` looks
before it opens (``os.stat``: only a regular file, no larger than the limit, is opened), opens
without blocking, checks the open file is the one it looked at, and reads at most the limit: a
file that grows meanwhile is refused, not read to its end. Its errors are ``OSError``\\ s with a
one-line message that does not repeat the path (the caller names the file), so a caller's
``except OSError`` reports them as it reports a missing file.
"""

from __future__ import annotations

import os
import stat
from pathlib import Path

__all__ = ["HISTORY_LIMIT", "JSON_LIMIT", "SMALL_JSON_LIMIT", "NotARegularFile", "TooLarge",
           "read_regular_file"]

JSON_LIMIT = 256 << 20
"""The largest checkpoint.json, population.json or best.json read (a run of 1000 members writes
about 3 MB)."""
HISTORY_LIMIT = 1 << 30
"""The largest history.csv read (a row is about 120 bytes: 1 GiB is some 9 million generations)."""
SMALL_JSON_LIMIT = 16 << 20
"""The largest sweep.json or status file read (a few hundred bytes each)."""

_KINDS = ((stat.S_ISDIR, "a folder"), (stat.S_ISFIFO, "a FIFO"), (stat.S_ISCHR, "a character device"),
          (stat.S_ISBLK, "a block device"), (stat.S_ISSOCK, "a socket"))


class NotARegularFile(OSError):
    """The name is a FIFO, a device, a socket or a folder, not a file."""


class TooLarge(OSError):
    """The file is larger than anything selfcause writes there."""


def _kind(mode: int) -> str:
    return next((name for test, name in _KINDS if test(mode)), "not a regular file")


def _check(info: os.stat_result, limit: int) -> None:
    if not stat.S_ISREG(info.st_mode):
        raise NotARegularFile(f"it is {_kind(info.st_mode)}, not a regular file")
    if info.st_size > limit:
        raise TooLarge(f"it is {info.st_size:,} bytes, more than such a file can be ({limit:,})")


def read_regular_file(path: str | os.PathLike, limit: int) -> bytes:
    """The bytes of the regular file ``path`` (a symlink to one is followed), at most ``limit`` of them.

    FileNotFoundError (and the other OSErrors of ``os.stat``) as for any file; :class:`NotARegularFile`
    for a FIFO, device, socket or folder, which is never opened; :class:`TooLarge` beyond ``limit``.
    """
    _check(Path(path).stat(), limit)
    fd = os.open(path, os.O_RDONLY | os.O_NONBLOCK | os.O_NOCTTY | os.O_CLOEXEC)
    try:
        opened = os.fstat(fd)
        _check(opened, limit)  # what was opened, should the name have changed since the look
        chunks, size = [], 0
        while size <= limit:
            chunk = os.read(fd, min(1 << 20, limit + 1 - size))
            if not chunk:
                break
            chunks.append(chunk)
            size += len(chunk)
    finally:
        os.close(fd)
    if size > limit:
        raise TooLarge(f"it grew past {limit:,} bytes while it was read")
    return b"".join(chunks)
