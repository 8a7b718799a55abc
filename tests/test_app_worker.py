"""The app's own GA worker under faults: the real app process, its real worker, the real store."""

from __future__ import annotations

import os
import signal

import pytest
from jobs_helpers import RUN_FILES, SMALL, progress_of, state_of, uninterrupted, wait_for
from running_app import running_app

from selfcause.queue.jobs import JobStore
from selfcause.queue.records import JobSpec

pytestmark = pytest.mark.slow


def _pid_gone(pid: int) -> bool:
    """Gone for good: no such process (a zombie, dead but unreaped, still counts as there)."""
    try:
        os.kill(pid, 0)
    except ProcessLookupError:
        return True
    return False


def test_a_sigkilled_app_worker_is_reaped_and_replaced_and_its_job_resumes(tmp_path):
    home = tmp_path / "home"
    spec = JobSpec(generations=1500, seed=3, **SMALL)
    with running_app(home) as (_url, app):
        store = JobStore(home)
        job_id = store.submit(spec)
        wait_for(lambda: len(progress_of(home, job_id)) > 120, timeout=180)
        first = state_of(home, job_id)["worker"]["pid"]
        os.kill(first, signal.SIGKILL)
        wait_for(lambda: _pid_gone(first), timeout=30)  # the app reaped it: no zombie left behind
        record = wait_for(lambda: (r := state_of(home, job_id))["state"] in ("done", "failed") and r,
                          timeout=300)
        assert record["state"] == "done", record
        assert record["resumed"] == 1, record
        behind = store.submit(JobSpec(generations=10, seed=4, **SMALL))  # the queue goes on
        wait_for(lambda: state_of(home, behind)["state"] == "done", timeout=120)
        store.close()
        assert app.poll() is None
    reference = uninterrupted(tmp_path, spec)
    run = home / "jobs" / "runs" / job_id / "ga"
    for name in RUN_FILES:
        assert (run / name).read_bytes() == (reference / name).read_bytes(), name
