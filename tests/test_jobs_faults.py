"""The job queue under faults: a lost store, damaged files, pickles planted in the store, crashes.

Everything here runs against the real diskcache store on disk and real `selfcause worker`
processes; where a crash must land at one exact point, a worker process is started with that
point replaced by ``os._exit`` (the process really dies there).
"""

from __future__ import annotations

import json
import os
import pickle
import sqlite3
import subprocess
import sys
import textwrap

import pytest
from jobs_helpers import SMALL, progress_of, start_worker, state_of, submit, uninterrupted, worker_logs

from selfcause.library import Library
from selfcause.queue.jobs import JobStore
from selfcause.queue.records import JobSpec

pytestmark = pytest.mark.slow


@pytest.fixture
def home(tmp_path):
    return tmp_path / "home"


def run_queue(home, timeout=180):
    worker = start_worker(home, "--once")
    assert worker.wait(timeout=timeout) == 0, worker_logs(home)


def queue_db(home):
    return home / "jobs" / "queue" / "cache.db"


# --- 1: a reused job id never deletes a run ---------------------------------------------------

@pytest.mark.parametrize("mend", ["delete the store", "empty cache.db"])
def test_a_lost_queue_store_never_reuses_a_job_id_or_deletes_a_run(home, mend):
    [first] = submit(home, JobSpec(generations=20, seed=1, **SMALL))
    run_queue(home)
    run = home / "jobs" / "runs" / first / "ga"
    before = {name: (run / name).read_bytes() for name in ("population.json", "history.csv", "best.json")}
    if mend == "delete the store":
        import shutil

        shutil.rmtree(home / "jobs" / "queue")
    else:
        queue_db(home).write_bytes(b"")  # what a user does to a "malformed database"
        for extra in queue_db(home).parent.glob("cache.db-*"):
            extra.unlink()
    [second] = submit(home, JobSpec(generations=20, seed=2, **SMALL))
    assert second != first
    assert {name: (run / name).read_bytes() for name in before} == before


def test_a_run_folder_left_on_disk_is_never_taken_by_a_new_job(home):
    (home / "jobs" / "runs" / "job-0001").mkdir(parents=True)
    (home / "jobs" / "runs" / "job-0001" / "notes.txt").write_text("mine")
    [job_id] = submit(home, JobSpec(generations=5, seed=1, **SMALL))
    assert job_id == "job-0002"
    assert (home / "jobs" / "runs" / "job-0001" / "notes.txt").read_text() == "mine"


# --- 3: a damaged checkpoint fails its job, and the queue goes on -------------------------------

def test_a_damaged_checkpoint_fails_its_job_with_one_line_and_the_queue_goes_on(home):
    damaged, behind = submit(home, *(JobSpec(generations=30, seed=seed, **SMALL) for seed in (1, 2)))
    ga = home / "jobs" / "runs" / damaged / "ga"
    ga.mkdir(parents=True)
    (ga / "checkpoint.json").write_text('{"format": "selfcause.checkpoint/1", "state": ')
    run_queue(home)
    failed = state_of(home, damaged)
    assert failed["state"] == "failed"
    assert "checkpoint" in failed["error"]
    assert "\n" not in failed["error"]
    assert state_of(home, behind)["state"] == "done"


# --- 4: the store holds JSON only --------------------------------------------------------------

def _rows(home):
    """Every (key, raw, mode, value bytes) of the store, read from the SQLite file itself."""
    db = sqlite3.connect(queue_db(home))
    try:
        rows = db.execute("SELECT key, raw, mode, filename, value FROM Cache").fetchall()
    finally:
        db.close()
    out = []
    for key, raw, mode, filename, value in rows:
        if filename:
            value = (queue_db(home).parent / filename).read_bytes()
        out.append((key, raw, mode, value if isinstance(value, bytes) else str(value).encode()))
    return out


def test_no_row_of_the_store_holds_a_pickle(home):
    store = JobStore(home)
    done = store.submit(JobSpec(generations=40, seed=1, **SMALL))
    cancelled = store.submit(JobSpec(generations=40, seed=2, **SMALL))
    store.cancel(cancelled)
    store.close()
    run_queue(home)
    assert state_of(home, done)["state"] == "done"
    assert progress_of(home, done)
    rows = _rows(home)
    assert len(rows) >= 3
    for key, raw, mode, value in rows:
        assert raw == 1, key
        assert isinstance(key, str), key  # keys are plain text
        assert mode != 4, key  # diskcache's MODE_PICKLE
        assert not value.startswith(b"\x80"), key  # a pickle's protocol header
        json.loads(value)


def test_a_pickle_planted_in_the_store_is_refused_not_run(home, tmp_path):
    store = JobStore(home)
    store.submit(JobSpec(generations=5, seed=1, **SMALL))
    store.close()
    marker = tmp_path / "pwned"

    class Payload:
        def __reduce__(self):
            return (os.system, (f"touch {marker}",))

    db = sqlite3.connect(queue_db(home))
    with db:
        db.execute("INSERT INTO Cache (key, raw, store_time, expire_time, access_time, access_count, "
                   "tag, size, mode, filename, value) VALUES (?, 0, 0, NULL, 0, 0, NULL, 0, 4, NULL, ?)",
                   (sqlite3.Binary(pickle.dumps(("job", "job-0666"))),
                    sqlite3.Binary(pickle.dumps(Payload()))))
        db.execute("UPDATE Cache SET mode = 4, value = ? WHERE key = 'job:job-0001'",
                   (sqlite3.Binary(pickle.dumps(Payload())),))
    listing = subprocess.run([sys.executable, "-m", "selfcause.cli", "jobs", "list", "--home", str(home)],
                             capture_output=True, text=True, timeout=60)
    assert not marker.exists()
    assert listing.returncode == 2, listing.stderr
    assert len(listing.stderr.strip().splitlines()) == 1, listing.stderr
    assert "refusing to decode it" in listing.stderr
    with pytest.raises(ValueError, match="refusing to decode it"):
        JobStore(home).list()
    assert not marker.exists()


# --- 7: publish, crash, finish: one library entry ------------------------------------------------

CRASH_AFTER_PUBLISH = textwrap.dedent("""
    import os, sys
    from selfcause.queue.jobs import JobStore
    from selfcause.queue.worker import Worker
    store = JobStore(sys.argv[1])
    worker = Worker(store)
    real_publish = worker._publish
    def publish_then_die(*args):
        real_publish(*args)
        os._exit(9)  # the process dies between publishing and finishing
    worker._publish = publish_then_die
    worker.run(once=True)
""")


def test_a_crash_between_publishing_and_finishing_leaves_one_library_entry(home, tmp_path):
    spec = JobSpec(generations=30, seed=5, **SMALL)
    [job_id] = submit(home, spec)
    crashed = subprocess.run([sys.executable, "-c", CRASH_AFTER_PUBLISH, str(home)], timeout=120)
    assert crashed.returncode == 9
    assert state_of(home, job_id)["state"] == "running"
    assert len(Library(home=home)._user()) == 1
    run_queue(home)
    record = state_of(home, job_id)
    assert record["state"] == "done"
    assert record["resumed"] == 1
    user = Library(home=home)._user()
    assert [s.id for s in user] == [record["result"]["solution_id"]]
    reference = uninterrupted(tmp_path, spec)
    run = home / "jobs" / "runs" / job_id / "ga"
    for name in ("population.json", "history.csv", "best.json"):
        assert (run / name).read_bytes() == (reference / name).read_bytes(), name


# --- 6: a heartbeat writes its batch, not the run's whole progress ------------------------------

def test_a_heartbeat_writes_only_its_own_rows_and_a_bounded_curve(home):
    from selfcause.queue.curve import CURVE_POINTS, Curve
    from selfcause.queue.liveness import worker_identity

    store = JobStore(home)
    job_id = store.submit(JobSpec(generations=500_000, seed=1, **SMALL))
    me = worker_identity()
    assert store.claim(me)["id"] == job_id
    rows = [{"generation": g, "best": 1.0, "median": 2.0, "mean": 2.0, "diversity": 0.1}
            for g in range(1, 300_001)]
    curve = Curve(rows)
    store.set_progress(job_id, rows, curve.rows())
    db = sqlite3.connect(queue_db(home))
    before = dict(db.execute("SELECT key, store_time FROM Cache").fetchall())
    batch = [dict(rows[0], generation=300_000 + k) for k in range(1, 6)]
    for row in batch:
        curve.add(row)
    assert store.heartbeat(job_id, me, batch, curve.rows())
    after = dict(db.execute("SELECT key, store_time FROM Cache").fetchall())
    db.close()
    rewritten = {k for k in after if after[k] != before.get(k)}
    new_chunk = f"progress:{job_id}:{len(rows) // 10_000}"
    assert rewritten == {f"job:{job_id}", f"curve:{job_id}", new_chunk}
    assert store.cache.get(new_chunk) == batch
    assert len(store.curve(job_id)) <= CURVE_POINTS + 1
    assert store.curve(job_id)[-1] == batch[-1]
    assert [r["generation"] for r in store.progress(job_id)] == list(range(1, 300_006))
    store.close()


# --- 4: a queue an earlier selfcause pickled is rewritten as JSON, decoding plain data only -------

def _old_store(home):
    """A queue as selfcause wrote it before (diskcache's default, pickling Disk, tuple keys)."""
    import diskcache

    store = diskcache.Cache(str(home / "jobs" / "queue"))
    number = store.incr("next-job-number")
    record = {"id": "job-0001", "number": number, "state": "done", "spec": {
        "interference": "none", "lam": 0.0, "duration": 1.0, "generations": 3, "seed": 1,
        "population_size": 4, "mutation": None, "start": "random"}, "submitted": 1.0, "started": 2.0,
        "finished": 3.0, "error": None, "worker": None, "heartbeat": 2.5, "cancel": False, "generation": 3,
        "best": 1.5, "result": None, "resumed": 0, "claims": 1}
    store.set(("job", "job-0001"), record)
    rows = [{"generation": g, "best": 1.5, "median": 2.0, "mean": 2.0, "diversity": 0.1} for g in (1, 2, 3)]
    store.set(("progress", "job-0001"), rows)
    store.close()
    (home / "jobs" / "runs" / "job-0001").mkdir(parents=True)
    return record, rows


def test_a_queue_written_by_the_pickling_version_is_rewritten_as_json(home):
    _record, rows = _old_store(home)
    store = JobStore(home)
    assert store.get("job-0001")["state"] == "done"
    assert store.progress("job-0001") == rows
    assert [r["id"] for r in store.list()] == ["job-0001"]
    assert store.submit(JobSpec(generations=5, seed=1, **SMALL)) == "job-0002"
    store.close()
    for key, raw, mode, value in _rows(home):
        assert raw == 1, key
        assert mode != 4, key
        assert not value.startswith(b"\x80"), key
    assert list((home / "jobs").glob("queue.pickled-*"))  # the old store is kept aside


def test_an_old_queue_holding_more_than_plain_data_is_refused_and_left_alone(home, tmp_path):
    import diskcache

    _old_store(home)
    marker = tmp_path / "pwned"

    class Payload:
        def __reduce__(self):
            return (os.system, (f"touch {marker}",))

    old = diskcache.Cache(str(home / "jobs" / "queue"))
    old.set(("job", "job-0002"), Payload())
    old.close()
    result = subprocess.run([sys.executable, "-m", "selfcause.cli", "jobs", "list", "--home", str(home)],
                            capture_output=True, text=True, timeout=60)
    assert result.returncode == 2, result.stderr
    assert len(result.stderr.strip().splitlines()) == 1, result.stderr
    assert "not plain data" in result.stderr
    assert not marker.exists()
    assert not list((home / "jobs").glob("queue.pickled-*"))
