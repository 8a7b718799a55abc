"""What the job-queue tests share: a real `selfcause worker` process, the store as each command opens
it, the small job they run, the run it must equal when nothing stops it, and full and read-only
disks to run them on."""

from __future__ import annotations

import contextlib
import os
import resource
import stat
import subprocess
import sys
import time
from pathlib import Path

from selfcause.evolution.evolve import EvolveConfig, evolve
from selfcause.queue.jobs import JobStore
from selfcause.queue.records import JobSpec

SMALL = dict(interference="squared", lam=0.5, duration=2.0, population_size=12)
RUN_FILES = ("population.json", "history.csv", "best.json")


def start_worker(home, *extra):
    """A worker in its own process, as `selfcause worker` runs it (its stderr in home/worker-*.log)."""
    home.mkdir(parents=True, exist_ok=True)
    with (home / f"worker-{time.monotonic_ns()}.log").open("wb") as log:
        return subprocess.Popen([sys.executable, "-m", "selfcause.cli", "worker", "--home", str(home),
                                 "--threads", "1", *extra], stdout=subprocess.DEVNULL, stderr=log)


def worker_logs(home):
    return "".join(p.read_text() for p in sorted(home.glob("worker-*.log")))


def wait_for(predicate, timeout=60.0, every=0.05):
    deadline = time.monotonic() + timeout
    while time.monotonic() < deadline:
        value = predicate()
        if value:
            return value
        time.sleep(every)
    raise AssertionError("timed out waiting")


def in_store(home, use):
    """``use(store)`` with the store at ``home`` opened for it and closed after, as each command does."""
    store = JobStore(home)
    try:
        return use(store)
    finally:
        store.close()


def state_of(home, job_id):
    return in_store(home, lambda store: store.get(job_id))


def submit(home, *specs: JobSpec) -> list[str]:
    """Queue ``specs`` in the store at ``home``, as `selfcause jobs submit` does."""
    return in_store(home, lambda store: [store.submit(spec) for spec in specs])


def progress_of(home, job_id):
    return in_store(home, lambda store: store.progress(job_id))


def uninterrupted(tmp_path, spec: JobSpec):
    out = tmp_path / "uninterrupted"
    evolve(EvolveConfig(interference=spec.interference, lam=spec.lam, duration=spec.duration,
                        generations=spec.generations, seed=spec.seed, population_size=spec.population_size),
           out)
    return out


# --- full and read-only disks ----------------------------------------------------------------

AS_ROOT = os.geteuid() == 0
"""Root (as CI runs) mounts real file systems for the disk tests; anyone else gets the same fault
another real way: a file-size limit on the process, permissions, or a refused write."""
ADVICE = ("aside", "delete", "remove", "move ")
"""Words no message about the store may hold: the queue holds every job, so it is never to be discarded."""


def selfcause_command(home, *args, limits=None, timeout=300):
    """`selfcause ARGS --home HOME` in its own process, under the resource ``limits`` if given."""
    def apply():
        for which, value in (limits or {}).items():
            resource.setrlimit(which, (value, value))

    return subprocess.run([sys.executable, "-m", "selfcause.cli", *args, "--home", str(home)],
                          capture_output=True, text=True, timeout=timeout,
                          preexec_fn=apply if limits else None)


@contextlib.contextmanager
def tmpfs(folder: Path, size: str):
    """A tmpfs of ``size`` mounted at ``folder`` (root only); yields a function that resizes it."""
    folder.mkdir(parents=True, exist_ok=True)
    subprocess.run(["mount", "-t", "tmpfs", "-o", f"size={size}", "tmpfs", str(folder)], check=True)

    def resize(new_size: str) -> None:
        subprocess.run(["mount", "-o", f"remount,size={new_size}", str(folder)], check=True)

    try:
        yield resize
    finally:
        subprocess.run(["umount", "-l", str(folder)], check=False)


@contextlib.contextmanager
def read_only(folder: Path):
    """``folder`` and everything in it read-only for the block: a read-only bind mount as root (whom
    permissions do not stop), the write permissions taken away otherwise."""
    if AS_ROOT:
        subprocess.run(["mount", "--bind", str(folder), str(folder)], check=True)
        try:
            subprocess.run(["mount", "-o", "remount,bind,ro", str(folder)], check=True)
            yield
        finally:
            subprocess.run(["umount", "-l", str(folder)], check=False)
        return
    modes = {path: path.stat().st_mode for path in [folder, *folder.rglob("*")]}
    for path, mode in modes.items():
        path.chmod(stat.S_IMODE(mode) & ~0o222)
    try:
        yield
    finally:
        for path, mode in modes.items():
            path.chmod(stat.S_IMODE(mode))
