"""The job queue on a full disk, on a read-only store, with its run folder in another process's hands, and
`selfcause jobs retry`: one line each time, nothing lost, the queue usable afterwards, and a retried job
ending with the very files of a run never stopped (real store, real worker processes, real mounts)."""

from __future__ import annotations

import contextlib
import errno
import json
import os
import socket
import subprocess
import sys
import textwrap
import time

import pytest
from jobs_helpers import (
    ADVICE,
    AS_ROOT,
    RUN_FILES,
    SMALL,
    in_store,
    progress_of,
    read_only,
    selfcause_command,
    state_of,
    submit,
    tmpfs,
    uninterrupted,
    wait_for,
)

from selfcause.core.folder_lock import LOCK_FILE
from selfcause.queue.records import JobSpec

pytestmark = pytest.mark.slow


@pytest.fixture
def home(tmp_path):
    return tmp_path / "home"


def no_advice(text: str) -> None:
    for word in ADVICE:
        assert word not in text.lower(), text


def one_line(result, *fragments) -> str:
    assert result.returncode == 2, (result.returncode, result.stderr)  # never a signal (SIGBUS is -7)
    lines = result.stderr.strip().splitlines()
    assert len(lines) == 1, result.stderr
    assert "Traceback" not in result.stderr
    for fragment in fragments:
        assert fragment in lines[0], lines[0]
    no_advice(lines[0])
    return lines[0]


def same_as_uninterrupted(home, tmp_path, job_id, spec):
    reference = uninterrupted(tmp_path, spec)
    run = home / "jobs" / "runs" / job_id / "ga"
    for name in RUN_FILES:
        assert (run / name).read_bytes() == (reference / name).read_bytes(), name
    assert (run / "checkpoint.json").is_file()
    assert not (run / LOCK_FILE).exists()
    assert [r["generation"] for r in progress_of(home, job_id)] == list(range(1, spec.generations + 1))


def worker_once(home, *, limits=None):
    return selfcause_command(home, "worker", "--once", "--threads", "1", limits=limits)


def checkpoint_generation(home, job_id) -> int:
    data = json.loads((home / "jobs" / "runs" / job_id / "ga" / "checkpoint.json").read_text())
    return data["state"]["generation"]


# --- a full disk ---------------------------------------------------------------------------------------

FULL_AFTER = textwrap.dedent("""
    import errno, sys
    import selfcause.evolution.evolve as evolve
    real, full_at = evolve.write_checkpoint, int(sys.argv[1])

    def write_checkpoint(out_dir, record, state, history, written):  # the disk fills here
        if state.generation >= full_at:
            raise OSError(errno.ENOSPC, "No space left on device")
        return real(out_dir, record, state, history, written)

    evolve.write_checkpoint = write_checkpoint
    from selfcause.cli import main
    sys.exit(main(sys.argv[2:]))
""")


def test_a_run_folder_whose_disk_fills_fails_its_job_in_one_line_and_retry_ends_it_as_if_never_stopped(
        home, tmp_path):
    """As root the job's run folder is a 64 KiB tmpfs, which fills a few checkpoints in; otherwise
    the worker's checkpoint write is refused with ENOSPC from generation 150 on."""
    spec = JobSpec(generations=600, seed=7, **SMALL)
    [job_id] = submit(home, spec)
    folder = home / "jobs" / "runs" / job_id
    with tmpfs(folder, "64k") if AS_ROOT else contextlib.nullcontext() as resize:
        if AS_ROOT:
            ran = worker_once(home)
        else:
            argv = [sys.executable, "-c", FULL_AFTER, "150", "worker", "--once", "--threads", "1",
                    "--home", str(home)]
            ran = subprocess.run(argv, capture_output=True, text=True, timeout=300)
        assert ran.returncode == 0, ran.stderr  # the worker went on with the queue
        record = state_of(home, job_id)
        assert record["state"] == "failed"
        assert "No space left on device" in record["error"]
        assert "\n" not in record["error"]
        assert 50 <= checkpoint_generation(home, job_id) < spec.generations  # some checkpoints made it
        listed = selfcause_command(home, "jobs", "list")
        assert listed.returncode == 0, listed.stderr
        assert "failed" in listed.stdout
        no_advice(listed.stdout + listed.stderr)
        if resize is not None:
            resize("16m")  # space freed
        retried = selfcause_command(home, "jobs", "retry", job_id)
        assert retried.returncode == 0, retried.stderr
        assert "queued again" in retried.stdout
        done = worker_once(home)
        assert done.returncode == 0, done.stderr
        record = state_of(home, job_id)
        assert record["state"] == "done"
        assert record["retried"] == 1
        same_as_uninterrupted(home, tmp_path, job_id, spec)


def _fill(folder):
    """Fill the file system of ``folder`` to the last byte; returns the filler file."""
    filler = folder / "filler"
    fd = os.open(filler, os.O_WRONLY | os.O_CREAT, 0o644)
    try:
        while _wrote(fd, b"\0" * 4096):
            pass
    finally:
        os.close(fd)
    return filler


def _wrote(fd: int, data: bytes) -> bool:
    try:
        return os.write(fd, data) > 0
    except OSError as exc:
        if exc.errno != errno.ENOSPC:
            raise
        return False


def test_a_full_store_stops_the_worker_in_one_line_and_the_queue_works_again_once_space_is_freed(
        home, tmp_path):
    """As root the whole store is on a 16 MiB tmpfs, filled to the last byte; otherwise the commands
    run with a file-size limit of one byte (every write fails as on a full disk)."""
    spec = JobSpec(generations=200, seed=8, **SMALL)
    with tmpfs(home, "16m") if AS_ROOT else contextlib.nullcontext():
        [job_id] = submit(home, spec)
        limits = None
        if AS_ROOT:
            filler = _fill(home)
        else:
            import resource

            limits = {resource.RLIMIT_FSIZE: 1}
        line = one_line(worker_once(home, limits=limits), str(home / "jobs" / "queue"), "cannot be used now")
        assert "nothing was changed" in line
        one_line(selfcause_command(home, "jobs", "list", limits=limits), "cannot be used now")
        if AS_ROOT:
            filler.unlink()
        listed = selfcause_command(home, "jobs", "list")
        assert listed.returncode == 0, listed.stderr
        assert job_id in listed.stdout
        assert "queued" in listed.stdout
        done = worker_once(home)
        assert done.returncode == 0, done.stderr
        assert state_of(home, job_id)["state"] == "done"
        same_as_uninterrupted(home, tmp_path, job_id, spec)


# --- a read-only store ----------------------------------------------------------------------------------

def test_a_read_only_store_is_one_line_not_a_sigbus_and_the_queue_works_once_writable(home, tmp_path):
    spec = JobSpec(generations=100, seed=9, **SMALL)
    [job_id] = submit(home, spec)
    queue = home / "jobs" / "queue"
    with read_only(queue):
        for command in (("worker", "--once", "--threads", "1"), ("jobs", "list"), ("jobs", "show", job_id),
                        ("jobs", "retry", job_id)):
            one_line(selfcause_command(home, *command), str(queue), "read-only")
    done = worker_once(home)
    assert done.returncode == 0, done.stderr
    assert state_of(home, job_id)["state"] == "done"
    same_as_uninterrupted(home, tmp_path, job_id, spec)


def test_a_damaged_store_is_one_line_that_keeps_every_job(home):
    queue = home / "jobs" / "queue"
    queue.mkdir(parents=True)
    (queue / "cache.db").write_bytes(b"not a database " * 1000)
    line = one_line(selfcause_command(home, "jobs", "list"), str(queue), "damaged")
    assert "run folders" in line
    assert (queue / "cache.db").read_bytes() == b"not a database " * 1000


# --- one writer per job run folder ----------------------------------------------------------------------

HOLDER = textwrap.dedent("""
    import pathlib, sys, time
    from selfcause.core.folder_lock import folder_lock
    folder, ready, go = sys.argv[1], pathlib.Path(sys.argv[2]), pathlib.Path(sys.argv[3])
    with folder_lock(folder, "the test's own writer", create=True):
        ready.touch()
        while not go.exists():
            time.sleep(0.01)
""")


def test_a_job_whose_run_folder_another_process_writes_fails_naming_it_and_writes_nothing(home, tmp_path):
    spec = JobSpec(generations=120, seed=10, **SMALL)
    [job_id] = submit(home, spec)
    ga = home / "jobs" / "runs" / job_id / "ga"
    ready, go = tmp_path / "ready", tmp_path / "go"
    holder = subprocess.Popen([sys.executable, "-c", HOLDER, str(ga), str(ready), str(go)])
    try:
        wait_for(ready.exists)
        ran = worker_once(home)
        assert ran.returncode == 0, ran.stderr
        record = state_of(home, job_id)
        assert record["state"] == "failed"
        for fragment in (f"{ga}: in use by pid {holder.pid} on {socket.gethostname()}",
                         "the test's own writer", "since"):
            assert fragment in record["error"], record["error"]
        assert [p.name for p in ga.iterdir()] == [LOCK_FILE]  # the worker wrote nothing there
    finally:
        go.touch()
        holder.wait(timeout=60)
    assert selfcause_command(home, "jobs", "retry", job_id).returncode == 0
    assert worker_once(home).returncode == 0
    same_as_uninterrupted(home, tmp_path, job_id, spec)


def test_a_quiet_worker_elsewhere_whose_run_folder_is_still_locked_keeps_its_job(home, tmp_path):
    """A worker on another host that has not written for a while is presumed dead, unless the OS
    lock on its job's run folder says otherwise."""
    [job_id] = submit(home, JobSpec(generations=50, seed=11, **SMALL))
    elsewhere = {"pid": 1, "host": "another-host", "started": None, "token": "x"}
    in_store(home, lambda store: store.claim(elsewhere))

    def make_quiet(store):
        with store.cache.transact():
            record = store.get(job_id)
            record["heartbeat"] = time.time() - 3600
            store.cache.set(f"job:{job_id}", record)

    in_store(home, make_quiet)
    ga = home / "jobs" / "runs" / job_id / "ga"
    ready, go = tmp_path / "ready", tmp_path / "go"
    holder = subprocess.Popen([sys.executable, "-c", HOLDER, str(ga), str(ready), str(go)])
    try:
        wait_for(ready.exists)
        assert in_store(home, lambda store: store.requeue_stale()) == []
        assert state_of(home, job_id)["state"] == "running"
    finally:
        go.touch()
        holder.wait(timeout=60)
    assert in_store(home, lambda store: store.requeue_stale()) == [job_id]


# --- retry is for failed and cancelled jobs --------------------------------------------------------------

def test_retry_takes_failed_and_cancelled_jobs_and_refuses_others_in_one_line(home, tmp_path):
    queued, cancelled = submit(home, *(JobSpec(generations=40, seed=s, **SMALL) for s in (12, 13)))
    in_store(home, lambda store: store.cancel(cancelled))
    one_line(selfcause_command(home, "jobs", "retry", queued), f"{queued}: only a failed or cancelled job",
             "it is queued")
    one_line(selfcause_command(home, "jobs", "retry", "job-9999"), "no job 'job-9999'")
    again = selfcause_command(home, "jobs", "retry", cancelled)
    assert again.returncode == 0, again.stderr
    assert worker_once(home).returncode == 0
    assert state_of(home, cancelled)["state"] == "done"
    one_line(selfcause_command(home, "jobs", "retry", cancelled), "it is done",
             "a done job is continued with `selfcause jobs continue`")
    same_as_uninterrupted(home, tmp_path, cancelled, JobSpec(generations=40, seed=13, **SMALL))
