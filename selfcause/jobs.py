"""Background GA runs: a job queue on a diskcache store (the worker: selfcause.jobs_worker).

The store lives in ``$SELFCAUSE_HOME/jobs`` (default ``var/jobs`` in the
repository, git-ignored): ``queue/`` is the diskcache (SQLite) database of job
records and their progress, ``runs/<job id>/`` holds each run's start
population, GA checkpoints and results. The app, `selfcause jobs ...` and any
number of `selfcause worker` processes share it.

States: queued → running → done | failed | cancelled; a failed or cancelled job can be queued
again (:meth:`JobStore.retry`), a done one continued (:meth:`JobStore.extend`). A running job whose
worker dies (SIGKILL, a crash, the app stopped) goes back to queued and the
next worker resumes it from its last GA checkpoint; the GA's resume is exact,
so it ends as if it had never been interrupted.

Claiming a job is one SQLite transaction (``Cache.transact``), so several
workers can share the queue and a job runs once. The worker
(:class:`selfcause.jobs_worker.Worker`, :func:`selfcause.jobs_worker.serve`) is importable from
here too.
"""

from __future__ import annotations

import json
import os
import re
import shutil
import socket
import sqlite3
import time
from dataclasses import asdict, dataclass
from pathlib import Path
from typing import Any

from .folder_lock import holder_of
from .paths import home_dir as default_home
from .queue_errors import JobError, check_writable, guard_store, store_error
from .runspec import DEFAULT_POPULATION_SIZE, MAX_GENERATIONS, MAX_POPULATION, RunSpec, RunSpecError

STATES = ("queued", "running", "done", "failed", "cancelled")
FINISHED = ("done", "failed", "cancelled")

STALE_AFTER = 120.0
"""A worker on another host that has not written for this long is presumed dead (same host: pid check)."""
# MAX_GENERATIONS and MAX_POPULATION, the queue's limits, are selfcause.runspec's (selfcause.cli_evolve
# imports MAX_POPULATION from here); default_home is selfcause.paths.home_dir (pages/evolve.py
# imports it from here).
CURVE_POINTS = 2000
"""The most progress rows the thinned curve (what the Evolve page draws) keeps, whatever the run's length."""
_JOB_FOLDER = re.compile(r"^job-(\d+)$")


_REQUIRED = ("interference", "lam", "duration", "generations", "seed")
_JOB_LABELS = {"start": "start population", "condition": ""}
"""How a job's message names a RunSpecError's field (the field's own name when not listed)."""


@dataclass(frozen=True)
class JobSpec(RunSpec):
    """One GA run as the queue keeps it (what `selfcause evolve` takes), checked before it is queued.

    A :class:`selfcause.runspec.RunSpec` whose population size is given (default
    :data:`DEFAULT_POPULATION_SIZE`; a start population must hold that many), whose mutation None
    means the GA's default, and whose start is 'random' or the path of a population file (copied
    into the job at submission). Its record in the store is ``dataclasses.asdict`` of it.
    """

    population_size: int = DEFAULT_POPULATION_SIZE
    mutation: float | None = None
    start: str = "random"
    """'random', or the path of a population file (copied into the job at submission)."""

    def start_file(self) -> str | None:
        return None if self.start == "random" else self.start

    def check(self) -> JobSpec:
        """This spec, if :meth:`RunSpec.checked` passes it within the queue's limits; else a
        JobError whose message starts with the field's name (as the job's record names it)."""
        try:
            self.checked(max_generations=MAX_GENERATIONS, max_population=MAX_POPULATION)
        except RunSpecError as exc:
            label = _JOB_LABELS.get(exc.field, exc.field)
            raise JobError(f"{label}: {exc.detail}" if label else exc.detail) from None
        return self

    @classmethod
    def from_dict(cls, d: dict) -> JobSpec:
        missing = [name for name in _REQUIRED if name not in d]
        if missing:
            raise JobError(f"job: missing field {missing[0]!r}")
        known = {k: d[k] for k in cls.__dataclass_fields__ if k in d}
        try:
            return cls(**known)
        except TypeError as exc:
            raise JobError(f"job: {exc}") from None


@guard_store
class JobStore:
    """The queue: job records and progress in a diskcache database, run folders beside it.

    Its methods raise :class:`selfcause.queue_errors.StoreUnavailable` (a JobError: one line)
    when the store is full, read-only, busy or damaged, never SQLite's own exceptions.
    """

    def __init__(self, home: str | os.PathLike | None = None):
        import diskcache

        from .queue_disk import JSONOnlyDisk, holds_pickles, migrate_pickled_store

        self.root = Path(home) if home is not None else default_home()
        self.root = self.root / "jobs"
        self.runs = self.root / "runs"
        self.queue = queue = self.root / "queue"

        def open_cache(directory):
            return diskcache.Cache(str(directory), timeout=60, disk=JSONOnlyDisk)

        try:
            self.runs.mkdir(parents=True, exist_ok=True)
            check_writable(queue)  # before SQLite maps a read-only file (SIGBUS, not an error)
            if holds_pickles(queue):  # a queue an earlier selfcause wrote: rewrite it as JSON, once
                with _exclusive(self.root / "queue.migrate.lock"):
                    migrate_pickled_store(queue, open_cache)
            self.cache = open_cache(queue)
        except (sqlite3.Error, OSError, diskcache.Timeout) as exc:
            raise store_error(queue, exc) from None

    def close(self) -> None:
        self.cache.close()

    # --- records ----------------------------------------------------------------------------

    def run_dir(self, job_id: str) -> Path:
        return self.runs / job_id

    def get(self, job_id: str) -> dict:
        if not isinstance(job_id, str):
            raise JobError(f"job: no job {job_id!r}")
        record = self.cache.get(f"job:{job_id}")
        if record is None:
            raise JobError(f"job: no job {job_id!r}")
        return record

    def _put(self, record: dict) -> None:
        self.cache.set(f"job:{record['id']}", record)

    def list(self) -> list[dict]:
        records = [self.cache.get(key) for key in list(self.cache.iterkeys()) if key.startswith("job:")]
        return sorted((r for r in records if r is not None), key=lambda r: r["number"])

    def _highest_run_folder(self) -> int:
        names = (p.name for p in self.runs.iterdir())
        numbers = [int(m.group(1)) for m in map(_JOB_FOLDER.match, names) if m]
        return max(numbers, default=0)

    def submit(self, spec: JobSpec, start_name: str | None = None) -> str:
        """Check the spec, copy its start population into the job, and queue it.

        ``start_name`` is how the job names its start population (default: the file's name), e.g.
        the library name of the population it starts from.

        A job's number is above the store's counter and above every job folder on disk, and its
        folder is created exclusively: a lost or emptied store never hands out the id of a run
        that exists, and a submit never deletes anything.
        """
        spec.check()
        with self.cache.transact():
            number = max(int(self.cache.get("counter", 0)), self._highest_run_folder()) + 1
            while True:
                job_id = f"job-{number:04d}"
                run_dir = self.run_dir(job_id)
                try:
                    run_dir.mkdir(parents=True)
                    break
                except FileExistsError:
                    number += 1
            self.cache.set("counter", number)
            stored = asdict(spec)
            if not spec.psi:  # job records of built-in conditions stay as they were
                del stored["psi"]
            if spec.optimizer == "microbial":  # and so do the records of GA jobs
                del stored["optimizer"]
            if spec.start != "random":
                try:
                    shutil.copyfile(spec.start, run_dir / "start.json")
                except OSError:
                    shutil.rmtree(run_dir, ignore_errors=True)  # the empty folder made just now
                    raise
                stored["start"] = str(run_dir / "start.json")
                stored["start_name"] = start_name or Path(spec.start).name
            record = {"id": job_id, "number": number, "state": "queued", "spec": stored,
                      "submitted": time.time(), "started": None, "finished": None, "error": None,
                      "worker": None, "heartbeat": None, "cancel": False, "generation": 0,
                      "best": None, "result": None, "resumed": 0, "claims": 0, "chunks": 0,
                      "uid": os.urandom(6).hex()}
            self._put(record)
        return job_id

    def cancel(self, job_id: str) -> dict:
        """A queued job is cancelled at once; a running one is stopped by its worker within a generation."""
        with self.cache.transact():
            record = self.get(job_id)
            if record["state"] == "queued":
                record.update(state="cancelled", finished=time.time())
            elif record["state"] == "running":
                record["cancel"] = True
            self._put(record)
        return record

    def extend(self, job_id: str, more: int) -> dict:
        """Continue a finished (done) job for ``more`` generations: it is queued again with the larger
        total, and a worker resumes it from its final checkpoint. The GA's resume is exact, so the
        extended run is, bit for bit, the run that asked for the total from the start; its best genome
        goes into the library as a new entry (the earlier result stays). Returns the record."""
        if isinstance(more, bool) or not isinstance(more, int) or more < 1:
            raise JobError(f"generations: continue for a whole number >= 1 of generations, got {more!r}")
        with self.cache.transact():
            record = self.get(job_id)
            if record["state"] != "done":
                raise JobError(f"{job_id}: only a finished (done) run can be continued; "
                               f"it is {record['state']}")
            total = int(record["spec"]["generations"]) + more
            if total > MAX_GENERATIONS:
                raise JobError(f"generations: at most {MAX_GENERATIONS:,} in all; {job_id} has "
                               f"{record['spec']['generations']:,} already")
            earlier = list(record.get("earlier_results") or [])
            if record["result"]:
                earlier.append(dict(record["result"], generations=record["spec"]["generations"]))
            record.update(state="queued", finished=None, error=None, result=None, cancel=False,
                          spec=dict(record["spec"], generations=total), earlier_results=earlier,
                          extended=int(record.get("extended", 0)) + 1)
            self._put(record)
        return record

    def retry(self, job_id: str) -> dict:
        """Queue a failed or cancelled job again (after a full disk, a damaged file mended...): a
        worker resumes it from its run folder's last checkpoint, so it ends with the very files of a
        run never stopped (one that never checkpointed starts afresh). Returns the record."""
        with self.cache.transact():
            record = self.get(job_id)
            if record["state"] not in ("failed", "cancelled"):
                hint = "; a done job is continued with `selfcause jobs continue`" \
                    if record["state"] == "done" else ""
                raise JobError(f"{job_id}: only a failed or cancelled job can be retried; it is "
                               f"{record['state']}{hint}")
            record.update(state="queued", finished=None, error=None, cancel=False, worker=None,
                          retried=int(record.get("retried", 0)) + 1)
            self._put(record)
        return record

    def best_genome(self, job_id: str) -> dict | None:
        """The running job's current best genome, as its worker last posted it:
        ``{"generation", "fitness", "genome": genome-file dict}``, or None before the first."""
        return self.cache.get(f"best:{job_id}")

    def progress(self, job_id: str) -> list[dict]:
        """Per-generation rows: generation, best, median, mean, diversity (every one, in order)."""
        chunks = self.get(job_id).get("chunks", 0)
        rows: list[dict] = []
        for k in range(chunks):
            rows.extend(self.cache.get(f"progress:{job_id}:{k}", []))
        return rows

    def curve(self, job_id: str) -> list[dict]:
        """At most :data:`CURVE_POINTS` + 1 progress rows, evenly thinned, always ending with the latest."""
        return list(self.cache.get(f"curve:{job_id}", []))

    # --- what workers do ---------------------------------------------------------------------

    def claim(self, worker: dict) -> dict | None:
        """Atomically take the oldest queued job, or None."""
        with self.cache.transact():
            for record in self.list():
                if record["state"] == "queued":
                    record.update(state="running", worker=worker, heartbeat=time.time(),
                                  started=record["started"] or time.time(), claims=record["claims"] + 1)
                    self._put(record)
                    return record
        return None

    def requeue_stale(self, now: float | None = None) -> list[str]:
        """Running jobs whose worker is gone go back to the queue (to resume from their checkpoint)."""
        now = time.time() if now is None else now
        requeued = []
        with self.cache.transact():
            for record in self.list():
                if record["state"] != "running":
                    continue
                if _worker_alive(record["worker"], record["heartbeat"], now) \
                        or holder_of(self.run_dir(record["id"]) / "ga") is not None:
                    continue  # alive, or its run folder is still locked (a quiet worker elsewhere)
                self._release(record)
                requeued.append(record["id"])
        return requeued

    def _release(self, record: dict) -> None:
        if record["cancel"]:
            record.update(state="cancelled", finished=time.time(), worker=None)
        else:
            record.update(state="queued", worker=None, resumed=record["resumed"] + 1)
        self._put(record)

    def heartbeat(self, job_id: str, worker: dict, rows: list[dict], curve: list[dict] | None = None,
                  best: dict | None = None) -> bool:
        """Append progress rows (one new chunk: the cost is the batch's, not the run's), the thinned
        curve and the current best genome (see :meth:`best_genome`), and refresh the heartbeat;
        False if the job should stop."""
        with self.cache.transact():
            record = self.get(job_id)
            if record["state"] != "running" or record["worker"] != worker:
                return False  # requeued or taken over meanwhile: this worker must let go
            if rows:
                chunk = record.get("chunks", 0)
                self.cache.set(f"progress:{job_id}:{chunk}", rows)
                record.update(chunks=chunk + 1, generation=rows[-1]["generation"], best=rows[-1]["best"])
            if curve is not None:
                self.cache.set(f"curve:{job_id}", curve)
            if best is not None:
                self.cache.set(f"best:{job_id}", best)
            record["heartbeat"] = time.time()
            self._put(record)
            return not record["cancel"]

    def set_progress(self, job_id: str, rows: list[dict], curve: list[dict] | None = None) -> None:
        """Replace a job's progress (a resumed run restarts it from its checkpoint's history)."""
        size = 10_000
        with self.cache.transact():
            record = self.get(job_id)
            for k in range(record.get("chunks", 0)):
                self.cache.delete(f"progress:{job_id}:{k}")
            chunks = [rows[i:i + size] for i in range(0, len(rows), size)]
            for k, chunk in enumerate(chunks):
                self.cache.set(f"progress:{job_id}:{k}", chunk)
            self.cache.set(f"curve:{job_id}", curve if curve is not None else Curve(rows).rows())
            record["chunks"] = len(chunks)
            self._put(record)

    def finish(self, job_id: str, worker: dict, state: str, error: str | None = None,
               result: dict | None = None) -> None:
        with self.cache.transact():
            record = self.get(job_id)
            if record["worker"] != worker:
                return
            record.update(state=state, finished=time.time(), error=error, result=result, worker=None)
            self._put(record)

    def release(self, job_id: str, worker: dict) -> None:
        """This worker stops (SIGTERM, app closed): back to the queue, or cancelled if asked."""
        with self.cache.transact():
            record = self.get(job_id)
            if record["worker"] == worker and record["state"] == "running":
                self._release(record)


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


def _worker_alive(worker: dict | None, heartbeat: float | None, now: float) -> bool:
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


class Curve:
    """A progress curve thinned to at most :data:`CURVE_POINTS` rows, in O(1) per row on average.

    It keeps every row whose generation is 1 modulo the stride; when that exceeds the limit the
    stride doubles and every other kept row goes. The latest row is always shown too.
    """

    def __init__(self, rows=(), limit: int = CURVE_POINTS):
        self.limit, self.stride, self.kept, self.last = limit, 1, [], None
        for row in rows:
            self.add(row)

    def add(self, row: dict) -> None:
        self.last = row
        if (row["generation"] - 1) % self.stride == 0:
            self.kept.append(row)
            if len(self.kept) > self.limit:
                self.stride *= 2
                self.kept = [r for r in self.kept if (r["generation"] - 1) % self.stride == 0]

    def rows(self) -> list[dict]:
        if self.last is not None and (not self.kept or self.kept[-1] is not self.last):
            return [*self.kept, self.last]
        return list(self.kept)



def describe(record: dict) -> dict[str, Any]:
    """A flat, printable summary of a job record."""
    spec = record["spec"]
    return {"id": record["id"], "state": record["state"], "interference": spec["interference"],
            "lam": spec["lam"], "duration": spec["duration"],
            "generation": f"{record['generation']}/{spec['generations']}", "seed": spec["seed"],
            "best": record["best"], "error": record["error"],
            "solution": (record["result"] or {}).get("solution_id")}


def dumps(record: dict) -> str:
    return json.dumps(record, indent=1, default=str)


_WORKER_NAMES = frozenset({"Worker", "serve", "HEARTBEAT_EVERY", "run_job_evolution"})


def __getattr__(name: str) -> Any:
    if name in _WORKER_NAMES:  # selfcause.jobs_worker imports this module, so it is read on first use
        from . import jobs_worker

        return getattr(jobs_worker, name)
    raise AttributeError(f"module {__name__!r} has no attribute {name!r}")
