"""The job queue with its real diskcache store and real `selfcause worker` processes."""

from __future__ import annotations

import json
import os
import re
import signal
import subprocess
import sys
from pathlib import Path

import pytest
from jobs_helpers import (
    RUN_FILES,
    SMALL,
    in_store,
    progress_of,
    start_worker,
    state_of,
    submit,
    uninterrupted,
    wait_for,
    worker_logs,
)

from selfcause.genomes.files import save_population
from selfcause.genomes.types import Population
from selfcause.library import Library
from selfcause.queue.errors import JobError
from selfcause.queue.jobs import JobStore
from selfcause.queue.records import JobSpec

pytestmark = pytest.mark.slow


def running_job(home, spec: JobSpec, past: int):
    """(job id, worker): ``spec`` queued and a worker started on it, once it is ``past`` generations in."""
    [job_id] = submit(home, spec)
    worker = start_worker(home)
    wait_for(lambda: len(progress_of(home, job_id)) > past)
    return job_id, worker


@pytest.fixture
def home(tmp_path):
    return tmp_path / "home"


def test_submit_run_progress_and_result_lands_in_the_library(home):
    [job_id] = submit(home, JobSpec(generations=400, seed=1, **SMALL))
    assert start_worker(home, "--once").wait(timeout=120) == 0, worker_logs(home)
    record = state_of(home, job_id)
    assert record["state"] == "done"
    rows = progress_of(home, job_id)
    assert [r["generation"] for r in rows] == list(range(1, 401))
    solution = Library(home=home).get(record["result"]["solution_id"])
    assert solution.source == "evolved"
    assert "job-0001" in solution.provenance


def test_progress_is_visible_while_the_job_runs(home):
    """Rows reach the store while the job is still running (a run far too long to end meanwhile)."""
    store = JobStore(home)
    job_id = store.submit(JobSpec(generations=500_000, seed=2, **SMALL))
    worker = start_worker(home)
    try:
        first = wait_for(lambda: len(progress_of(home, job_id)))
        assert state_of(home, job_id)["state"] == "running"
        more = wait_for(lambda: (n := len(progress_of(home, job_id))) > first and n)
        assert state_of(home, job_id)["generation"] >= more > first
        store.cancel(job_id)
        wait_for(lambda: state_of(home, job_id)["state"] == "cancelled")
    finally:
        worker.terminate()
        worker.wait(timeout=120)  # SQLite may make it wait out a busy lock first on a loaded machine
        store.close()


def test_cancel_stops_a_running_job_at_a_checkpoint_and_the_worker_goes_on(home):
    store = JobStore(home)
    job_id = store.submit(JobSpec(generations=500_000, seed=2, **SMALL))
    worker = start_worker(home)
    try:
        wait_for(lambda: len(progress_of(home, job_id)) > 20)
        store.cancel(job_id)
        wait_for(lambda: state_of(home, job_id)["state"] == "cancelled")
        from selfcause.evolution.evolve import checkpoint_generation

        stopped = checkpoint_generation(home / "jobs" / "runs" / job_id / "ga")
        assert 20 < stopped < 500_000  # stopped where it was, not run to the end
        assert stopped == len(progress_of(home, job_id))
        assert worker.poll() is None  # the worker carries on serving the queue
        after = store.submit(JobSpec(generations=5, seed=3, **SMALL))
        wait_for(lambda: state_of(home, after)["state"] == "done")
    finally:
        worker.terminate()
        worker.wait(timeout=120)  # SQLite may make it wait out a busy lock first on a loaded machine
        store.close()


def test_a_sigkilled_worker_is_restarted_and_the_job_ends_as_if_never_stopped(home, tmp_path):
    spec = JobSpec(generations=1500, seed=3, **SMALL)
    job_id, worker = running_job(home, spec, past=120)
    worker.send_signal(signal.SIGKILL)
    worker.wait(timeout=30)
    assert state_of(home, job_id)["state"] == "running"  # nobody knows yet
    again = start_worker(home, "--once")
    assert again.wait(timeout=120) == 0, worker_logs(home)
    record = state_of(home, job_id)
    assert record["state"] == "done"
    assert record["resumed"] == 1
    reference = uninterrupted(tmp_path, spec)
    run = home / "jobs" / "runs" / job_id / "ga"
    for name in RUN_FILES:
        assert (run / name).read_bytes() == (reference / name).read_bytes(), name
    assert [r["generation"] for r in progress_of(home, job_id)] == list(range(1, 1501))


def test_a_stopped_worker_leaves_its_job_queued_and_resumable(home, tmp_path):
    spec = JobSpec(generations=1500, seed=4, **SMALL)
    job_id, worker = running_job(home, spec, past=100)
    worker.terminate()  # what stopping the app does
    assert worker.wait(timeout=30) == 0
    assert state_of(home, job_id)["state"] == "queued"
    assert start_worker(home, "--once").wait(timeout=120) == 0
    reference = uninterrupted(tmp_path, spec)
    for name in RUN_FILES:
        assert (home / "jobs" / "runs" / job_id / "ga" / name).read_bytes() == (reference / name).read_bytes()


def test_two_workers_never_run_the_same_job_and_every_job_finishes(home):
    ids = submit(home, *(JobSpec(generations=60, seed=10 + k, **SMALL) for k in range(6)))
    workers = [start_worker(home, "--once") for _ in range(2)]
    for worker in workers:
        assert worker.wait(timeout=180) == 0
    records = [state_of(home, job_id) for job_id in ids]
    assert all(r["state"] == "done" for r in records)
    assert all(r["claims"] == 1 for r in records)
    solutions = {r["result"]["solution_id"] for r in records}
    assert len(solutions) == 6


@pytest.mark.parametrize(("changes", "field"), [
    ({"interference": "cubic"}, "interference"),
    ({"lam": 1.5}, "lam"),
    ({"generations": 0}, "generations"),
    ({"population_size": 11}, "population_size"),
    ({"start": "/no/such/population.json"}, "start population"),
    ({"duration": 0}, "duration"),
])
def test_bad_submissions_are_refused_before_they_are_queued(home, changes, field):
    store = JobStore(home)
    spec = dict(SMALL, generations=5, seed=1)
    spec.update(changes)
    with pytest.raises(JobError, match=f"^{field}"):
        store.submit(JobSpec(**spec))
    assert store.list() == []
    store.close()


def test_a_start_population_of_the_wrong_size_is_refused(home, tmp_path):
    from conftest import random_genome

    path = tmp_path / "start.json"
    save_population(path, Population(tuple(random_genome(s) for s in range(4))))
    store = JobStore(home)
    with pytest.raises(JobError, match=r"start population.*4 genomes"):
        store.submit(JobSpec(generations=5, seed=1, start=str(path), **SMALL))
    job_id = store.submit(JobSpec(generations=5, seed=1, start=str(path),
                                  **dict(SMALL, population_size=4)))
    assert (home / "jobs" / "runs" / job_id / "start.json").read_bytes() == path.read_bytes()
    store.close()


def test_cancelling_a_queued_job_is_immediate_and_the_queue_survives_reopening(home):
    store = JobStore(home)
    job_id = store.submit(JobSpec(generations=5, seed=1, **SMALL))
    assert store.cancel(job_id)["state"] == "cancelled"
    store.close()
    reopened = JobStore(home)
    assert [r["state"] for r in reopened.list()] == ["cancelled"]
    with pytest.raises(JobError, match="no job"):
        reopened.get("job-9999")
    reopened.close()


def test_the_jobs_command_drives_the_same_queue(home):
    def cli(*args):
        return subprocess.run([sys.executable, "-m", "selfcause.cli", *args, "--home", str(home)],
                              capture_output=True, text=True, timeout=60)

    submitted = cli("jobs", "submit", "--interference", "none", "--lam", "0", "--duration", "1",
                    "--generations", "3", "--seed", "5", "--population-size", "4")
    assert submitted.returncode == 0, submitted.stderr
    job_id = submitted.stdout.strip()
    store = JobStore(home)
    assert store.get(job_id)["state"] == "queued"
    store.close()
    listing = cli("jobs", "list")
    assert job_id in listing.stdout
    assert "queued" in listing.stdout
    shown = cli("jobs", "show", job_id).stdout.splitlines()
    assert shown[0] == job_id
    fields = dict(re.split(r"\s{2,}", line.strip(), maxsplit=1) for line in shown[1:])
    assert fields["state"] == "queued"
    assert fields["condition"] == "none, λ = 0, T = 1"
    assert fields["generations"] == "0 of 3 (seed 5, population 4, from random)"
    assert re.fullmatch(r"20\d\d-\d\d-\d\d \d\d:\d\d:\d\d \S+", fields["submitted"])
    assert fields["run folder"] == str(home / "jobs" / "runs" / job_id)
    record = json.loads(cli("jobs", "show", job_id, "--json").stdout)
    assert record["state"] == "queued"
    assert record["spec"]["generations"] == 3
    listed = json.loads(cli("jobs", "list", "--json").stdout)
    assert [r["id"] for r in listed] == [job_id]
    assert listed[0]["spec"]["seed"] == 5
    bad = cli("jobs", "submit", "--interference", "none", "--lam", "3", "--duration", "1",
              "--generations", "3", "--seed", "5")
    assert bad.returncode == 2
    assert len(bad.stderr.strip().splitlines()) == 1
    missing = cli("jobs", "show", "job-0404")
    assert missing.returncode == 2
    assert "no job" in missing.stderr
    assert "cancelled" in cli("jobs", "cancel", job_id).stdout


def test_worker_exits_when_its_parent_is_gone(home):
    """The app starts its worker with --parent-pid; a killed app must not leave it running."""
    shell = subprocess.Popen(["bash", "-c", f"{sys.executable} -m selfcause.cli worker --home {home} "
                              f"--threads 1 --parent-pid $$ & echo $!; sleep 30"],
                             stdout=subprocess.PIPE, text=True)
    pid = int(shell.stdout.readline())
    wait_for(lambda: (home / "jobs" / "queue" / "cache.db").exists())  # the worker is serving the queue
    shell.kill()
    shell.wait()
    shell.stdout.close()

    def gone():
        try:
            os.kill(pid, 0)
        except ProcessLookupError:
            return True
        with Path(f"/proc/{pid}/stat").open() as fh:
            return fh.read().split()[2] == "Z"

    wait_for(gone, timeout=30)


def test_a_done_job_continued_for_more_generations_equals_the_longer_run(home, tmp_path):
    """Continue a finished job: the same run goes on, bit for bit the run that asked for the total from
    the start; its progress continues, and the longer run's population is a new library entry."""
    [job_id] = submit(home, JobSpec(generations=60, seed=5, **SMALL))
    assert start_worker(home, "--once").wait(timeout=120) == 0, worker_logs(home)
    first = state_of(home, job_id)
    assert first["state"] == "done"
    with pytest.raises(JobError, match="whole number"):
        in_store(home, lambda store: store.extend(job_id, 0))
    from selfcause import cli

    assert cli.main(["jobs", "continue", job_id, "--generations", "40", "--home", str(home)]) == 0
    record = state_of(home, job_id)
    assert record["state"] == "queued"
    assert record["spec"]["generations"] == 100
    with pytest.raises(JobError, match="only a finished"):
        in_store(home, lambda store: store.extend(job_id, 40))  # queued again, not done
    assert cli.main(["jobs", "continue", job_id, "--generations", "5", "--home", str(home)]) == 2
    assert start_worker(home, "--once").wait(timeout=120) == 0, worker_logs(home)
    done = state_of(home, job_id)
    assert done["state"] == "done"
    assert done["generation"] == 100
    assert [r["generation"] for r in progress_of(home, job_id)] == list(range(1, 101))
    straight = uninterrupted(tmp_path, JobSpec(generations=100, seed=5, **SMALL))
    run = home / "jobs" / "runs" / job_id / "ga"
    for name in RUN_FILES:
        assert (run / name).read_bytes() == (straight / name).read_bytes(), name
    library = Library(home=home)
    before, after = first["result"]["solution_id"], done["result"]["solution_id"]
    assert after == before + "-g100"
    assert done["earlier_results"][0]["solution_id"] == before
    longer = library.get(after)
    assert longer.members == 12
    assert longer.kind == "population"
    assert "100 generations" in longer.name
    from selfcause.genomes.files import load_population

    stored, final = library.population(after), load_population(run / "population.json")
    assert all((a == b).all() for a, b in zip(stored.arrays(), final.arrays(), strict=True))
    assert library.get(before).members == 12  # the earlier result stays


def test_a_cmaes_job_runs_in_the_real_worker_and_continues_as_the_longer_run(home, tmp_path):
    """The queue keeps the optimizer in the job's record (GA records stay as they were), the worker
    runs CMA-ES, and continuing a done job gives the files of the longer CMA-ES run."""
    from selfcause import cli
    from selfcause.evolution.evolve import EvolveConfig, evolve

    cmaes, ga = submit(home, JobSpec(generations=20, seed=2, optimizer="cmaes", **SMALL),
                       JobSpec(generations=2, seed=2, **SMALL))
    assert "optimizer" not in state_of(home, ga)["spec"]
    assert state_of(home, cmaes)["spec"]["optimizer"] == "cmaes"
    assert start_worker(home, "--once").wait(timeout=180) == 0, worker_logs(home)
    record = state_of(home, cmaes)
    assert record["state"] == "done", record["error"]
    assert "optimizer cmaes" in Library(home=home).get(record["result"]["solution_id"]).provenance
    assert cli.main(["jobs", "continue", cmaes, "--generations", "10", "--home", str(home)]) == 0
    assert start_worker(home, "--once").wait(timeout=180) == 0, worker_logs(home)
    assert state_of(home, cmaes)["state"] == "done"
    straight = tmp_path / "straight"
    evolve(EvolveConfig(generations=30, seed=2, optimizer="cmaes", **SMALL), straight)
    run = home / "jobs" / "runs" / cmaes / "ga"
    for name in RUN_FILES:
        assert (run / name).read_bytes() == (straight / name).read_bytes(), name


def test_a_running_job_posts_its_current_best_genome(home):
    from selfcause.genomes.types import Genome

    store = JobStore(home)
    job_id = store.submit(JobSpec(generations=500_000, seed=3, **SMALL))
    worker = start_worker(home)
    try:
        best = wait_for(lambda: in_store(home, lambda s: s.best_genome(job_id)))
        genome = Genome.from_json_dict(best["genome"])
        assert best["generation"] >= 1
        assert best["lights"] == "square"
        assert best["fitness"] > 0
        assert genome.weights.shape == (10, 10)
        later = wait_for(lambda: (b := in_store(home, lambda s: s.best_genome(job_id)))["generation"]
                         > best["generation"] and b)
        assert later["generation"] > best["generation"]
    finally:
        store.cancel(job_id)
        store.close()
        worker.send_signal(signal.SIGTERM)
        worker.wait(timeout=60)
