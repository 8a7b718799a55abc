"""The user store's index (``index.json``): reading and writing it, the lock every writer holds, and
its repair.

Every genome file of the store carries its own index record (``meta["library"]``; a genome file's
genome carries it in its own meta), and every writer writes a file before the index names it, all
under the store's lock (``index.lock``). So the files are the truth and the index is a copy kept so
that a listing need not parse every file: whenever the two disagree (an index emptied or damaged,
a writer killed between its file and its index, a file added or deleted by hand) the index is
rebuilt from the files (:func:`records_from_files`, :func:`agree`).

A writer killed during an atomic write leaves its temporary file behind
(``.NAME.json.XXXXXXXX.tmp``, :mod:`selfcause.core.atomic`). Such a file is removed only by someone
holding the store's lock: no writer can be at work then, so the file is a leftover
(:func:`remove_temporaries`); a listing that cannot take the lock at once leaves it for later.
"""

from __future__ import annotations

import contextlib
import json
import os
import re
import stat
import threading
from dataclasses import dataclass
from pathlib import Path

from selfcause.core.atomic import write_text_atomic
from selfcause.genomes.checks import GenomeFileError
from selfcause.genomes.files import load_population

try:  # POSIX advisory locks: the app and a job worker may add solutions at once.
    import fcntl
except ImportError:  # pragma: no cover - not POSIX
    fcntl = None

__all__ = ["INDEX_FORMAT", "StoreIndex", "StoreListing", "agree", "read_index", "record_of",
           "remove_temporaries", "scan", "store_lock", "write_index"]

INDEX_FORMAT = "selfcause.library/1"
"""The ``format`` tag of the user store's ``index.json``."""
INDEX_NAME = "index.json"
LOCK_NAME = "index.lock"
_TEMPORARY = re.compile(r"^\.[A-Za-z0-9][A-Za-z0-9_.-]{0,79}\.json\.[A-Za-z0-9_]{1,32}\.tmp$")
"""The name :func:`selfcause.core.atomic.replace_atomically` gives the temporary file of ``NAME.json``
(``tempfile.mkstemp``'s random part is letters, digits and underscores)."""


@dataclass(frozen=True)
class StoreListing:
    """What a store folder holds, as far as the index is concerned (equal listings: nothing changed)."""

    files: tuple
    """(name, mtime_ns, size, inode) of each regular ``*.json`` file but the index, by name."""
    index: tuple | None
    """(mtime_ns, size, inode) of ``index.json``, None when there is none."""
    temporaries: tuple
    """Names of the library's own temporary files (leftovers, or a writer's at work)."""


def scan(store_dir: Path) -> StoreListing:
    """The store's :class:`StoreListing` (empty for a folder that does not exist or cannot be read)."""
    files, temporaries, index = [], [], None
    try:
        with os.scandir(store_dir) as entries:
            for entry in entries:
                try:
                    st = entry.stat(follow_symlinks=False)
                except OSError:
                    continue
                if not stat.S_ISREG(st.st_mode):  # a symlink, FIFO or folder is never read
                    continue
                key = (st.st_mtime_ns, st.st_size, st.st_ino)
                if entry.name == INDEX_NAME:
                    index = key
                elif _TEMPORARY.match(entry.name):
                    temporaries.append(entry.name)
                elif entry.name.endswith(".json") and not entry.name.startswith("."):
                    files.append((entry.name, *key))
    except OSError:
        pass
    return StoreListing(tuple(sorted(files)), index, tuple(sorted(temporaries)))


def read_index(store_dir: Path) -> list[dict] | None:
    """The index's records, or None when there is no index or it is not one."""
    try:
        data = json.loads((store_dir / INDEX_NAME).read_text(encoding="utf-8"))
    except (OSError, ValueError):
        return None
    if not isinstance(data, dict) or data.get("format") != INDEX_FORMAT:
        return None
    records = data.get("solutions")
    if not isinstance(records, list) or not all(isinstance(r, dict) for r in records):
        return None
    return records


def write_index(store_dir: Path, records: list[dict]) -> None:
    """Replace ``index.json`` by these records, atomically (hold the store's lock)."""
    text = json.dumps({"format": INDEX_FORMAT, "solutions": records}, indent=1, allow_nan=False)
    write_text_atomic(store_dir / INDEX_NAME, text + "\n")


def record_of(name: str, population) -> dict | None:
    """The index record a store file carries (with its ``file``), or None when it carries none that
    names it (its record's id must be the file's stem)."""
    record = population.meta.get("library")
    if not isinstance(record, dict):  # a genome file keeps its record in the genome's meta
        record = population[0].meta.get("library") if len(population) == 1 else None
    if isinstance(record, dict) and record.get("id") == Path(name).stem:
        return dict(record, file=name)
    return None


def in_index_order(records: list[dict]) -> list[dict]:
    """Records as a rebuilt index lists them: by the time they were added, then by id."""
    return sorted(records, key=lambda r: (str(r.get("added", "")), str(r.get("id", ""))))


def agree(index: list[dict] | None, from_files: list[dict]) -> bool:
    """Whether the index holds exactly the files' records (in any order)."""
    if index is None:
        return False
    by_id = {str(r.get("id")): r for r in index}
    return len(by_id) == len(index) == len(from_files) and all(by_id.get(r["id"]) == r for r in from_files)


@contextlib.contextmanager
def store_lock(store_dir: Path, *, wait: bool = True):
    """Exclusive access to the store across processes (``index.lock``); yields whether it was taken
    (always True when ``wait``; without waiting, False while another holds it)."""
    store_dir.mkdir(parents=True, exist_ok=True)
    if fcntl is None:  # pragma: no cover
        yield True
        return
    with (store_dir / LOCK_NAME).open("a+") as handle:
        try:
            fcntl.flock(handle, fcntl.LOCK_EX if wait else fcntl.LOCK_EX | fcntl.LOCK_NB)
        except BlockingIOError:
            yield False
            return
        try:
            yield True
        finally:
            fcntl.flock(handle, fcntl.LOCK_UN)


def remove_temporaries(store_dir: Path, names) -> None:
    """Delete these leftover temporary files (call with the store's lock held: then no writer is at
    work, so none of them is being written)."""
    for name in names:
        if _TEMPORARY.match(name):
            with contextlib.suppress(FileNotFoundError):
                (store_dir / name).unlink()


class StoreIndex:
    """The index of one store folder, checked against its files before it is believed.

    Thread-safe (``lock``, the library's own) and safe across processes (the store's lock). A
    listing (:meth:`records`) that finds nothing changed since its last check believes the index;
    otherwise it compares it with the files' records (each file parsed once per version) and, where
    they disagree, waits for the store's lock and rebuilds it.
    """

    def __init__(self, store_dir: Path, lock: threading.RLock):
        self.store_dir = Path(store_dir)
        self._lock = lock
        self._records: dict[str, tuple] = {}  # file name -> (its stat key, the record it carries)
        self._checked: tuple[StoreListing, list[dict]] | None = None  # a listing, and its agreeing index

    @contextlib.contextmanager
    def locked(self):
        """Exclusive access to the store across threads and processes (what every writer holds)."""
        with self._lock, store_lock(self.store_dir):
            yield

    def _from_files(self, listing: StoreListing) -> list[dict]:
        """The index records the listed files carry."""
        records = []
        for name, *key in listing.files:
            with self._lock:
                hit = self._records.get(name)
            if hit is None or hit[0] != tuple(key):
                try:
                    record = record_of(name, load_population(self.store_dir / name))
                except GenomeFileError:
                    record = None
                hit = (tuple(key), record)
                with self._lock:
                    self._records[name] = hit
            if hit[1] is not None:
                records.append(hit[1])
        return records

    def agreeing_locked(self) -> list[dict]:
        """The index, rebuilt from the files if it disagrees with them, and no leftover temporary
        file (call holding :meth:`locked`: no writer is at work)."""
        listing = scan(self.store_dir)
        from_files = self._from_files(listing)
        records = read_index(self.store_dir)
        if not agree(records, from_files):
            records = in_index_order(from_files)
            write_index(self.store_dir, records)
        remove_temporaries(self.store_dir, listing.temporaries)
        with self._lock:
            self._checked = (scan(self.store_dir), records)
        return records

    def rebuild(self) -> list[dict]:
        """Rebuild ``index.json`` from the store's files, whatever it holds now."""
        with self.locked():
            records = in_index_order(self._from_files(scan(self.store_dir)))
            write_index(self.store_dir, records)
            return records

    def records(self) -> list[dict]:
        """The index's records once they agree with the store's files (rebuilt from them if not)."""
        if not self.store_dir.is_dir():
            return []
        listing = scan(self.store_dir)
        with self._lock:
            if self._checked is not None and self._checked[0] == listing:
                return self._checked[1]
        records = read_index(self.store_dir)
        agreeing = agree(records, self._from_files(listing))
        if agreeing and not listing.temporaries:
            with self._lock:
                self._checked = (listing, records)
            return records
        try:
            # An index that disagrees waits for the lock (a writer at work is done in moments, and
            # may be the reason). Leftovers alone do not: a writer holding the lock is writing one.
            with self._lock, store_lock(self.store_dir, wait=not agreeing) as held:
                if held:
                    return self.agreeing_locked()
        except OSError:  # a store this process cannot lock or write: list what its files say
            if not agreeing:
                return in_index_order(self._from_files(listing))
        return records
