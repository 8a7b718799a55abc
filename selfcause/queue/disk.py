"""A diskcache Disk that stores JSON only, so the job queue never unpickles.

diskcache's default Disk pickles any key or value that is not a plain str, int,
float or bytes, and unpickles whatever it finds in the store: whoever can write
the store's files would run code in the app, every worker and `selfcause jobs`.
Here keys must be strings and values are JSON text; a row that holds anything
else (a pickle planted in the file, a store written by an older selfcause) is
refused with :class:`StoreValueError` and never decoded.
"""

from __future__ import annotations

import io
import json
import pickle
import shutil
import sqlite3
import time
from pathlib import Path

import diskcache
from diskcache.core import MODE_PICKLE, MODE_RAW, MODE_TEXT, UNKNOWN

from selfcause.queue.curve import Curve


class StoreValueError(ValueError):
    """A row of the store that is not JSON (one line, for the user)."""


class JSONOnlyDisk(diskcache.Disk):
    """Keys: str, stored as text. Values: JSON text (no NaN). Anything else is refused both ways."""

    def put(self, key):
        if type(key) is not str:
            raise TypeError(f"job store keys are strings, got {type(key).__name__}")
        return key, True

    def get(self, key, raw):
        if not raw or type(key) is not str:
            raise StoreValueError("the job store holds a key that is not JSON text (a pickle?); "
                                  "refusing to decode it")
        return key

    def store(self, value, read, key=UNKNOWN):
        if read:
            raise TypeError("the job store keeps JSON values, not files")
        text = json.dumps(value, allow_nan=False, separators=(",", ":"))
        return super().store(text, False, key=key)

    def fetch(self, mode, filename, value, read):
        if mode not in (MODE_RAW, MODE_TEXT) or (mode == MODE_RAW and type(value) is not str):
            raise StoreValueError("the job store holds a value that is not JSON text (a pickle?); "
                                  "refusing to decode it")
        text = super().fetch(mode, filename, value, read)
        try:
            return json.loads(text)
        except ValueError as exc:
            raise StoreValueError(f"the job store holds a value that is not JSON ({exc})") from None


# --- stores written by earlier versions (diskcache's pickling Disk) ------------------------------

class _PlainDataUnpickler(pickle.Unpickler):
    """Unpickles plain data only (dict, list, tuple, str, numbers, None): any class or function in
    the pickle, the only way a pickle runs code, is refused."""

    def find_class(self, module, name):
        raise pickle.UnpicklingError(f"refusing {module}.{name}: the job store holds plain data only")


def _plain(data: bytes):
    return _PlainDataUnpickler(io.BytesIO(data)).load()


def holds_pickles(directory: Path) -> bool:
    """True if the store in ``directory`` has a row an earlier selfcause pickled."""
    db = directory / "cache.db"
    if not db.is_file() or db.stat().st_size == 0:
        return False
    connection = sqlite3.connect(f"file:{db}?mode=ro", uri=True)
    try:
        return connection.execute("SELECT 1 FROM Cache WHERE raw = 0 OR mode = ? LIMIT 1",
                                  (MODE_PICKLE,)).fetchone() is not None
    except sqlite3.DatabaseError:
        return False  # not a diskcache store at all: opening it says so
    finally:
        connection.close()


def _old_rows(directory: Path):
    connection = sqlite3.connect(f"file:{directory / 'cache.db'}?mode=ro", uri=True)
    try:
        rows = connection.execute("SELECT key, raw, mode, filename, value FROM Cache").fetchall()
    finally:
        connection.close()
    for key, raw, mode, filename, value in rows:
        key = key if raw else _plain(bytes(key))
        if filename:
            value = (directory / filename).read_bytes()
            if mode == MODE_TEXT:
                value = value.decode("utf-8")
        if mode == MODE_PICKLE:
            value = _plain(bytes(value))
        yield key, value


def migrate_pickled_store(directory: Path, cache_factory) -> Path | None:
    """Rewrite an earlier version's pickled queue as JSON, decoding plain data only.

    Job records ``("job", id)`` become ``job:id``, progress ``("progress", id)`` one chunk, the
    counter ``next-job-number`` ``counter``. The old store is kept beside the new one, renamed
    ``queue.pickled-<time>``; returns that path (None if there was nothing to do). A pickle holding
    anything but plain data raises :class:`StoreValueError` and changes nothing.
    """
    if not holds_pickles(directory):
        return None
    try:
        rows = list(_old_rows(directory))
    except (pickle.UnpicklingError, EOFError, ValueError, TypeError, OSError) as exc:
        raise StoreValueError(f"{directory}: the job store holds a pickle that is not plain data ({exc}); "
                              f"refusing to decode it") from None
    progress = {key[1]: list(value) for key, value in rows
                if isinstance(key, tuple) and len(key) == 2 and key[0] == "progress"}
    staging = directory.with_name(directory.name + ".migrating")
    shutil.rmtree(staging, ignore_errors=True)
    new = cache_factory(staging)
    try:
        for key, value in rows:
            if isinstance(key, tuple) and len(key) == 2 and key[0] == "job" and isinstance(value, dict):
                job_id = key[1]
                new.set(f"job:{job_id}", dict(value, chunks=1 if job_id in progress else 0))
                if job_id in progress:
                    new.set(f"progress:{job_id}:0", progress[job_id])
                    new.set(f"curve:{job_id}", Curve(progress[job_id]).rows())
            elif key == "next-job-number":
                new.set("counter", int(value))
    finally:
        new.close()
    backup = directory.with_name(f"{directory.name}.pickled-{time.strftime('%Y%m%d-%H%M%S')}")
    directory.replace(backup)
    staging.replace(directory)
    return backup


def migrate_once(directory: Path, lock: Path, cache_factory) -> None:
    """:func:`migrate_pickled_store` if the store holds pickles, under an exclusive lock on ``lock``
    (so of several processes opening an old store at once, one rewrites it and the others find it
    rewritten)."""
    if holds_pickles(directory):
        with _exclusive(lock):
            migrate_pickled_store(directory, cache_factory)


class _exclusive:
    """An exclusive advisory lock on ``path`` (POSIX flock) for the duration of a with block."""

    def __init__(self, path: Path):
        self.path = path

    def __enter__(self):
        import fcntl

        self.handle = Path(self.path).open("a+")  # closed in __exit__
        fcntl.flock(self.handle, fcntl.LOCK_EX)
        return self

    def __exit__(self, *_exc):
        import fcntl

        fcntl.flock(self.handle, fcntl.LOCK_UN)
        self.handle.close()
