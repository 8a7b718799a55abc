"""Whether a job's worker still lives: its identity (pid, host, process start) and the checks on it."""

from __future__ import annotations

import os
import socket
from pathlib import Path

STALE_AFTER = 120.0
"""A worker on another host that has not written for this long is presumed dead (same host: pid check)."""


def _process_start(pid: int) -> str | None:
    """The kernel's start time of a process, so a reused pid is not mistaken for a live worker."""
    try:
        with Path(f"/proc/{pid}/stat").open() as fh:
            return fh.read().rsplit(")", 1)[1].split()[19]
    except (OSError, IndexError):
        return None


def worker_identity() -> dict:
    pid = os.getpid()
    return {"pid": pid, "host": socket.gethostname(), "started": _process_start(pid),
            "token": os.urandom(6).hex()}


def worker_alive(worker: dict | None, heartbeat: float | None, now: float) -> bool:
    """On this host, whether the worker process still exists; elsewhere, whether it wrote lately."""
    if not worker:
        return False
    if worker.get("host") != socket.gethostname():
        return now - (heartbeat or 0) < STALE_AFTER
    pid = int(worker["pid"])
    try:
        os.kill(pid, 0)
    except ProcessLookupError:
        return False
    except PermissionError:
        pass
    if _is_zombie(pid):
        return False  # dead, only not yet reaped by its parent
    return worker.get("started") is None or _process_start(pid) == worker["started"]


def _is_zombie(pid: int) -> bool:
    try:
        with Path(f"/proc/{pid}/stat").open() as fh:
            return fh.read().rsplit(")", 1)[1].split()[0] in ("Z", "X")
    except (OSError, IndexError):
        return False
