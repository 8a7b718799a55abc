"""What the job-queue tests share: a real `selfcause worker` process, the store as each command opens
it, the small job they run, and the run it must equal when nothing stops it."""

from __future__ import annotations

import subprocess
import sys
import time

from selfcause.evolve import EvolveConfig, evolve
from selfcause.jobs import JobSpec, JobStore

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
