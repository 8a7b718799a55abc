"""One run of a sweep, as a Dask worker executes it, and the sweep folder's per-run files.

A sweep folder DIR holds ``runs/<name>/`` (exactly the folder ``selfcause evolve``
writes) and ``status/<name>.json``, written atomically when an attempt at the run
ends::

    {"status": "done" | "failed" | "stopped", "seconds": wall seconds,
     "error": "one line" (failed only), "generation": generations done}

``seconds`` adds up every attempt that ended (a done, failed or stopped one; an
attempt whose worker was killed is not counted). A status of the form
``"failed: ERROR"`` (the census driver's spelling) reads as failed with that error.

This module is imported by the worker processes: it imports numba (through
selfcause.evolution.evolve) only inside :func:`run_one`, after the thread count is set.
"""

from __future__ import annotations

import json
import os
import sys
import time
from collections.abc import Callable
from dataclasses import dataclass, fields
from pathlib import Path
from typing import Any

from selfcause.core.atomic import write_bytes_atomic
from selfcause.evolution.runspec import RunSpec

RUNS = "runs"
STATUS = "status"
STOP_CHECK_SECONDS = 0.5
"""How often a running task asks the scheduler whether the sweep was stopped (Ctrl+C)."""


@dataclass(frozen=True)
class SweepRun(RunSpec):
    """One point of a sweep's grid: the arguments of one ``selfcause evolve`` (population_size None:
    a start file's size, or the default)."""

    start_sha256: str | None = None
    """sha256 of the start file's bytes when the sweep was checked: a task refuses a changed file."""

    @property
    def name(self) -> str:
        return run_name(self.interference, self.lam, self.duration, self.seed, self.optimizer)

    def config(self):
        from selfcause.evolution.evolve import EvolveConfig

        return EvolveConfig(**{f.name: getattr(self, f.name) for f in fields(RunSpec)})


def run_name(interference: str, lam: float, duration: float, seed: int, optimizer: str = "microbial") -> str:
    """The run folder's name, e.g. ``sigmoid-lam0.5-T10-s3`` (``sigmoid-lam0.5-T10-s3-cmaes`` for CMA-ES)."""
    suffix = "" if optimizer == "microbial" else f"-{optimizer}"
    return f"{interference}-lam{float(lam):g}-T{float(duration):g}-s{seed}{suffix}"


def run_dir(sweep_dir: str, name: str) -> str:
    return str(Path(sweep_dir) / RUNS / name)


def status_path(sweep_dir: str, name: str) -> str:
    return str(Path(sweep_dir) / STATUS / (name + ".json"))


def read_status(sweep_dir: str, name: str) -> dict | None:
    """The run's status file as {"status": "done"|"failed"|"stopped", "seconds", "error"}, or None."""
    from selfcause.core.regular_file import SMALL_JSON_LIMIT, read_regular_file

    try:
        data = json.loads(read_regular_file(status_path(sweep_dir, name), SMALL_JSON_LIMIT))
    except (OSError, ValueError, RecursionError):
        return None
    if not isinstance(data, dict) or not isinstance(data.get("status"), str):
        return None
    status, error = data["status"], data.get("error")
    if status.startswith("failed:"):  # the census driver's "failed: <repr>"
        status, error = "failed", error or status[len("failed:"):].strip()
    seconds = data.get("seconds")
    seconds = float(seconds) if isinstance(seconds, (int, float)) and not isinstance(seconds, bool) else None
    return {"status": status, "seconds": seconds, "error": error}


def write_status(sweep_dir: str, name: str, status: str, seconds: float | None, error: str | None = None,
                 generation: int | None = None) -> None:
    (Path(sweep_dir) / STATUS).mkdir(parents=True, exist_ok=True)
    record = {"status": status, "seconds": seconds, "generation": generation}
    if error is not None:
        record["error"] = error
    write_bytes_atomic(status_path(sweep_dir, name), (json.dumps(record) + "\n").encode("utf-8"))


def one_line(exc: BaseException) -> str:
    return f"{type(exc).__name__}: " + " ".join((str(exc) or "").split())


def use_numba_threads(threads: int) -> None:
    """Give this task ``threads`` Numba threads, in any worker process.

    Before numba is imported, NUMBA_NUM_THREADS sizes the process's pool (a
    LocalCluster sets it in the worker's environment already); afterwards
    numba.set_num_threads limits this thread's parallel kernels, so a
    worker started by hand with more cores still runs each task on ``threads``.
    """
    if "numba" not in sys.modules:
        os.environ["NUMBA_NUM_THREADS"] = str(threads)
    import numba

    numba.set_num_threads(min(threads, numba.config.NUMBA_NUM_THREADS))


class StopWhenSet:
    """An evolve hook that ends the run (with a checkpoint) once the sweep's Dask Event is set."""

    def __init__(self, event_name: str):
        from distributed import Event

        self.event = Event(event_name)
        self.next_check = time.monotonic() + STOP_CHECK_SECONDS

    def stopped(self) -> bool:
        return self.event.is_set()

    def __call__(self, stats, state) -> bool:
        now = time.monotonic()
        if now < self.next_check:
            return True
        self.next_check = now + STOP_CHECK_SECONDS
        try:
            return not self.event.is_set()
        except Exception:  # the scheduler is gone (the sweep with it): stop with a checkpoint
            return False


def dask_setup(worker) -> None:
    """Worker preload of a sweep's LocalCluster: Ctrl+C is the sweep's to handle, not the workers'.

    A terminal sends SIGINT to the whole process group, the spawned workers
    included; ignored there, the sweep's own process asks every task to stop at
    a checkpoint instead of the workers dying mid-task.
    """
    import signal

    signal.signal(signal.SIGINT, signal.SIG_IGN)


def _file_sha256(path: str) -> str:
    import hashlib

    return hashlib.sha256(Path(path).read_bytes()).hexdigest()


def remove_stale_temporaries(folder: str) -> None:
    """Temporary files a killed attempt left half-written (atomic writes never got to rename them)."""
    for path in Path(folder).glob(".*.tmp"):
        path.unlink()


def read_finished(folder: str | os.PathLike) -> tuple[dict, dict]:
    """The metadata of a finished run's population.json and best.json, both read back whole and
    checked as genome files are; OSError or GenomeFileError (naming the file) if either is missing
    or damaged."""
    from selfcause.core.regular_file import JSON_LIMIT, read_regular_file
    from selfcause.evolution.run_folder import BEST_FILE, POPULATION_FILE
    from selfcause.genomes.files import parse_genome_text, parse_population_text

    metas = []
    for name, parse in ((POPULATION_FILE, parse_population_text), (BEST_FILE, parse_genome_text)):
        try:
            text = read_regular_file(Path(folder) / name, JSON_LIMIT)
        except FileNotFoundError:
            raise
        except OSError as exc:
            raise OSError(f"{name}: cannot read it ({exc.strerror or exc})") from None
        metas.append(parse(text, name).meta)
    return metas[0], metas[1]


def finished_files(folder: str | os.PathLike) -> tuple[dict, dict] | None:
    """:func:`read_finished`, or None if the run has not finished or its result files are damaged
    (a resume then writes them again from the run's final checkpoint)."""
    from selfcause.genomes.checks import GenomeFileError

    try:
        return read_finished(folder)
    except (OSError, GenomeFileError):
        return None


def run_one(spec: SweepRun, sweep_dir: str, threads: int = 1, stop_event: str | None = None,
            started_event: str | None = None) -> dict:
    """Run (or continue from its checkpoint) one run of a sweep; the Dask task.

    A run whose population.json and best.json read back whole is finished: returned as done
    without work. Otherwise :func:`selfcause.evolution.evolve.evolve` runs it, with resume=True when its
    folder holds a checkpoint (so a task rescheduled after its worker was killed continues where
    the last checkpoint left it, and a finished run whose result files are damaged or missing
    writes them again, the very bytes, from its final checkpoint). The task holds the run folder's
    lock throughout (:mod:`selfcause.core.folder_lock`); a folder another process writes is left alone,
    nothing written, and returned as failed with ``busy`` set. ``started_event`` names a Dask Event
    set just before the run starts, so the sweep can tell a run that died from one that never ran.
    Never raises for a run's own error: the error is written to the status file and returned.
    """
    from selfcause.core.folder_lock import FolderInUse, folder_lock

    name, folder = spec.name, run_dir(sweep_dir, spec.name)
    if finished_files(folder) is not None:
        return {"name": name, "status": "done", "skipped": True}
    hook = StopWhenSet(stop_event) if stop_event else None
    if hook is not None and hook.stopped():  # queued when the sweep was stopped: leave it untouched
        return {"name": name, "status": "stopped", "skipped": True}
    use_numba_threads(threads)
    try:
        with folder_lock(folder, f"a sweep's run {name} (a Dask task)", create=True):
            return _attempt(spec, sweep_dir, folder, hook, started_event)
    except FolderInUse as exc:
        return {"name": name, "status": "failed", "busy": True, "error": one_line(exc), "skipped": True}


def _attempt(spec: SweepRun, sweep_dir: str, folder: str, hook, started_event: str | None) -> dict:
    """One attempt at the run, its folder locked: evolve (or resume) it and write its status file."""
    from selfcause.evolution.evolve import evolve
    from selfcause.evolution.run_folder import has_checkpoint

    def attempt():
        if spec.start is not None and spec.start_sha256 is not None \
                and _file_sha256(spec.start) != spec.start_sha256:
            raise ValueError(f"{spec.start}: the start population changed since the sweep began")
        resume = has_checkpoint(folder)
        if resume:
            remove_stale_temporaries(folder)
        if started_event:
            from distributed import Event

            Event(started_event).set()
        return evolve(spec.config(), folder, resume=resume, hook=hook)

    return timed_attempt(sweep_dir, spec.name, attempt)


def timed_attempt(sweep_dir: str, name: str, attempt: Callable[[], Any]) -> dict:
    """Make an attempt at the run ``name`` and write its status file; the task's reply.

    ``attempt()`` returns the run's :class:`selfcause.evolution.evolve.EvolveResult` (done, or stopped at a
    checkpoint), or None if the sweep was stopped before it began (then nothing is written). The
    status file's seconds add this attempt's to those of the attempts before. Never raises for the
    run's own error: the attempt is recorded as failed with the error in one line.
    """
    spent = (read_status(sweep_dir, name) or {}).get("seconds") or 0.0
    started = time.perf_counter()
    status, error, generation = "failed", None, None
    try:
        result = attempt()
        if result is None:
            return {"name": name, "status": "stopped", "skipped": True}
        status, generation = ("done" if result.completed else "stopped"), result.generation
    except Exception as exc:  # a run's failure is recorded; the sweep (or study) goes on
        error = one_line(exc)
    seconds = spent + time.perf_counter() - started
    write_status(sweep_dir, name, status, seconds, error, generation)
    return {"name": name, "status": status, "seconds": seconds, "error": error, "skipped": False}
