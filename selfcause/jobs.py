"""Background GA runs: a job queue on a diskcache store, and the worker that runs it.

The store lives in ``$SELFCAUSE_HOME/jobs`` (default ``var/jobs`` in the
repository, git-ignored): ``queue/`` is the diskcache (SQLite) database of job
records and their progress, ``runs/<job id>/`` holds each run's start
population, GA checkpoints and results. The app, `selfcause jobs ...` and any
number of `selfcause worker` processes share it.

States: queued → running → done | failed | cancelled. A running job whose
worker dies (SIGKILL, a crash, the app stopped) goes back to queued and the
next worker resumes it from its last GA checkpoint; the GA's resume is exact,
so it ends as if it had never been interrupted.

Claiming a job is one SQLite transaction (``Cache.transact``), so several
workers can share the queue and a job runs once.
"""

from __future__ import annotations

import json
import math
import os
import re
import shutil
import signal
import socket
import sqlite3
import threading
import time
from dataclasses import asdict, dataclass
from pathlib import Path
from typing import Any

STATES = ("queued", "running", "done", "failed", "cancelled")
FINISHED = ("done", "failed", "cancelled")

HEARTBEAT_EVERY = 0.5
"""Seconds between a running job's progress flushes (progress is batched, not per generation)."""
STALE_AFTER = 120.0
"""A worker on another host that has not written for this long is presumed dead (same host: pid check)."""
MAX_GENERATIONS = 1_000_000
MAX_POPULATION = 1000
CURVE_POINTS = 2000
"""The most progress rows the thinned curve (what the Evolve page draws) keeps, whatever the run's length."""
_JOB_FOLDER = re.compile(r"^job-(\d+)$")


class JobError(ValueError):
    """A refused submission or an unknown job: one line, naming the field."""


def default_home() -> Path:
    """``$SELFCAUSE_HOME``, else ``var/`` in a checkout, else the per-user data folder (selfcause.paths)."""
    from .paths import home_dir

    return home_dir()


@dataclass(frozen=True)
class JobSpec:
    """One GA run: what `selfcause evolve` takes, checked before it is queued."""

    interference: str
    lam: float
    duration: float
    generations: int
    seed: int
    population_size: int = 50
    mutation: float | None = None
    start: str = "random"
    """'random', or the path of a population file (copied into the job at submission)."""
    psi: str = ""
    """The expression of ψ(m) when interference is 'custom'."""

    def check(self) -> JobSpec:
        from .params import INTERFERENCE_KINDS
        from .sim import Condition

        if self.interference not in INTERFERENCE_KINDS + ("custom",):
            raise JobError(f"interference: unknown kind {self.interference!r}; choose one of "
                           + ", ".join(INTERFERENCE_KINDS) + " or custom")
        try:
            Condition(self.interference, self.lam, self.duration, psi=self.psi)
        except ValueError as exc:
            raise JobError(str(exc)) from None
        for name, value, low, high in (("generations", self.generations, 1, MAX_GENERATIONS),
                                       ("population_size", self.population_size, 2, MAX_POPULATION)):
            if isinstance(value, bool) or not isinstance(value, int) or not low <= value <= high:
                raise JobError(f"{name}: must be a whole number from {low} to {high}, got {value!r}")
        if self.population_size % 2:
            raise JobError(f"population_size: must be even, got {self.population_size}")
        if isinstance(self.seed, bool) or not isinstance(self.seed, int) or self.seed < 0:
            raise JobError(f"seed: must be a whole number >= 0, got {self.seed!r}")
        if self.mutation is not None and not (isinstance(self.mutation, (int, float))
                                              and math.isfinite(self.mutation) and 0 < self.mutation <= 1):
            raise JobError(f"mutation: must be a number in (0, 1], got {self.mutation!r}")
        if self.start != "random":
            from .genome import GenomeFileError, load_population

            try:
                population = load_population(self.start)
            except GenomeFileError as exc:
                raise JobError(f"start population: {exc}") from None
            if len(population) != self.population_size:
                raise JobError(f"start population: {self.start} holds {len(population)} genomes, "
                               f"but population_size is {self.population_size}")
        return self

    @classmethod
    def from_dict(cls, d: dict) -> JobSpec:
        known = {k: d[k] for k in cls.__dataclass_fields__ if k in d}
        try:
            return cls(**known)
        except TypeError as exc:
            raise JobError(f"job: {exc}") from None


class JobStore:
    """The queue: job records and progress in a diskcache database, run folders beside it."""

    def __init__(self, home: str | os.PathLike | None = None):
        import diskcache

        from .queue_disk import JSONOnlyDisk, holds_pickles, migrate_pickled_store

        self.root = Path(home) if home is not None else default_home()
        self.root = self.root / "jobs"
        self.runs = self.root / "runs"
        self.runs.mkdir(parents=True, exist_ok=True)
        queue = self.root / "queue"

        def open_cache(directory):
            return diskcache.Cache(str(directory), timeout=60, disk=JSONOnlyDisk)

        try:
            if holds_pickles(queue):  # a queue an earlier selfcause wrote: rewrite it as JSON, once
                with _exclusive(self.root / "queue.migrate.lock"):
                    migrate_pickled_store(queue, open_cache)
            self.cache = open_cache(queue)
        except sqlite3.DatabaseError as exc:
            raise damaged_store(queue, exc) from None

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
        numbers = [int(m.group(1)) for m in map(_JOB_FOLDER.match, os.listdir(self.runs)) if m]
        return max(numbers, default=0)

    def submit(self, spec: JobSpec) -> str:
        """Check the spec, copy its start population into the job, and queue it.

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
            if spec.start != "random":
                try:
                    shutil.copyfile(spec.start, run_dir / "start.json")
                except OSError:
                    shutil.rmtree(run_dir, ignore_errors=True)  # the empty folder made just now
                    raise
                stored["start"] = str(run_dir / "start.json")
                stored["start_name"] = os.path.basename(spec.start)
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
                if _worker_alive(record["worker"], record["heartbeat"], now):
                    continue
                self._release(record)
                requeued.append(record["id"])
        return requeued

    def _release(self, record: dict) -> None:
        if record["cancel"]:
            record.update(state="cancelled", finished=time.time(), worker=None)
        else:
            record.update(state="queued", worker=None, resumed=record["resumed"] + 1)
        self._put(record)

    def heartbeat(self, job_id: str, worker: dict, rows: list[dict], curve: list[dict] | None = None) -> bool:
        """Append progress rows (one new chunk: the cost is the batch's, not the run's) and the thinned
        curve, and refresh the heartbeat; False if the job should stop."""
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
        with open(f"/proc/{pid}/stat") as fh:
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
        with open(f"/proc/{pid}/stat") as fh:
            return fh.read().rsplit(")", 1)[1].split()[0] in ("Z", "X")
    except (OSError, IndexError):
        return False


class _exclusive:
    """An exclusive advisory lock on ``path`` (POSIX flock) for the duration of a with block."""

    def __init__(self, path: Path):
        self.path = path

    def __enter__(self):
        import fcntl

        self.handle = open(self.path, "a+")  # noqa: SIM115 - closed in __exit__
        fcntl.flock(self.handle, fcntl.LOCK_EX)
        return self

    def __exit__(self, *_exc):
        import fcntl

        fcntl.flock(self.handle, fcntl.LOCK_UN)
        self.handle.close()


def damaged_store(where: Path, exc: BaseException) -> JobError:
    """The one line a damaged queue database gives (the run folders beside it are untouched)."""
    return JobError(f"{where}: the job queue database is damaged ({' '.join(str(exc).split())}); "
                    f"move that folder aside to start an empty queue (run folders are kept)")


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


def _one_line(exc: BaseException) -> str:
    return " ".join(str(exc).split()) or type(exc).__name__


def _row(stats) -> dict:
    """One progress row from the GA's per-generation statistics."""
    return {"generation": int(stats.generation), "best": float(stats.best), "median": float(stats.median),
            "mean": float(stats.mean), "diversity": float(stats.diversity)}


# --- the worker ------------------------------------------------------------------------------

class Worker:
    """Runs queued jobs one at a time until told to stop."""

    def __init__(self, store: JobStore, poll: float = 0.5, parent_pid: int | None = None):
        self.store = store
        self.poll = poll
        self.parent_pid = parent_pid
        self.stopping = threading.Event()
        self.identity = worker_identity()

    def stop(self, *_args) -> None:
        self.stopping.set()

    def _parent_gone(self) -> bool:
        return self.parent_pid is not None and os.getppid() != self.parent_pid

    def run(self, once: bool = False) -> int:
        """Serve the queue; with once=True, run what is queued now and return. Returns jobs run."""
        ran = 0
        while not self.stopping.is_set():
            if self._parent_gone():
                break
            self.store.requeue_stale()
            record = self.store.claim(self.identity)
            if record is None:
                if once:
                    break
                self.stopping.wait(self.poll)
                continue
            self.run_job(record)
            ran += 1
        return ran

    def run_job(self, record: dict) -> None:
        """Run one claimed job. Whatever goes wrong with it (a damaged checkpoint, a bad spec, a
        full disk) ends it as failed with a one-line reason; the worker goes on with the queue."""
        job_id = record["id"]
        try:
            self._run_claimed(record)
        except Exception as exc:
            self.store.finish(job_id, self.identity, "failed", error=_one_line(exc))

    def _run_claimed(self, record: dict) -> None:
        from . import evolve as evolution

        job_id = record["id"]
        spec = JobSpec.from_dict(record["spec"])
        run_dir = self.store.run_dir(job_id)
        out_dir = run_dir / "ga"
        resume = evolution.has_checkpoint(out_dir)
        if resume:  # the checkpoint's history is what the store's progress must say
            rows = [_row(s) for s in evolution.read_checkpoint(out_dir)[2]]
        else:
            if out_dir.exists():
                shutil.rmtree(out_dir)  # this job's own output from before its first checkpoint
            rows = []
        curve = Curve(rows)
        self.store.set_progress(job_id, rows, curve.rows())
        pending: list[dict] = []
        last_flush = [time.monotonic()]

        def flush() -> bool:
            keep_going = self.store.heartbeat(job_id, self.identity, pending, curve.rows())
            pending.clear()
            last_flush[0] = time.monotonic()
            return keep_going

        def hook(stats, _state):
            """Batch progress into the store; False stops the run at a fresh checkpoint."""
            row = _row(stats)
            pending.append(row)
            curve.add(row)
            stop = self.stopping.is_set() or self._parent_gone()
            if stop or time.monotonic() - last_flush[0] >= HEARTBEAT_EVERY:
                return flush() and not stop
            return True

        outcome = evolution.run_job_evolution(spec, out_dir, resume=resume, hook=hook)
        if not (flush() and outcome.completed):
            self.store.release(job_id, self.identity)  # cancelled, or back to the queue to resume
            return
        try:
            result = self._publish(record, spec, out_dir)
        except Exception as exc:
            raise JobError(f"publishing the result: {_one_line(exc)}") from None
        self.store.finish(job_id, self.identity, "done", result=result)

    def _publish(self, record: dict, spec: JobSpec, out_dir: Path) -> dict:
        """Put the run's best genome into the solution library, once.

        The solution's id is fixed by the job (its id and the random uid drawn at submission), so a
        worker that dies after publishing and before finishing, and the worker that resumes the job,
        publish the same entry: the second publish finds it and adds nothing.
        """
        job_id = record["id"]
        from .genome import load_genome, load_population
        from .library import Library

        population = load_population(out_dir / "population.json")
        best = load_genome(out_dir / "best.json")
        provenance = {"job": job_id, "interference": spec.interference, "lam": spec.lam,
                      "duration": spec.duration, "generations": spec.generations, "seed": spec.seed,
                      "population_size": spec.population_size,
                      "start": os.path.basename(spec.start) if spec.start != "random" else "random"}
        condition = {"interference": spec.interference, "lam": spec.lam, "duration": spec.duration}
        if spec.psi:
            provenance["psi"] = condition["psi"] = spec.psi
        fitness = population.meta.get("fitness") or [None]
        library = Library(home=self.store.root.parent)
        uid = record.get("uid") or f"{int(record['submitted'] * 1e6):x}"
        solution_id = library.add_solution(
            best, source="evolved", provenance=provenance, solution_id=f"evolved-{job_id}-{uid}",
            name=f"{job_id} {spec.interference} λ={spec.lam:g}",
            condition=condition,
            fitness=fitness[0])
        return {"solution_id": solution_id, "clock_fitness": fitness[0],
                "population": str(out_dir / "population.json")}


def serve(home=None, threads: int | None = None, once: bool = False, parent_pid: int | None = None,
          poll: float = 0.5) -> int:
    """Run a worker in this process until SIGTERM/SIGINT (or, with once, until the queue is empty)."""
    if threads is not None:
        import numba

        numba.set_num_threads(max(1, min(int(threads), numba.config.NUMBA_NUM_THREADS)))
    store = JobStore(home)
    worker = Worker(store, poll=poll, parent_pid=parent_pid)
    previous = {sig: signal.signal(sig, worker.stop) for sig in (signal.SIGTERM, signal.SIGINT)}
    try:
        return worker.run(once=once)
    finally:
        for sig, handler in previous.items():
            signal.signal(sig, handler)
        store.close()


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
