"""What the job queue says when its store cannot be used: one line, naming why, advising nothing rash.

The store (``$SELFCAUSE_HOME/jobs``: the SQLite database ``queue/`` and the run folders ``runs/``)
can be full, read-only, busy or damaged. Every :class:`selfcause.queue.jobs.JobStore` method turns what
SQLite, diskcache or the file system raise into a :class:`StoreUnavailable` (a
:class:`selfcause.queue.jobs.JobError`, so the command line prints it in one line with exit status 2) that
says which, and that nothing was changed. None of them advises deleting or moving the queue: it
holds every job, and a full or read-only disk is mended by freeing space or making it writable,
after which the same store works again.

A store whose files are read-only is refused before SQLite opens it (:func:`check_writable`):
SQLite maps its ``-shm`` file into memory, and a read-only one can kill the process with SIGBUS
instead of an error.
"""

from __future__ import annotations

import errno
import functools
import os
import sqlite3
from pathlib import Path

__all__ = ["JobError", "StoreUnavailable", "check_writable", "damaged", "guard_store", "store_error"]

_SQLITE_REASONS = {
    3: "permission denied",  # SQLITE_PERM
    5: "another process held it too long",  # SQLITE_BUSY
    6: "another process held it too long",  # SQLITE_LOCKED
    8: "it is read-only",  # SQLITE_READONLY
    10: "it could not be written, as on a full disk",  # SQLITE_IOERR
    13: "the disk is full",  # SQLITE_FULL
    14: "it cannot be opened, as in a read-only folder",  # SQLITE_CANTOPEN
    23: "permission denied",  # SQLITE_AUTH
}
_DAMAGED = (11, 26)  # SQLITE_CORRUPT, SQLITE_NOTADB
_OS_REASONS = {errno.ENOSPC: "the disk is full", errno.EDQUOT: "the disk quota is used up",
               errno.EFBIG: "a file grew past its size limit", errno.EROFS: "it is read-only",
               errno.EACCES: "permission denied", errno.EPERM: "permission denied"}


class JobError(ValueError):
    """A refused submission or an unknown job: one line, naming the field (selfcause.queue.jobs.JobError)."""


class StoreUnavailable(JobError):
    """The queue's store cannot be read or written now (full, read-only, busy, damaged): one line."""


def _detail(exc: BaseException) -> str:
    return " ".join(str(exc).split()) or type(exc).__name__


def damaged(queue: Path, exc: BaseException) -> StoreUnavailable:
    """A database SQLite does not recognise (its run folders beside it are untouched)."""
    return StoreUnavailable(f"{queue}: the job queue database is damaged ({_detail(exc)}); nothing was "
                            f"changed, and the run folders in {queue.parent / 'runs'} are kept")


def store_error(queue: Path, exc: BaseException) -> StoreUnavailable:
    """The one line for ``exc`` (sqlite3.Error, diskcache's Timeout or an OSError) raised by the store."""
    if isinstance(exc, sqlite3.Error):
        code = (getattr(exc, "sqlite_errorcode", None) or 0) & 0xFF
        if code in _DAMAGED or (code == 0 and isinstance(exc, sqlite3.DatabaseError)
                                and not isinstance(exc, sqlite3.OperationalError)):
            return damaged(queue, exc)
        reason = _SQLITE_REASONS.get(code, "SQLite refused it")
    elif isinstance(exc, OSError):
        reason = _OS_REASONS.get(exc.errno, exc.strerror or "the file system refused it")
    else:  # diskcache.Timeout: SQLite stayed locked for the store's whole timeout
        reason = "another process held it too long"
    return StoreUnavailable(f"{queue}: the job queue cannot be used now: {reason} ({_detail(exc)}); "
                            f"nothing was changed, and it works again once that is mended")


def check_writable(queue: Path) -> None:
    """StoreUnavailable if the queue's folder or one of its database files cannot be written."""
    for path in (queue, *(queue / name for name in ("cache.db", "cache.db-wal", "cache.db-shm"))):
        if not path.exists():
            continue
        if not os.access(path, os.W_OK):
            read_only = bool(os.statvfs(path).f_flag & os.ST_RDONLY)
            why = "on a read-only file system" if read_only else "not writable"
            raise StoreUnavailable(f"{queue}: the job queue is read-only ({path.name} is {why}); nothing "
                                   f"was changed, and it works again once it is writable")


def _store_failure(exc: BaseException) -> bool:
    """Whether ``exc`` is the store's own failure (not, say, a missing file the caller named)."""
    import diskcache

    if isinstance(exc, OSError):
        return exc.errno in _OS_REASONS
    return isinstance(exc, (sqlite3.Error, diskcache.Timeout))


def guard_store(cls: type) -> type:
    """Class decorator: every public method of the store class ``cls`` (whose instances have
    ``queue``, the database's folder) raises :func:`store_error`'s one line instead of what SQLite,
    diskcache or a full or read-only disk raised."""

    def guarded(method):
        @functools.wraps(method)
        def call(self, *args, **kwargs):
            try:
                return method(self, *args, **kwargs)
            except Exception as exc:
                if not _store_failure(exc):
                    raise
                raise store_error(self.queue, exc) from None
        return call

    for name, member in list(vars(cls).items()):
        if not name.startswith("_") and callable(member):
            setattr(cls, name, guarded(member))
    return cls
