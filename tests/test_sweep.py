"""Tests of `selfcause sweep` on a real Dask distributed cluster on loopback (no mocks).

Every run of a sweep must be, file for file, the `selfcause evolve` run with the same flags,
also after a worker is SIGKILLed mid-run or the sweep is stopped with Ctrl+C and resumed.
"""

from __future__ import annotations

import hashlib
import io
import json
import os
import shutil
import signal
import socket
import statistics
import subprocess
import time
from pathlib import Path

import _sweep_probes
import pandas as pd
import psutil
import pytest
from sweep_helpers import (
    LAM,
    NAMES,
    TIMEOUT,
    G,
    T,
    assert_same_runs,
    evolve_command,
    history_rows,
    listing,
    make_references,
    make_start,
    make_tls_files,
    sweep_command,
    wait_until,
)

from selfcause.cli.progress import RunsBar
from selfcause.evolution.evolve import EvolveConfig, evolve
from selfcause.sweeps.runner import (
    SUMMARY_COLUMNS,
    SWEEP_FORMAT,
    Grid,
    SweepError,
    check_grid,
    open_client,
    parse_seeds,
)

pytestmark = pytest.mark.slow

@pytest.fixture(scope="module")
def start(tmp_path_factory):
    return make_start(tmp_path_factory)


@pytest.fixture(scope="module")
def references(start, tmp_path_factory):
    return make_references(start, tmp_path_factory)


@pytest.fixture(scope="module")
def tls(tmp_path_factory):
    return make_tls_files(tmp_path_factory.mktemp("tls"))


# --- the sweep is a set of evolve runs ---------------------------------------------------


def test_a_sweep_of_two_kinds_and_two_seeds_equals_four_evolve_runs_file_for_file(
        tmp_path, start, references):
    out = tmp_path / "sweep"
    done = subprocess.run(sweep_command(out, start, "--workers", "2"), capture_output=True, text=True,
                          timeout=TIMEOUT)
    assert done.returncode == 0, done.stderr
    assert "4 of 4 runs done, 0 failed" in done.stdout
    assert_same_runs(out, references)
    assert listing(out) == ["runs", "status", "summary.csv", "summary.parquet", "sweep.json"]

    record = json.loads((out / "sweep.json").read_text())
    assert record["format"] == SWEEP_FORMAT
    assert record["version"]
    assert record["grid"] == {"kinds": ["none", "sigmoid"], "lams": [0.5], "duration": 4.0, "generations": G,
                              "seeds": [1, 2], "mutation": 0.04, "from": start,
                              "from_sha256": record["grid"]["from_sha256"]}
    assert len(record["grid"]["from_sha256"]) == 64

    csv, parquet = pd.read_csv(out / "summary.csv"), pd.read_parquet(out / "summary.parquet")
    assert list(csv.columns) == list(parquet.columns) == list(SUMMARY_COLUMNS)
    assert list(csv["run"]) == NAMES
    for frame in (csv, parquet):
        assert (frame["status"] == "done").all()
        assert (frame["generations_done"] == G).all()
        assert (frame["seconds"] > 0).all()
    for name, best, median in zip(csv["run"], csv["best_fitness"], csv["median_fitness"], strict=True):
        fitness = json.loads((references / name / "population.json").read_text())["fitness"]
        assert best == fitness[0]
        assert median == statistics.median(fitness)
    for name in NAMES:
        status = json.loads((out / "status" / f"{name}.json").read_text())
        assert status["status"] == "done"
        assert status["seconds"] > 0
        assert status["generation"] == G


def test_a_random_start_without_from_equals_evolve_from_random(tmp_path):
    out, ref = tmp_path / "sweep", tmp_path / "ref"
    done = subprocess.run(["selfcause", "sweep", "--interference", "none", "--lam", "0", "--duration", "1",
                           "--generations", "20", "--seeds", "3..3", "--out", str(out), "--workers", "1"],
                          capture_output=True, text=True, timeout=TIMEOUT)
    assert done.returncode == 0, done.stderr
    made = subprocess.run(evolve_command("none", 3, ref / "none-lam0-T1-s3", duration="1", generations=20,
                                         lam="0"), capture_output=True, text=True, timeout=TIMEOUT)
    assert made.returncode == 0, made.stderr
    assert_same_runs(out, ref, ["none-lam0-T1-s3"])
    assert json.loads((out / "sweep.json").read_text())["grid"]["from"] is None


def test_a_custom_psi_sweep_equals_evolve_with_that_psi(tmp_path, start):
    out, ref, psi = tmp_path / "sweep", tmp_path / "ref", "0.5*(1 + tanh(20*(abs(m) - 0.3)))"
    done = subprocess.run(["selfcause", "sweep", "--interference", "custom", "--psi", psi, "--lam", LAM,
                           "--duration", T, "--generations", "20", "--seeds", "4", "--from", start,
                           "--out", str(out), "--workers", "1"],
                          capture_output=True, text=True, timeout=TIMEOUT)
    assert done.returncode == 0, done.stderr
    name = f"custom-lam{float(LAM):g}-T{float(T):g}-s4"
    command = [*evolve_command("custom", 4, ref / name, start=start, generations=20), "--psi", psi]
    made = subprocess.run(command, capture_output=True, text=True, timeout=TIMEOUT)
    assert made.returncode == 0, made.stderr
    assert_same_runs(out, ref, [name])
    assert json.loads((out / "sweep.json").read_text())["grid"]["psi"] == psi
    best = json.loads((out / "runs" / name / "best.json").read_text())
    assert best["provenance"]["condition"]["psi"] == psi


def test_a_cmaes_grid_runs_on_dask_as_evolve_runs_named_with_cmaes(tmp_path, start):
    """Grid(..., optimizer="cmaes") through the Python API, as a study builds it: each run is the
    CMA-ES evolve run of the same settings, file for file, in a folder named with -cmaes."""
    from selfcause.sweeps.runner import sweep

    out, ref = tmp_path / "sweep", tmp_path / "ref"
    grid = Grid(kinds=("sigmoid",), lams=(0.5,), duration=4.0, generations=15, seeds=(1, 2), start=start,
                optimizer="cmaes")
    result = sweep(grid, out, workers=1)
    assert result.count("done") == 2
    names = ["sigmoid-lam0.5-T4-s1-cmaes", "sigmoid-lam0.5-T4-s2-cmaes"]
    assert [row["run"] for row in result.rows] == names
    for seed, name in zip((1, 2), names, strict=True):
        evolve(EvolveConfig("sigmoid", 0.5, 4.0, 15, seed, start=start, optimizer="cmaes"), ref / name)
    assert_same_runs(out, ref, names)
    assert json.loads((out / "sweep.json").read_text())["grid"]["optimizer"] == "cmaes"
    microbial = Grid(kinds=("sigmoid",), lams=(0.5,), duration=4.0, generations=15, seeds=(1, 2), start=start)
    with pytest.raises(SweepError, match=r"holds another sweep's grid.*optimizer cmaes"):
        sweep(microbial, out, workers=1, resume=True)
    assert "optimizer" not in check_grid(microbial).to_json()  # GA grids' sweep.json is unchanged


# --- faults -------------------------------------------------------------------------------


def test_a_worker_sigkilled_mid_run_is_rescheduled_and_the_sweep_ends_identical(tmp_path, start, references,
                                                                                 tls):
    out = tmp_path / "sweep"
    with open_client(workers=2, security=tls.security) as client:
        command = sweep_command(out, start, "--scheduler", client.scheduler.address, *tls.flags)
        sweep = subprocess.Popen(command, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
        try:
            def running_with_checkpoints():
                for worker, keys in client.processing().items():
                    for key in keys:
                        name = next((n for n in NAMES if f"-{n}-" in str(key)), None)
                        if name and 100 <= history_rows(out, name) < G - 100:
                            return worker, name
                return None

            worker, name = wait_until(running_with_checkpoints, "a run with checkpoints", process=sweep)
            pid = client.run(os.getpid, workers=[worker])[worker]
            os.kill(pid, signal.SIGKILL)
            if psutil.pid_exists(pid):
                psutil.Process(pid).wait(timeout=30)  # dead: it can write nothing more
            killed_at = history_rows(out, name)
            assert not (out / "runs" / name / "best.json").exists(), "the run had ended before the kill"
            assert killed_at < G
            stdout, stderr = sweep.communicate(timeout=TIMEOUT)
        finally:
            if sweep.poll() is None:
                sweep.kill()
    assert sweep.returncode == 0, stderr
    assert "4 of 4 runs done" in stdout
    assert_same_runs(out, references)
    assert (pd.read_csv(out / "summary.csv")["status"] == "done").all()


def test_ctrl_c_stops_every_run_at_a_checkpoint_and_resume_finishes_them_identically(
        tmp_path, start, references):
    out = tmp_path / "sweep"
    # a new session, so the test can send SIGINT to the whole process group as a terminal's Ctrl+C does
    sweep = subprocess.Popen(sweep_command(out, start, "--workers", "2"), stdout=subprocess.PIPE,
                             stderr=subprocess.PIPE, text=True, start_new_session=True)
    try:
        wait_until(lambda: any(100 <= history_rows(out, n) < G - 100 for n in NAMES), "a run under way",
                   process=sweep)
        os.killpg(sweep.pid, signal.SIGINT)
        _stdout, stderr = sweep.communicate(timeout=TIMEOUT)
    finally:
        if sweep.poll() is None:
            os.killpg(sweep.pid, signal.SIGKILL)
    assert sweep.returncode == 130, stderr
    assert stderr.strip().splitlines()[-1].startswith("selfcause sweep: interrupted:")
    assert "Traceback" not in stderr
    summary = pd.read_csv(out / "summary.csv")
    unfinished = summary[summary["status"] != "done"]
    assert len(unfinished) >= 1
    assert set(unfinished["status"]) <= {"stopped", "pending"}
    for name in summary.loc[summary["status"] == "stopped", "run"]:
        status = json.loads((out / "status" / f"{name}.json").read_text())
        assert status["status"] == "stopped"
        assert status["generation"] == history_rows(out, name)
        assert not [f for f in listing(out / "runs" / name) if f.endswith(".tmp")]

    resumed = subprocess.run(sweep_command(out, start, "--workers", "2", "--resume"), capture_output=True,
                             text=True, timeout=TIMEOUT)
    assert resumed.returncode == 0, resumed.stderr
    assert f"({len(unfinished)} to run)" in resumed.stdout
    assert_same_runs(out, references)


def test_an_adopted_folder_resumes_and_a_damaged_run_is_recorded_failed(tmp_path, start, references):
    """The census driver's layout: sweep.json written by hand, runs in every state, its status files."""
    out = tmp_path / "census"
    finished, partial, damaged, absent = NAMES
    shutil.copytree(references / finished, out / "runs" / finished)
    (out / "status").mkdir()
    (out / "status" / f"{finished}.json").write_text('{"status": "done", "seconds": 12.5}')
    evolve(EvolveConfig("sigmoid", 0.5, 4.0, G, 1, start=start), out / "runs" / partial,
           hook=lambda stats, state: stats.generation < 150)
    shutil.copytree(references / damaged, out / "runs" / damaged)
    checkpoint = out / "runs" / damaged / "checkpoint.json"
    checkpoint.write_bytes(checkpoint.read_bytes()[:1000])  # as a crash while copying leaves it
    (out / "runs" / damaged / "best.json").unlink()
    (out / "runs" / damaged / "population.json").unlink()
    grid = {"kinds": ["sigmoid", "none"], "lams": [0.5], "duration": 4, "generations": G, "seeds": [2, 1],
            "mutation": 0.04, "from": start,
            "from_sha256": hashlib.sha256(Path(start).read_bytes()).hexdigest()}
    (out / "sweep.json").write_text(json.dumps({"format": SWEEP_FORMAT, "version": "0.1.0", "grid": grid}))

    done = subprocess.run(sweep_command(out, start, "--workers", "2", "--resume"), capture_output=True,
                          text=True, timeout=TIMEOUT)
    assert done.returncode == 1, done.stderr
    assert done.stderr.strip().splitlines() == [
        f"selfcause sweep: 1 runs failed; their errors are in {out / 'summary.csv'}"]
    assert "(3 to run)" in done.stdout
    assert_same_runs(out, references, [finished, partial, absent])
    summary = pd.read_csv(out / "summary.csv").set_index("run")
    assert summary.loc[finished, "seconds"] == 12.5
    assert summary.loc[finished, "status"] == "done"
    assert summary.loc[damaged, "status"] == "failed"
    assert "checkpoint" in summary.loc[damaged, "error"]
    status = json.loads((out / "status" / f"{damaged}.json").read_text())
    assert status["status"] == "failed"
    assert "checkpoint" in status["error"]
    assert list(summary.loc[[partial, absent], "status"]) == ["done", "done"]


# --- worker processes --------------------------------------------------------------------


def test_local_workers_are_spawned_after_numba_ran_even_if_dask_is_told_to_fork():
    import dask
    import numba.np.ufunc.parallel as numba_parallel

    from selfcause import evaluate, load_population

    evaluate(load_population(_sweep_probes.ANCESTOR), "clock", duration=1.0)
    assert numba_parallel._is_initialized  # this process has run Numba's OpenMP threads
    with (dask.config.set({"distributed.worker.multiprocessing-method": "fork"}),
          open_client(workers=2, threads_per_worker=2) as client):
        facts = client.run(_sweep_probes.worker_facts)
        assert len(facts) == 2
        for fact in facts.values():  # a forked worker would hold this process's modules
            assert fact == {"numba_imported": False, "kernels_imported": False, "spawned_child": True,
                            "env": "2"}
        # NUMBA_NUM_THREADS took effect; a task asking for fewer threads gets fewer
        first = sorted(facts)[0]
        on_first = dict(pure=False, workers=[first])
        assert client.submit(_sweep_probes.task_threads, 2, **on_first).result() == (2, 2, 50)
        assert client.submit(_sweep_probes.task_threads, 1, **on_first).result() == (2, 1, 50)


# --- bad input: exit 2, one line, nothing written ---------------------------------------------


def _closed_port() -> int:
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return s.getsockname()[1]


@pytest.mark.parametrize(("change", "words"), [
    ({"--interference": "none,cubic"}, "unknown kind 'cubic'"),
    ({"--lam": "1.5"}, "must be in [0, 1]"),
    ({"--lam": "-0.1"}, "must be in [0, 1]"),
    ({"--lam": "0.5,x"}, "--lam"),
    ({"--seeds": "5..4"}, "seed list is empty"),
    ({"--seeds": ","}, "seed list is empty"),
    ({"--seeds": "1..x"}, "--seeds"),
    ({"--duration": "soon"}, "--duration"),
    ({"--duration": "0"}, "--duration"),
    ({"--from": "missing.json"}, "no such file"),
    ({"--scheduler": "tcp://127.0.0.1:{port}"}, "cannot reach"),
    ({"--scheduler": "tls://127.0.0.1:{port}"}, "takes TLS connections; give --tls-ca-file"),
    ({"--tls-cert": "cert.pem"}, "--tls-cert: give it with --scheduler"),
    ({"--scheduler": "tls://127.0.0.1:{port}", "--tls-ca-file": "ca.pem"}, "--tls-cert: give --tls-ca-file"),
    ({"--scheduler": "tls://127.0.0.1:{port}", "--tls-ca-file": "no.pem", "--tls-cert": "no.pem",
      "--tls-key": "no.pem"}, "--tls-ca-file: no.pem: cannot read it"),
    ({"--resume": None}, "no sweep.json"),
    ({"--interference": "none,custom"}, "give the function with --psi"),
    ({"--psi": "abs(m)"}, "--psi: give it with --interference custom"),
    ({"--interference": "custom", "--psi": "__import__('os')"}, "psi:"),
    ({"--interference": "custom", "--psi": "m.real"}, "psi:"),
    ({"--optimizer": "ga"}, "--optimizer"),
])
def test_bad_input_exits_2_with_one_line_and_writes_nothing(tmp_path, start, change, words):
    flags = {"--interference": "none,sigmoid", "--lam": LAM, "--duration": T, "--generations": "10",
             "--seeds": "1,2", "--from": start, "--out": str(tmp_path / "sweep")}
    flags.update({k: (v.format(port=_closed_port()) if v else v) for k, v in change.items()})
    argv = ["selfcause", "sweep"]
    argv += [part for k, v in flags.items() for part in ((k,) if v is None else (k, v))]
    started = time.monotonic()
    result = subprocess.run(argv, capture_output=True, text=True, timeout=60, cwd=tmp_path)
    assert result.returncode == 2, result.stderr
    lines = result.stderr.strip().splitlines()
    assert len(lines) == 1, lines
    assert lines[0].startswith("selfcause sweep: error: "), lines
    assert words in lines[0], lines
    assert result.stdout == ""
    assert not (tmp_path / "sweep").exists()
    assert time.monotonic() - started < 30  # an unreachable scheduler fails fast


def test_a_folder_holding_another_sweeps_grid_is_refused_untouched(tmp_path, start):
    out = tmp_path / "sweep"
    out.mkdir()
    other = {"format": SWEEP_FORMAT, "version": "0.1.0",
             "grid": {"kinds": ["squared"], "lams": [0.5], "duration": "paper", "generations": 10,
                      "seeds": [1], "mutation": 0.04, "from": None, "from_sha256": None}}
    (out / "sweep.json").write_text(json.dumps(other))
    before = {p: p.read_bytes() for p in out.rglob("*")}
    for extra in ((), ("--resume",)):
        result = subprocess.run(sweep_command(out, start, *extra), capture_output=True, text=True, timeout=60)
        assert result.returncode == 2
        lines = result.stderr.strip().splitlines()
        assert len(lines) == 1, lines
        assert ("holds another sweep's grid" if extra else "holds a sweep already") in lines[0]
    assert {p: p.read_bytes() for p in out.rglob("*")} == before


# --- the grid and the bar ---------------------------------------------------------------------


def test_seed_specs_and_the_papers_durations():
    assert parse_seeds("3..6") == (3, 4, 5, 6)
    assert parse_seeds("9,2,5") == (9, 2, 5)
    assert parse_seeds("5..4") == ()
    with pytest.raises(SweepError, match="--seeds"):
        parse_seeds("a..b")
    grid = check_grid(Grid(("sinusoidal", "none", "squared", "sigmoid"), (0.5, 0.25), "paper", 10, (2, 1)))
    assert grid.kinds == ("none", "sigmoid", "squared", "sinusoidal")
    assert grid.lams == (0.25, 0.5)
    names = [spec.name for spec in grid.runs()]
    assert names[:4] == ["none-lam0.25-T10-s1", "none-lam0.5-T10-s1", "sigmoid-lam0.25-T10-s1",
                         "sigmoid-lam0.5-T10-s1"]
    assert "squared-lam0.5-T20-s2" in names
    assert "sinusoidal-lam0.25-T20-s1" in names
    assert len(names) == 16
    with pytest.raises(SweepError, match="same run name"):
        check_grid(Grid(("none",), (0.5, 0.5000000001), 10.0, 10, (1,)))
    cmaes = check_grid(Grid(("sigmoid",), (0.5,), "paper", 10, (3,), optimizer="cmaes"))
    assert [spec.name for spec in cmaes.runs()] == ["sigmoid-lam0.5-T10-s3-cmaes"]
    with pytest.raises(SweepError, match="--optimizer: unknown optimizer 'ga'"):
        check_grid(Grid(("none",), (0.5,), 10.0, 10, (1,), optimizer="ga"))


class _Terminal(io.StringIO):
    def isatty(self):
        return True


def test_the_progress_bar_counts_runs_and_shows_the_dashboard():
    stream = _Terminal()
    bar = RunsBar(stream)
    bar.start({"total": 8, "todo": 6, "dashboard": "http://127.0.0.1:8787/status", "scheduler": "x"})
    rows = [{"status": "done"}] * 3 + [{"status": "failed"}] + [{"status": "pending"}] * 4
    bar.run_ended(rows[0], rows)
    bar.close()
    text = stream.getvalue()
    assert "2/8 runs" in text
    assert "3/8 runs, 1 failed" in text
    assert "dashboard http://127.0.0.1:8787/status" in text
    assert text.endswith("\n")
    quiet = io.StringIO()
    RunsBar(quiet).start({"total": 1, "todo": 1, "dashboard": None, "scheduler": "x"})
    assert quiet.getvalue() == ""

