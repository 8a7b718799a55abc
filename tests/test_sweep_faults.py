"""A sweep against a second writer, a dead worker, damaged result files and outsiders on its cluster
(a real Dask cluster on loopback, real `selfcause sweep` processes, no mocks)."""

from __future__ import annotations

import json
import os
import signal
import socket
import subprocess
import sys
import textwrap
import time
from pathlib import Path

import dask
import pandas as pd
import psutil
import pytest
from distributed import Client
from distributed.security import Security
from sweep_helpers import (
    KINDS,
    NAMES,
    RUN_FILES,
    TIMEOUT,
    G,
    assert_same_runs,
    history_rows,
    make_references,
    make_start,
    make_tls_files,
    sweep_command,
    wait_until,
)

from selfcause.core.folder_lock import LOCK_FILE
from selfcause.sweeps.runner import Grid, check_grid, open_client, write_sweep_file

pytestmark = pytest.mark.slow

SEED_1 = [name for name in NAMES if name.endswith("-s1")]


@pytest.fixture(scope="module")
def start(tmp_path_factory):
    return make_start(tmp_path_factory)


@pytest.fixture(scope="module")
def references(start, tmp_path_factory):
    return make_references(start, tmp_path_factory)


@pytest.fixture(scope="module")
def tls(tmp_path_factory):
    return make_tls_files(tmp_path_factory.mktemp("tls"))


def snapshot(folder: Path) -> dict:
    return {str(p.relative_to(folder)): p.read_bytes() for p in sorted(folder.rglob("*")) if p.is_file()}


def one_line_error(result, *fragments) -> str:
    assert result.returncode == 2, result.stderr
    lines = result.stderr.strip().splitlines()
    assert len(lines) == 1, result.stderr
    assert lines[0].startswith("selfcause sweep: error: "), lines
    for fragment in fragments:
        assert fragment in lines[0], lines[0]
    return lines[0]


# --- one sweep per folder, one writer per run folder ------------------------------------------------


def test_a_second_sweep_on_a_folder_being_swept_is_refused_naming_it_and_writes_nothing(
        tmp_path, start, references, tls):
    out = tmp_path / "sweep"
    with open_client(workers=0, security=tls.security) as client:  # no worker yet: the first sweep waits
        command = sweep_command(out, start, "--scheduler", client.scheduler.address, *tls.flags)
        first = subprocess.Popen(command, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
        try:
            wait_until(lambda: (out / "summary.csv").exists(), "the first sweep to start", process=first)
            before = snapshot(out)
            second = subprocess.run(sweep_command(out, start, "--workers", "1", "--resume"),
                                    capture_output=True, text=True, timeout=TIMEOUT)
            one_line_error(second, f"{out}: in use by pid {first.pid} on {socket.gethostname()}",
                           "(selfcause sweep --interference", "since")
            assert snapshot(out) == before
            client.cluster.scale(1)
            stdout, stderr = first.communicate(timeout=TIMEOUT)
        finally:
            if first.poll() is None:
                first.kill()
                first.communicate()
    assert first.returncode == 0, stderr
    assert "4 of 4 runs done" in stdout
    assert_same_runs(out, references)  # every history row once
    assert not (out / LOCK_FILE).exists()


HOLDER = textwrap.dedent("""
    import pathlib, sys, time
    from selfcause.core.folder_lock import folder_lock
    folder, ready, go = sys.argv[1], pathlib.Path(sys.argv[2]), pathlib.Path(sys.argv[3])
    with folder_lock(folder, "the test's own writer", create=True):
        ready.touch()
        while not go.exists():
            time.sleep(0.01)
""")


def test_a_run_folder_another_process_writes_is_left_alone_and_resumed_later(tmp_path, start, references):
    out = tmp_path / "sweep"
    grid = check_grid(Grid(KINDS, (0.5,), 4.0, G, (1, 2), start=start))
    out.mkdir()
    write_sweep_file(str(out), grid)
    held = out / "runs" / NAMES[1]
    ready, go = tmp_path / "ready", tmp_path / "go"
    holder = subprocess.Popen([sys.executable, "-c", HOLDER, str(held), str(ready), str(go)])
    try:
        wait_until(ready.exists, "the holder", process=holder)
        done = subprocess.run(sweep_command(out, start, "--workers", "2", "--resume"), capture_output=True,
                              text=True, timeout=TIMEOUT)
        assert [p.name for p in held.iterdir()] == [LOCK_FILE]  # the sweep wrote nothing there
        assert not (out / "status" / f"{NAMES[1]}.json").exists()
    finally:
        go.touch()
        holder.wait(timeout=60)
    assert done.returncode == 1, done.stderr
    summary = pd.read_csv(out / "summary.csv").set_index("run")
    assert summary.loc[NAMES[1], "status"] == "failed"
    assert f"in use by pid {holder.pid}" in summary.loc[NAMES[1], "error"]
    assert "the test's own writer" in summary.loc[NAMES[1], "error"]
    assert (summary.drop(NAMES[1])["status"] == "done").all()
    again = subprocess.run(sweep_command(out, start, "--workers", "2", "--resume"), capture_output=True,
                           text=True, timeout=TIMEOUT)
    assert again.returncode == 0, again.stderr
    assert "(1 to run)" in again.stdout
    assert_same_runs(out, references)


# --- a KilledWorker is the dead run's, not its queue-mates' ----------------------------------------


def test_a_run_queued_on_a_worker_that_died_running_another_is_run_not_failed(tmp_path, start, references,
                                                                              tls):
    """One worker holds both runs (one running, one queued behind it) when it is SIGKILLed; with no
    failures allowed, Dask raises KilledWorker for both. The run that was running is failed; the one
    that never started is submitted again and ends as `selfcause evolve` would."""
    out = tmp_path / "sweep"
    with (dask.config.set({"distributed.scheduler.allowed-failures": 0}),
          open_client(workers=1, security=tls.security) as client):
        command = sweep_command(out, start, "--scheduler", client.scheduler.address, *tls.flags, seeds="1")
        sweep = subprocess.Popen(command, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
        try:
            def running_and_queued():
                for worker, keys in client.processing().items():
                    busy = [n for n in SEED_1 if 100 <= history_rows(out, n) < G - 100]
                    if len(keys) == 2 and busy:
                        return worker, busy[0]
                return None

            worker, name = wait_until(running_and_queued, "a run under way, the other queued", process=sweep)
            pid = client.run(os.getpid, workers=[worker])[worker]
            os.kill(pid, signal.SIGKILL)
            if psutil.pid_exists(pid):
                psutil.Process(pid).wait(timeout=30)
            stdout, stderr = sweep.communicate(timeout=TIMEOUT)
        finally:
            if sweep.poll() is None:
                sweep.kill()
                sweep.communicate()
    [queued] = [n for n in SEED_1 if n != name]
    assert sweep.returncode == 1, stderr
    assert "1 of 2 runs done, 1 failed" in stdout
    summary = pd.read_csv(out / "summary.csv").set_index("run")
    assert summary.loc[name, "status"] == "failed"
    assert "KilledWorker" in summary.loc[name, "error"]
    assert summary.loc[queued, "status"] == "done"
    assert_same_runs(out, references, [queued])
    resumed = subprocess.run(sweep_command(out, start, "--workers", "1", "--resume", seeds="1"),
                             capture_output=True, text=True, timeout=TIMEOUT)
    assert resumed.returncode == 0, resumed.stderr
    assert_same_runs(out, references, SEED_1)


# --- damaged result files are written again --------------------------------------------------------


def test_resume_repairs_a_finished_runs_damaged_or_missing_result_files_byte_for_byte(
        tmp_path, start, references):
    out = tmp_path / "sweep"
    done = subprocess.run(sweep_command(out, start, "--workers", "2"), capture_output=True, text=True,
                          timeout=TIMEOUT)
    assert done.returncode == 0, done.stderr
    runs = out / "runs"
    population = runs / NAMES[0] / "population.json"
    population.write_bytes(population.read_bytes()[:500])  # cut short, as a full disk leaves it
    (runs / NAMES[1] / "population.json").unlink()
    (runs / NAMES[2] / "best.json").write_text('{"format": "selfcause.genome/1", "tau": [1, 2]}')
    os.mkfifo(runs / NAMES[3] / "best.json.fifo")
    (runs / NAMES[3] / "best.json").unlink()
    (runs / NAMES[3] / "best.json.fifo").rename(runs / NAMES[3] / "best.json")  # a FIFO: never opened

    resumed = subprocess.run(sweep_command(out, start, "--workers", "2", "--resume"), capture_output=True,
                             text=True, timeout=TIMEOUT)
    assert resumed.returncode == 0, resumed.stderr
    assert "(4 to run)" in resumed.stdout
    assert_same_runs(out, references)
    assert (pd.read_csv(out / "summary.csv")["status"] == "done").all()


def test_a_sweep_json_or_status_file_that_is_a_fifo_is_refused_in_one_line_not_waited_on(tmp_path, start):
    out = tmp_path / "sweep"
    (out / "status").mkdir(parents=True)
    os.mkfifo(out / "sweep.json")
    started = time.monotonic()
    result = subprocess.run(sweep_command(out, start, "--workers", "1", "--resume"), capture_output=True,
                            text=True, timeout=120)
    one_line_error(result, "sweep.json", "FIFO")
    assert time.monotonic() - started < 100
    (out / "sweep.json").unlink()
    write_sweep_file(str(out), check_grid(Grid(("none",), (0.5,), 4.0, 20, (1,), start=start)))
    os.mkfifo(out / "status" / "none-lam0.5-T4-s1.json")
    command = ["selfcause", "sweep", "--interference", "none", "--lam", "0.5", "--duration", "4",
               "--generations", "20", "--seeds", "1", "--from", start, "--out", str(out), "--workers", "1",
               "--resume"]
    result = subprocess.run(command, capture_output=True, text=True, timeout=TIMEOUT)
    assert result.returncode == 0, result.stderr
    assert json.loads((out / "status" / "none-lam0.5-T4-s1.json").read_text())["status"] == "done"
    assert sorted(p.name for p in (out / "runs" / "none-lam0.5-T4-s1").iterdir()) == sorted(RUN_FILES)


# --- nobody without the certificate gets into the cluster -------------------------------------------


def test_a_sweeps_cluster_takes_tls_only_and_refuses_a_client_without_its_certificate():
    with open_client(workers=1) as client:
        address = client.scheduler.address
        assert address.startswith("tls://127.0.0.1:")
        workers = client.scheduler_info()["workers"]
        assert workers
        assert all(w.startswith("tls://") for w in workers)
        attempts = {"no credentials": dict(address=address),
                    "another certificate": dict(address=address, security=Security.temporary()),
                    "plain tcp": dict(address=address.replace("tls://", "tcp://"))}
        for what, kwargs in attempts.items():
            assert not _connects(**kwargs), what
        assert client.submit(sum, [1, 2], pure=False).result() == 3  # the sweep's own client still works


def _connects(**kwargs) -> bool:
    try:
        outsider = Client(**kwargs, timeout=5, set_as_default=False)
    except (OSError, TypeError, TimeoutError):  # refused, a reset handshake, no TLS context
        return False
    outsider.close()
    return True
