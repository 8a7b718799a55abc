"""The command line under faults and hostile values: one line, exit 2, nothing left behind."""

from __future__ import annotations

import json
import os
import resource
import stat
import subprocess
import sys
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parent.parent
ANCESTOR = str(ROOT / "data" / "populations" / "ancestor.json")


def selfcause(*args, limits=None, timeout=300, cwd=None):
    def apply():
        for which, value in (limits or {}).items():
            resource.setrlimit(which, (value, value))

    return subprocess.run([sys.executable, "-m", "selfcause.cli", *args], capture_output=True, text=True,
                          timeout=timeout, preexec_fn=apply if limits else None, cwd=cwd)


def one_line(result, *fragments):
    assert result.returncode == 2, (result.returncode, result.stderr)
    lines = result.stderr.strip().splitlines()
    assert len(lines) == 1, result.stderr
    assert "Traceback" not in result.stderr, result.stderr
    for fragment in fragments:
        assert fragment in lines[0], lines[0]
    return lines[0]


# --- 8: tracebacks become one line ----------------------------------------------------------------

@pytest.mark.parametrize("command", [["jobs", "list"], ["jobs", "show", "job-0001"],
                                     ["jobs", "submit", "--interference", "none", "--lam", "0", "--duration",
                                      "1", "--generations", "3", "--seed", "1", "--population-size", "4"],
                                     ["worker", "--once"]])
def test_a_damaged_queue_database_is_one_line(tmp_path, command):
    queue = tmp_path / "jobs" / "queue"
    queue.mkdir(parents=True)
    (queue / "cache.db").write_bytes(b"this is not a database, it is a text file " * 100)
    result = selfcause(*command, "--home", str(tmp_path))
    one_line(result, "damaged", str(queue))


def test_a_simulate_too_big_for_memory_is_refused_before_work_starts(tmp_path):
    out = tmp_path / "huge.csv"
    result = selfcause("simulate", "--genome", ANCESTOR, "--clock", "--interference", "none", "--lam", "0",
                       "--duration", "10000", "--out", str(out), limits={resource.RLIMIT_AS: 3 << 30})
    one_line(result, "--duration", "memory")
    assert [p.name for p in tmp_path.iterdir()] == []


# at 1100 MB the run fits and writes its whole CSV (about 20 s): in the slow tier
@pytest.mark.parametrize("megabytes", [500, 700, 900, pytest.param(1100, marks=pytest.mark.slow)])
def test_memory_running_out_is_one_line(tmp_path, megabytes):
    """Under each limit the run is refused up front or runs out of memory on the way: one line either way."""
    out = tmp_path / "some.csv"
    result = selfcause("simulate", "--genome", ANCESTOR, "--clock", "--interference", "none", "--lam", "0",
                       "--duration", "600", "--out", str(out), limits={resource.RLIMIT_AS: megabytes << 20})
    if result.returncode == 0:  # it fitted
        assert out.exists()
        return
    one_line(result, "memory")
    assert [p.name for p in tmp_path.iterdir()] == []


def test_evolve_population_size_has_an_upper_bound(tmp_path):
    result = selfcause("evolve", "--interference", "none", "--lam", "0", "--duration", "1", "--generations",
                       "1", "--seed", "1", "--population-size", "100000000", "--out", str(tmp_path / "run"))
    one_line(result, "--population-size", "1000")
    assert not (tmp_path / "run").exists()


@pytest.mark.parametrize(("flags", "fragment"), [(["--port", "99999"], "--port"), (["--port", "x"], "--port"),
                                             (["--bogus"], "--bogus"), (["--host"], "--host")])
def test_serve_refuses_bad_flags_in_one_line(flags, fragment):
    one_line(selfcause("serve", *flags, timeout=120), fragment)


# --- 9: evaluate never writes NaN ------------------------------------------------------------------

@pytest.mark.parametrize("light", ["1e200,1e200", "1e300,0", "0,-1e155"])
def test_evaluate_refuses_lights_too_far_away_and_writes_nothing(tmp_path, light):
    out = tmp_path / "fitness.json"
    result = selfcause("evaluate", "--population", ANCESTOR, "--light", light, "--interference", "none",
                       "--lam", "0", "--duration", "1", "--out", str(out))
    one_line(result, "light")
    assert not out.exists()


def test_evaluate_writes_standard_json(tmp_path):
    out = tmp_path / "fitness.json"
    result = selfcause("evaluate", "--population", ANCESTOR, "--light", "1000,-1000", "--interference",
                       "none", "--lam", "0", "--duration", "1", "--out", str(out))
    assert result.returncode == 0, result.stderr
    text = out.read_text()
    json.loads(text, parse_constant=lambda name: pytest.fail(f"non-standard JSON: {name}"))


# --- 11: outputs get the usual permissions; errors name the user's path -----------------------------

@pytest.mark.parametrize(("command", "name"), [
    (["simulate", "--genome", ANCESTOR, "--light", "1,1", "--duration", "1"], "run.csv"),
    (["simulate", "--genome", ANCESTOR, "--light", "1,1", "--duration", "1"], "run.parquet"),
    (["evaluate", "--population", ANCESTOR, "--clock", "--duration", "1"], "fitness.json"),
])
def test_outputs_are_created_with_the_usual_permissions(tmp_path, command, name):
    out = tmp_path / name
    result = selfcause(*command, "--interference", "none", "--lam", "0", "--out", str(out))
    assert result.returncode == 0, result.stderr
    umask = os.umask(0)
    os.umask(umask)
    assert stat.S_IMODE(out.stat().st_mode) == 0o666 & ~umask


def test_a_full_disk_names_the_users_file_and_leaves_nothing(tmp_path):
    out = tmp_path / "run.csv"
    result = selfcause("simulate", "--genome", ANCESTOR, "--clock", "--interference", "none", "--lam", "0",
                       "--duration", "20", "--out", str(out), limits={resource.RLIMIT_FSIZE: 100_000})
    line = one_line(result, str(out))
    assert ".selfcause-" not in line
    assert ".tmp" not in line
    assert [p.name for p in tmp_path.iterdir()] == []
