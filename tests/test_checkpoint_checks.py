"""A checkpoint's numbers are checked like a genome file's, and only regular files of a bounded size are
read from a run folder: a bad value or a FIFO named checkpoint.json is one line naming it, not a run
resumed into other results, a hang or a full memory (real `selfcause evolve` processes)."""

from __future__ import annotations

import json
import os
import subprocess
import sys
import time
from pathlib import Path

import pytest

from selfcause.core.regular_file import JSON_LIMIT
from selfcause.evolution.evolve import EvolveConfig, evolve

SMALL = dict(interference="none", lam=0.0, duration=1.0, generations=40, seed=3, population_size=10)


@pytest.fixture(scope="module")
def stopped(tmp_path_factory):
    """A run stopped at generation 20: its checkpoint is what each test edits."""
    out = tmp_path_factory.mktemp("stopped") / "run"
    evolve(EvolveConfig(**SMALL), out, hook=lambda stats, state: stats.generation < 20)
    return out


def resume(folder, timeout=120):
    return subprocess.run([sys.executable, "-m", "selfcause.cli", "evolve", str(folder), "--resume"],
                          capture_output=True, text=True, timeout=timeout)


def copy_of(stopped, tmp_path) -> Path:
    folder = tmp_path / "run"
    folder.mkdir()
    for name in ("checkpoint.json", "history.csv"):
        (folder / name).write_bytes((stopped / name).read_bytes())
    return folder


def files(folder: Path) -> dict:
    return {p.name: p.read_bytes() for p in sorted(folder.iterdir())}


def one_line(result, *fragments) -> str:
    assert result.returncode == 2, (result.returncode, result.stderr)
    lines = result.stderr.strip().splitlines()
    assert len(lines) == 1, result.stderr
    assert "Traceback" not in result.stderr
    for fragment in fragments:
        assert fragment in lines[0], lines[0]
    return lines[0]


def _set(path: list, value):
    def change(data):
        target = data
        for key in path[:-1]:
            target = target[key]
        target[path[-1]] = value
    return change


def _weights_input_row(data):
    data["state"]["weights"][3][0][2] = 0.5  # row 0 is the left sensor's: incoming weights must be zero


@pytest.mark.parametrize(("change", "field"), [
    (_set(["state", "tau", 2, 4], float("nan")), "state.tau[2][4]: not a finite number (nan)"),
    (_set(["state", "bias", 0, 1], float("inf")), "state.bias[0][1]: not a finite number (inf)"),
    (_set(["state", "tau", 1, 0], 1e6), "state.tau[1][0]: 1000000.0 is outside"),
    (_set(["state", "weights", 5, 7, 2], -1e300), "state.weights[5][7][2]: -1e+300 is outside"),
    (_weights_input_row, "state.weights[3][0]: row 0 is an input neuron's"),
    (_set(["config", "mutation"], 1e308), "config.mutation: must be > 0 and <= 1"),
    (_set(["config", "population_size"], -5), "config.population_size: must be an even number"),
    (_set(["config", "lam"], "0.5"), "config.lam: expected a number, got a str"),
    (_set(["config", "duration"], True), "config.duration: expected a number, got a boolean"),
    (_set(["config", "lam"], 7.0), "config: lam:"),
    (_set(["config", "seed"], 2.5), "config.seed: expected an integer"),
    (_set(["config", "from_sha256"], "not a digest"), "config.from_sha256"),
    (_set(["config", "generations"], 10), "state.generation: 20 is past config.generations 10"),
])
def test_a_checkpoint_value_a_genome_file_would_refuse_is_one_line_naming_its_field(
        stopped, tmp_path, change, field):
    folder = copy_of(stopped, tmp_path)
    data = json.loads((folder / "checkpoint.json").read_text())
    change(data)
    (folder / "checkpoint.json").write_text(json.dumps(data))  # NaN and inf as Python's json writes them
    before = files(folder)
    line = one_line(resume(folder), "checkpoint.json", field)
    assert "damaged checkpoint" in line
    assert files(folder) == before  # nothing resumed, nothing rewritten


def test_a_checkpoint_with_every_value_intact_still_resumes(stopped, tmp_path):
    folder = copy_of(stopped, tmp_path)
    done = resume(folder)
    assert done.returncode == 0, done.stderr
    assert (folder / "best.json").exists()


@pytest.mark.parametrize("kind", ["fifo", "dev-zero", "folder", "huge"])
def test_a_checkpoint_that_is_no_regular_file_or_too_large_is_refused_unopened(stopped, tmp_path, kind):
    folder = copy_of(stopped, tmp_path)
    checkpoint = folder / "checkpoint.json"
    checkpoint.unlink()
    if kind == "fifo":
        os.mkfifo(checkpoint)
        expected = "FIFO"
    elif kind == "dev-zero":
        checkpoint.symlink_to("/dev/zero")
        expected = "character device"
    elif kind == "folder":
        checkpoint.mkdir()
        expected = "folder"
    else:
        with checkpoint.open("wb") as fh:  # sparse: no disk used, but larger than any checkpoint
            fh.truncate(JSON_LIMIT + 1)
        expected = "more than such a file can be"
    started = time.monotonic()
    one_line(resume(folder, timeout=100), "checkpoint.json", expected)
    assert time.monotonic() - started < 90  # refused, not waited on


def test_a_history_that_is_a_fifo_is_refused_not_waited_on(stopped, tmp_path):
    folder = copy_of(stopped, tmp_path)
    (folder / "history.csv").unlink()
    os.mkfifo(folder / "history.csv")
    one_line(resume(folder, timeout=100), "history.csv", "FIFO")


# --- a finished run's damaged result files -----------------------------------------------------------


@pytest.mark.parametrize("damage", ["cut short", "missing", "not a genome", "fifo"])
def test_evolve_resume_rewrites_a_finished_runs_damaged_results_byte_for_byte(tmp_path, damage):
    straight, folder = tmp_path / "straight", tmp_path / "run"
    for out in (straight, folder):
        evolve(EvolveConfig(**SMALL), out)
    population, best = folder / "population.json", folder / "best.json"
    if damage == "cut short":
        population.write_bytes(population.read_bytes()[:300])
    elif damage == "missing":
        population.unlink()
        best.unlink()
    elif damage == "not a genome":
        best.write_text('{"format": "selfcause.genome/1"}')
    else:
        population.unlink()
        os.mkfifo(population)
    done = resume(folder)
    assert done.returncode == 0, done.stderr
    assert files(folder) == files(straight)
