"""Background GA runs: a job queue on a diskcache store (the worker: selfcause.queue.worker).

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
workers can share the queue and a job runs once. A job's record and its spec
(:class:`selfcause.queue.records.JobSpec`) are :mod:`selfcause.queue.records`'; whether a worker
lives, :mod:`selfcause.queue.liveness`'; the worker itself (:class:`selfcause.queue.worker.Worker`,
:func:`selfcause.queue.worker.serve`) uses this store.
"""

from __future__ import annotations

import os
import re
import shutil
import sqlite3
import time
from pathlib import Path

from selfcause.core.folder_lock import holder_of
from selfcause.core.paths import home_dir
from selfcause.evolution.runspec import MAX_GENERATIONS
from selfcause.queue.curve import Curve
from selfcause.queue.errors import JobError, check_writable, guard_store, store_error
from selfcause.queue.liveness import worker_alive
from selfcause.queue.records import JobSpec, new_record

_JOB_FOLDER = re.compile(r"^job-(\d+)$")


@guard_store
class JobStore:
    """The queue: job records and progress in a diskcache database, run folders beside it.

    Its methods raise :class:`selfcause.queue.errors.StoreUnavailable` (a JobError: one line)
    when the store is full, read-only, busy or damaged, never SQLite's own exceptions.
    """

    def __init__(self, home: str | os.PathLike | None = None):
        import diskcache

        from selfcause.queue.disk import JSONOnlyDisk, migrate_once

        self.root = Path(home) if home is not None else home_dir()
        self.root = self.root / "jobs"
        self.runs = self.root / "runs"
        self.queue = queue = self.root / "queue"

        def open_cache(directory):
            return diskcache.Cache(str(directory), timeout=60, disk=JSONOnlyDisk)

        try:
            self.runs.mkdir(parents=True, exist_ok=True)
            check_writable(queue)  # before SQLite maps a read-only file (SIGBUS, not an error)
            # a queue an earlier selfcause wrote (pickled): rewrite it as JSON, once
            migrate_once(queue, self.root / "queue.migrate.lock", open_cache)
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
            stored = spec.as_record()
            if spec.start != "random":
                try:
                    shutil.copyfile(spec.start, run_dir / "start.json")
                except OSError:
                    shutil.rmtree(run_dir, ignore_errors=True)  # the empty folder made just now
                    raise
                stored["start"] = str(run_dir / "start.json")
                stored["start_name"] = start_name or Path(spec.start).name
            self._put(new_record(job_id, number, stored))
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
                if worker_alive(record["worker"], record["heartbeat"], now) \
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
