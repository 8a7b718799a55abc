"""The worker of the job queue: it claims queued jobs, runs their GA and publishes the results.

Any number of workers (``selfcause worker``, or the one the app starts) share one
:class:`selfcause.queue.jobs.JobStore`. A worker runs one job at a time, as an
:func:`selfcause.evolution.evolve.evolve` run in ``runs/<job id>/ga``, resuming it from its checkpoint when
an earlier worker was stopped or died; it batches the job's progress into the store (every
:data:`HEARTBEAT_EVERY` seconds), stops at a fresh checkpoint when the job is cancelled or the
worker is told to stop, and puts the best genome of a finished run into the solution library.
"""

from __future__ import annotations

import os
import shutil
import signal
import threading
import time
from pathlib import Path

from selfcause.queue.curve import Curve
from selfcause.queue.errors import JobError, StoreUnavailable
from selfcause.queue.jobs import JobStore
from selfcause.queue.liveness import worker_identity
from selfcause.queue.records import JobSpec

__all__ = ["HEARTBEAT_EVERY", "Worker", "run_job_evolution", "serve"]

HEARTBEAT_EVERY = 0.5
"""Seconds between a running job's progress flushes (progress is batched, not per generation)."""


def run_job_evolution(spec: JobSpec, out_dir: str | os.PathLike, *, resume: bool = False, hook=None,
                      checkpoint_every: int | None = None):
    """:func:`selfcause.evolution.evolve.evolve` for a job queue's spec (a
    :class:`selfcause.queue.records.JobSpec`, or an object with its fields): start "random" or a population
    file, mutation None for the default."""
    from selfcause.evolution.evolve import CHECKPOINT_EVERY, EvolveConfig, evolve

    config = EvolveConfig(interference=spec.interference, lam=spec.lam, duration=spec.duration,
                          generations=spec.generations, seed=spec.seed, population_size=spec.population_size,
                          mutation=spec.mutation, psi=getattr(spec, "psi", ""),
                          start=None if spec.start in (None, "random") else spec.start,
                          optimizer=getattr(spec, "optimizer", "microbial"))
    return evolve(config, out_dir, resume=resume, hook=hook,
                  checkpoint_every=CHECKPOINT_EVERY if checkpoint_every is None else checkpoint_every)


def _clear(folder: Path) -> None:
    """Remove everything in ``folder`` but its lock file (which this process holds)."""
    from selfcause.core.folder_lock import LOCK_FILE

    for path in folder.iterdir():
        if path.name == LOCK_FILE:
            continue
        if path.is_dir() and not path.is_symlink():
            shutil.rmtree(path)
        else:
            path.unlink()


def _one_line(exc: BaseException) -> str:
    return " ".join(str(exc).split()) or type(exc).__name__


def current_best(spec: JobSpec, state, stats) -> dict:
    """The member of ``state`` (just after generation ``stats``) with the lowest fitness on that
    generation's four lights, in the job's condition: what the Evolve page shows running.

    The generation's best won its tournament and is unchanged in ``state``, so this is it (or a
    mutated copy that scores lower still). Scoring draws nothing from the run's generator, so the
    run is unchanged by it.
    """
    from selfcause.evolution.evolve import condition_score
    from selfcause.genomes.types import Genome
    from selfcause.model.lights import square_lights
    from selfcause.model.sim import Condition

    score = condition_score(Condition(spec.interference, spec.lam, spec.duration, psi=spec.psi or ""))
    fitness = score(state.arrays(), square_lights(stats.phi))
    k = int(fitness.argmin())
    genome = Genome.from_arrays(state.tau[k], state.bias[k], state.weights[k],
                                name=f"best at generation {stats.generation}")
    return {"generation": int(stats.generation), "fitness": float(fitness[k]), "lights": "square",
            "genome": genome.to_json_dict()}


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
        full disk under its run folder, its folder in another process's hands) ends it as failed
        with a one-line reason; the worker goes on with the queue. If the store itself cannot be
        written (:class:`StoreUnavailable`: full, read-only), the worker stops with that one line
        instead, and the job, still marked running by a worker that is gone, is requeued by the
        next worker and resumes from its last checkpoint."""
        job_id = record["id"]
        try:
            try:
                self._run_claimed(record)
            except StoreUnavailable:
                raise
            except Exception as exc:
                self.store.finish(job_id, self.identity, "failed", error=_one_line(exc))
        except StoreUnavailable as exc:
            raise StoreUnavailable(f"{exc} ({job_id} resumes from its last checkpoint when a worker "
                                   f"next runs)") from None

    def _run_claimed(self, record: dict) -> None:
        """The job's run, its folder locked for the whole time (one writer: a second is refused)."""
        from selfcause.core.folder_lock import folder_lock

        job_id = record["id"]
        out_dir = self.store.run_dir(job_id) / "ga"
        with folder_lock(out_dir, f"selfcause worker, {job_id}", create=True):
            self._run_locked(record, out_dir)

    def _run_locked(self, record: dict, out_dir: Path) -> None:
        from selfcause.evolution.run_folder import has_checkpoint, read_checkpoint

        job_id = record["id"]
        spec = JobSpec.from_dict(record["spec"])
        resume = has_checkpoint(out_dir)
        if resume:  # the checkpoint's history is what the store's progress must say
            rows = [_row(s) for s in read_checkpoint(out_dir)[2]]
        else:
            _clear(out_dir)  # this job's own output from before its first checkpoint
            rows = []
        curve = Curve(rows)
        self.store.set_progress(job_id, rows, curve.rows())
        pending: list[dict] = []
        last_flush = [time.monotonic()]

        def flush(best=None) -> bool:
            keep_going = self.store.heartbeat(job_id, self.identity, pending, curve.rows(), best)
            pending.clear()
            last_flush[0] = time.monotonic()
            return keep_going

        def hook(stats, state):
            """Batch progress (and the current best genome) into the store; False stops the run at a
            fresh checkpoint."""
            row = _row(stats)
            pending.append(row)
            curve.add(row)
            stop = self.stopping.is_set() or self._parent_gone()
            if stop or time.monotonic() - last_flush[0] >= HEARTBEAT_EVERY:
                return flush(current_best(spec, state, stats)) and not stop
            return True

        outcome = run_job_evolution(spec, out_dir, resume=resume, hook=hook)
        if not (flush() and outcome.completed):
            self.store.release(job_id, self.identity)  # cancelled, or back to the queue to resume
            return
        try:
            result = self._publish(record, spec, out_dir)
        except Exception as exc:
            raise JobError(f"publishing the result: {_one_line(exc)}") from None
        self.store.finish(job_id, self.identity, "done", result=result)

    def _publish(self, record: dict, spec: JobSpec, out_dir: Path) -> dict:
        """Put the run's final population (best first, so its genome is the best) into the solution
        library, once, where it can be explored and started from.

        The solution's id is fixed by the job (its id and the random uid drawn at submission, and for
        a run continued past its first total, ``-g`` and the new total), so a worker that dies after
        publishing and before finishing, and the worker that resumes the job, publish the same
        entry: the second publish finds it and adds nothing.
        """
        job_id = record["id"]
        from selfcause.core.regular_file import JSON_LIMIT, read_regular_file
        from selfcause.genomes.files import parse_population_text
        from selfcause.library import Library

        path = out_dir / "population.json"
        population = parse_population_text(read_regular_file(path, JSON_LIMIT), str(path))
        provenance = {"job": job_id, "interference": spec.interference, "lam": spec.lam,
                      "duration": spec.duration, "generations": spec.generations, "seed": spec.seed,
                      "population_size": spec.population_size,
                      "start": Path(spec.start).name if spec.start != "random" else "random"}
        condition = {"interference": spec.interference, "lam": spec.lam, "duration": spec.duration}
        if spec.psi:
            provenance["psi"] = condition["psi"] = spec.psi
        if spec.optimizer != "microbial":
            provenance["optimizer"] = spec.optimizer
        fitness = population.meta.get("fitness") or [None]
        library = Library(home=self.store.root.parent)
        uid = record.get("uid") or f"{int(record['submitted'] * 1e6):x}"
        solution_id = f"evolved-{job_id}-{uid}"
        name = f"{job_id} {spec.interference} λ={spec.lam:g}"
        if spec.optimizer == "cmaes":
            name += " CMA-ES"
        if record.get("extended"):
            solution_id += f"-g{spec.generations}"
            name += f" ({spec.generations:,} generations)"
        solution_id = library.add_population(
            population, source="evolved", provenance=provenance, solution_id=solution_id, name=name,
            condition=condition,
            fitness=fitness[0])
        return {"solution_id": solution_id, "clock_fitness": fitness[0],
                "population": str(out_dir / "population.json")}


def serve(home=None, threads: int | None = None, once: bool = False, parent_pid: int | None = None,
          poll: float = 0.5) -> int:
    """Run a worker in this process until SIGTERM/SIGINT (or, with once, until the queue is empty)."""
    store = JobStore(home)  # first: a store that cannot be used is one line, before numba loads
    if threads is not None:
        import numba

        numba.set_num_threads(max(1, min(int(threads), numba.config.NUMBA_NUM_THREADS)))
    worker = Worker(store, poll=poll, parent_pid=parent_pid)
    previous = {sig: signal.signal(sig, worker.stop) for sig in (signal.SIGTERM, signal.SIGINT)}
    try:
        return worker.run(once=once)
    finally:
        for sig, handler in previous.items():
            signal.signal(sig, handler)
        store.close()

