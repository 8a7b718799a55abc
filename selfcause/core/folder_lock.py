"""One writer per folder: an OS file lock on ``FOLDER/.selfcause.lock`` while a process writes it.

    >>> from selfcause.core.folder_lock import folder_lock
    >>> with folder_lock("runs/a", "selfcause evolve runs/a --resume"):
    ...     ...                                   # nobody else writes runs/a meanwhile

A run folder (``selfcause evolve``, each run of a sweep, a queued job's run), and a sweep's own
folder, are written by one process at a time: the writer holds an exclusive ``flock`` on the
folder's lock file for as long as it writes. A second writer is refused at once with
:class:`FolderInUse`, whose one line names the holder (pid, host, what it runs, since when; the
holder writes these into the lock file), and it has written nothing. The lock belongs to the
open file, so the operating system releases it when the holder exits, however it exits (SIGKILL
included): a crashed writer never blocks the next one.

The holder removes the lock file when it lets go, so a folder nobody writes holds only its own
files; a holder that crashed leaves the file, which the next writer takes over (and removes).
Because the file can be removed, a writer checks after locking that the file it locked is still
the one at the path, and starts again if not. ``flock`` is used, not ``fcntl``/``lockf`` record
locks: two opens in one process exclude each other too, so two threads of one process cannot
both write a folder. A thread that holds a folder's lock may take it again (nested: the job
worker holds its run folder, and :func:`selfcause.evolution.evolve.evolve` inside it takes the same lock).
"""

from __future__ import annotations

import contextlib
import errno
import fcntl
import json
import os
import socket
import sys
import threading
import time
from collections.abc import Iterator
from pathlib import Path

__all__ = ["LOCK_FILE", "FolderInUse", "folder_lock", "holder_of"]

LOCK_FILE = ".selfcause.lock"
"""The lock file's name in the folder it guards (a dot-file: listings of a run's files skip it)."""
_INFO_LIMIT = 4096
"""The most bytes of a lock file read back for its holder's description."""

_held: dict[tuple[str, int], list] = {}
"""(folder's real path, thread id) -> [nesting depth, descriptor]: the locks this process holds."""
_held_guard = threading.Lock()


class FolderInUse(ValueError):
    """Another process writes the folder (a ValueError: the CLI reports it in one line, exit 2)."""

    def __init__(self, folder: str, holder: dict | None):
        self.folder, self.holder = folder, holder
        super().__init__(f"{folder}: in use by {describe_holder(holder)}; wait for it to end, or stop it")


def describe_holder(holder: dict | None) -> str:
    """``pid 4242 on host (selfcause evolve ...) since 2025-01-02 10:11:12 CET``, or as much as is known."""
    if not holder:
        return "another process"
    text = f"pid {holder.get('pid', '?')} on {holder.get('host', '?')}"
    if holder.get("command"):
        text += f" ({holder['command']})"
    since = holder.get("since")
    if isinstance(since, (int, float)) and not isinstance(since, bool):
        text += " since " + time.strftime("%Y-%m-%d %H:%M:%S %Z", time.localtime(since))
    return text


def _command_line() -> str:
    """This process's command, as a user typed it (``selfcause evolve ...``), clipped to one short line."""
    argv = list(sys.argv) or ["python"]
    first = Path(argv[0]).name
    if first in ("selfcause", "__main__.py") or argv[0].endswith(("selfcause/cli/__main__.py",
                                                                   "selfcause/__main__.py")):
        argv[0] = "selfcause"
    elif argv[0] in ("-c", "-m"):  # python -c CODE: the code is argv's first word no more
        argv[0] = f"python {argv[0]}"
    text = " ".join(argv)
    return text if len(text) <= 160 else text[:157] + "..."


def _read_holder(fd: int) -> dict | None:
    """What the holder wrote into the lock file (None if nothing readable)."""
    try:
        data = os.pread(fd, _INFO_LIMIT, 0)
        holder = json.loads(data.decode("utf-8"))
    except (OSError, ValueError):
        return None
    return holder if isinstance(holder, dict) else None


def holder_of(folder: str | os.PathLike) -> dict | None:
    """The holder of ``folder``'s lock (as :class:`FolderInUse` names it), or None if nobody writes it.

    A look only: the lock is tried and, if free, let go at once; the lock file is not created.
    """
    path = Path(os.fsdecode(folder)) / LOCK_FILE
    try:
        fd = os.open(path, os.O_RDONLY | os.O_CLOEXEC)
    except OSError:
        return None
    try:
        try:
            fcntl.flock(fd, fcntl.LOCK_SH | fcntl.LOCK_NB)
        except BlockingIOError:
            return _read_holder(fd) or {}
        fcntl.flock(fd, fcntl.LOCK_UN)
        return None
    finally:
        os.close(fd)


def _same_file(fd: int, path: Path) -> bool:
    try:
        here, there = os.fstat(fd), path.stat()
    except FileNotFoundError:
        return False
    return (here.st_dev, here.st_ino) == (there.st_dev, there.st_ino)


def _acquire(folder: str, what: str) -> int:
    """An exclusive lock on ``folder``'s lock file, its descriptor, with this process's description in it."""
    path = Path(folder) / LOCK_FILE
    while True:
        fd = os.open(path, os.O_RDWR | os.O_CREAT | os.O_CLOEXEC, 0o644)
        try:
            fcntl.flock(fd, fcntl.LOCK_EX | fcntl.LOCK_NB)
        except BlockingIOError:
            holder = _read_holder(fd)
            os.close(fd)
            raise FolderInUse(folder, holder) from None
        except BaseException:
            os.close(fd)
            raise
        if _same_file(fd, path):  # not a file its last holder removed as we opened it
            break
        os.close(fd)
    try:
        info = {"pid": os.getpid(), "host": socket.gethostname(), "command": what, "since": time.time()}
        os.ftruncate(fd, 0)
        os.pwrite(fd, (json.dumps(info) + "\n").encode("utf-8"), 0)
    except OSError:
        pass  # a full disk: the lock holds all the same, only the holder's description is missing
    return fd


def _release(folder: str, fd: int) -> None:
    path = Path(folder) / LOCK_FILE
    try:
        if _same_file(fd, path):
            path.unlink()  # while still locked, so whoever opened it meanwhile sees it gone
    except OSError:
        pass  # a read-only folder keeps the file; the lock goes with the descriptor all the same
    finally:
        os.close(fd)


@contextlib.contextmanager
def folder_lock(folder: str | os.PathLike, what: str | None = None, *,
                create: bool = False) -> Iterator[None]:
    """Hold ``folder``'s lock for the with block; :class:`FolderInUse` at once if another process holds it.

    ``what`` says what this process does there (default: its command line); a second writer is
    shown it. With create=True a missing folder is made (with its parents) and, if the block fails
    and leaves it empty, removed again. Without it the folder must exist (FileNotFoundError).
    """
    folder = os.fsdecode(folder)
    made = False
    if create and not Path(folder).is_dir():
        try:
            Path(folder).mkdir(parents=True)
            made = True
        except FileExistsError:
            if not Path(folder).is_dir():
                raise NotADirectoryError(errno.ENOTDIR, os.strerror(errno.ENOTDIR), folder) from None
    key = (os.path.realpath(folder), threading.get_ident())
    with _held_guard:
        nested = _held.get(key)
        if nested is not None:
            nested[0] += 1
    if nested is not None:
        try:
            yield
        finally:
            with _held_guard:
                nested[0] -= 1
        return
    try:
        fd = _acquire(folder, what or _command_line())
    except BaseException:
        if made:
            with contextlib.suppress(OSError):
                Path(folder).rmdir()
        raise
    with _held_guard:
        _held[key] = [1, fd]
    try:
        yield
    except BaseException:
        _let_go(key, folder, fd)
        if made:
            with contextlib.suppress(OSError):
                Path(folder).rmdir()  # only if the block left it empty
        raise
    _let_go(key, folder, fd)


def _let_go(key: tuple[str, int], folder: str, fd: int) -> None:
    with _held_guard:
        _held.pop(key, None)
    _release(folder, fd)
