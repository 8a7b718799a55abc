"""Tests of selfcause.evolution.evolve and the `evolve` / `reproduce` commands: files, checkpoints, resume."""

from __future__ import annotations

import io
import json
import os
import signal
import subprocess
import sys
import time

import numpy as np
import pytest
from evolve_helpers import OUTPUTS, read, same_outputs

from selfcause import cli
from selfcause.cli.progress import ProgressBar
from selfcause.evolution import evolve as evolve_module
from selfcause.evolution import experiment as experiment_module
from selfcause.evolution.evolve import (
    EvolveConfig,
    RunFolderError,
    evolve,
    read_checkpoint,
)
from selfcause.evolution.experiment import reproduce
from selfcause.evolution.ga import HISTORY_FIELDS, StopEvolution, random_state
from selfcause.genomes.files import load_genome, load_population, save_population
from selfcause.genomes.types import Population
from selfcause.model import sim

SMALL = dict(interference="none", lam=0.0, duration=2.0, generations=30, seed=4, population_size=10)


def evolve_args(out, *extra, generations=30, seed=4, duration="2"):
    return ["evolve", "--interference", "none", "--lam", "0", "--duration", duration,
            "--generations", str(generations), "--seed", str(seed), "--population-size", "10",
            "--out", str(out), *extra]


def run_cli(capsys, argv):
    code = cli.main(argv)
    captured = capsys.readouterr()
    return code, captured.out, captured.err


# --- output files --------------------------------------------------------------------


def test_outputs_are_sorted_best_first_on_the_clock_lights_with_provenance(tmp_path):
    result = evolve(EvolveConfig(**SMALL), tmp_path / "run")
    folder = tmp_path / "run"
    assert result.completed
    assert result.generation == 30
    population = load_population(folder / "population.json")
    meta = population.meta
    assert meta["condition"] == {"interference": "none", "lam": 0.0, "duration": 2.0}
    assert (meta["seed"], meta["generations"], meta["population_size"], meta["from"]) == (4, 30, 10, "random")
    assert meta["mutation"] == evolve_module.MUTATION
    fitness = np.array(meta["fitness"])
    assert np.all(np.diff(fitness) >= 0)
    np.testing.assert_allclose(sim.evaluate(population, "clock", sim.Condition("none", 0.0, 2.0)),
                               fitness, rtol=1e-12)
    best = load_genome(folder / "best.json")
    assert best.name == population[0].name == f"{meta['name']}-0"
    np.testing.assert_array_equal(best.weights, population[0].weights)
    assert best.meta["fitness"] == fitness[0]
    assert best.meta["provenance"]["seed"] == 4
    lines = read(folder, "history.csv").decode().splitlines()
    assert lines[0] == ",".join(HISTORY_FIELDS)
    assert [int(line.split(",")[0]) for line in lines[1:]] == list(range(1, 31))
    assert [s.generation for s in result.history] == list(range(1, 31))


def test_same_seed_same_files_different_seed_different_files(tmp_path, capsys):
    for name, seed in (("a", 4), ("b", 4), ("c", 5)):
        code, out, err = run_cli(capsys, evolve_args(tmp_path / name, seed=seed))
        assert code == 0, err
        assert "population.json" in out
    assert same_outputs(tmp_path / "a", tmp_path / "b")
    assert read(tmp_path / "a", "checkpoint.json") == read(tmp_path / "b", "checkpoint.json")
    assert all(read(tmp_path / "a", n) != read(tmp_path / "c", n) for n in OUTPUTS)


# --- stopping and resuming --------------------------------------------------------------


def test_a_hook_can_stop_a_run_and_a_resume_matches_an_uninterrupted_run(tmp_path):
    config = EvolveConfig(**SMALL)
    evolve(config, tmp_path / "straight", checkpoint_every=7)
    stopped = evolve(config, tmp_path / "stopped", checkpoint_every=7,
                     hook=lambda stats, state: stats.generation != 11)
    assert not stopped.completed
    assert stopped.generation == 11
    assert stopped.population is None
    assert not (tmp_path / "stopped" / "population.json").exists()
    _, state, history = read_checkpoint(tmp_path / "stopped")
    assert state.generation == 11
    assert len(history) == 11

    def raiser(stats, state):
        if stats.generation == 20:
            raise StopEvolution

    again = evolve(config, tmp_path / "stopped", resume=True, hook=raiser)
    assert again.generation == 20
    done = evolve(config, tmp_path / "stopped", resume=True, checkpoint_every=3)
    assert done.completed
    assert [s.generation for s in done.history] == list(range(1, 31))
    assert same_outputs(tmp_path / "straight", tmp_path / "stopped")


def test_a_crash_between_checkpoints_resumes_from_the_last_one_exactly(tmp_path):
    config = EvolveConfig(**SMALL)
    evolve(config, tmp_path / "straight")

    def crash(stats, state):
        if stats.generation == 17:
            raise RuntimeError("power cut")

    with pytest.raises(RuntimeError):
        evolve(config, tmp_path / "crashed", hook=crash, checkpoint_every=5)
    _, state, _ = read_checkpoint(tmp_path / "crashed")
    assert state.generation == 15
    evolve(config, tmp_path / "crashed", resume=True)
    assert same_outputs(tmp_path / "straight", tmp_path / "crashed")
    # resuming a finished run rewrites the same files
    evolve(config, tmp_path / "crashed", resume=True)
    assert same_outputs(tmp_path / "straight", tmp_path / "crashed")


@pytest.mark.slow  # two runs in subprocesses, one killed on the way
def test_sigkill_mid_run_then_resume_gives_the_files_of_an_uninterrupted_run(tmp_path):
    argv = evolve_args(tmp_path / "killed", "--checkpoint-every", "10",
                       generations=1000, seed=8, duration="1")
    command = [sys.executable, "-m", "selfcause.cli", *argv]
    env = {**os.environ, "PYTHONHASHSEED": "0"}
    process = subprocess.Popen(command, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL, env=env)
    checkpoint = tmp_path / "killed" / "checkpoint.json"
    generation, deadline = 0, time.monotonic() + 60
    try:
        while time.monotonic() < deadline and process.poll() is None:
            try:
                generation = json.loads(checkpoint.read_bytes())["state"]["generation"]
            except (OSError, ValueError):
                generation = 0
            if generation >= 100:
                break
            time.sleep(0.005)
        process.send_signal(signal.SIGKILL)
    finally:
        process.wait(timeout=30)
    assert process.returncode == -signal.SIGKILL, "the run ended before it could be killed"
    _, state, _ = read_checkpoint(tmp_path / "killed")
    assert 100 <= state.generation < 1000
    assert not (tmp_path / "killed" / "population.json").exists()

    resumed = subprocess.run([*command, "--resume"], capture_output=True, text=True, env=env)
    assert resumed.returncode == 0, resumed.stderr
    straight = [sys.executable, "-m", "selfcause.cli",
                *evolve_args(tmp_path / "straight", generations=1000, seed=8, duration="1")]
    assert subprocess.run(straight, capture_output=True, env=env).returncode == 0
    assert same_outputs(tmp_path / "straight", tmp_path / "killed")


# --- refusals: one line, exit status 2 -------------------------------------------------------


def one_line_error(capsys, argv, *fragments):
    code, _, err = run_cli(capsys, argv)
    assert code == 2
    assert err.count("\n") == 1, err
    assert err.startswith("selfcause "), err
    for fragment in fragments:
        assert fragment in err, err
    return err


def test_a_folder_holding_a_run_is_not_overwritten_and_resume_needs_the_same_settings(tmp_path, capsys):
    out = tmp_path / "run"
    assert run_cli(capsys, evolve_args(out, generations=5))[0] == 0
    before = read(out, "population.json")
    one_line_error(capsys, evolve_args(out, generations=5), "holds a run", "--resume")
    one_line_error(capsys, evolve_args(out, "--resume", generations=5, seed=9), "--seed 4, not 9")
    one_line_error(capsys, evolve_args(out, "--resume", generations=4), "--generations 5, not 4",
                   "or more to extend it")
    one_line_error(capsys, evolve_args(out, "--resume", "--mutation", "0.1", generations=5), "--mutation")
    one_line_error(capsys, evolve_args(out, "--resume", generations=5, duration="3"), "--duration")
    assert read(out, "population.json") == before
    one_line_error(capsys, evolve_args(tmp_path / "empty", "--resume"), "no checkpoint.json")


def test_resume_with_more_generations_extends_a_finished_run_to_the_files_of_a_longer_run(tmp_path, capsys):
    """A run of 300 equals a run of 200 extended to 300, byte for byte (the checkpoint too)."""
    straight, extended = tmp_path / "straight", tmp_path / "extended"
    assert run_cli(capsys, evolve_args(straight, generations=300))[0] == 0
    assert run_cli(capsys, evolve_args(extended, generations=200))[0] == 0
    assert read(extended, "population.json") != read(straight, "population.json")
    code, _, err = run_cli(capsys, evolve_args(extended, "--resume", generations=300))
    assert code == 0, err
    for name in (*OUTPUTS, "checkpoint.json"):
        assert read(extended, name) == read(straight, name), name
    assert load_population(extended / "population.json").meta["generations"] == 300
    assert len(read(extended, "history.csv").splitlines()) == 1 + 300


def test_a_stopped_run_resumed_with_more_generations_matches_the_longer_run(tmp_path):
    config = EvolveConfig(**SMALL)
    longer = EvolveConfig(**{**SMALL, "generations": 45})
    evolve(longer, tmp_path / "straight")

    def stop_at_12(stats, state):
        return stats.generation < 12

    assert not evolve(config, tmp_path / "stopped", hook=stop_at_12).completed
    result = evolve(longer, tmp_path / "stopped", resume=True)
    assert result.completed
    assert result.generation == 45
    assert same_outputs(tmp_path / "stopped", tmp_path / "straight")


@pytest.mark.parametrize(("extra", "fragment"), [
    (["--population-size", "9"], "even"),
    (["--mutation", "0"], "--mutation"),
    (["--mutation", "2"], "--mutation"),
    (["--generations", "0"], "--generations"),
    (["--seed", "-1"], "--seed"),
    (["--lam", "1.5"], "lam"),
    (["--duration", "0"], "duration"),
    (["--interference", "loud"], "--interference"),
    (["--from", "missing.json"], "missing.json"),
])
def test_bad_flags_are_one_line_errors_and_write_nothing(tmp_path, capsys, extra, fragment):
    out = tmp_path / "run"
    one_line_error(capsys, evolve_args(out, generations=3) + extra, fragment)
    assert not out.exists()


def test_start_from_a_population_file(tmp_path, capsys):
    start = tmp_path / "start.json"
    save_population(start, random_state(3, 12).population())
    argv = ["evolve", "--interference", "squared", "--lam", "0.5", "--duration", "2", "--generations", "5",
            "--seed", "1", "--from", str(start), "--out", str(tmp_path / "a")]
    assert run_cli(capsys, argv)[0] == 0
    population = load_population(tmp_path / "a" / "population.json")
    assert len(population) == 12
    assert population.meta["from"] == "start.json"
    assert population.meta["condition"]["interference"] == "squared"
    one_line_error(capsys, [*argv[:-1], str(tmp_path / "b"), "--population-size", "10"],
                   "does not match the 12 members")
    odd = tmp_path / "odd.json"
    save_population(odd, Population(random_state(3, 12).population().genomes[:7]))
    one_line_error(capsys, [*argv[:-3], str(odd), "--out", str(tmp_path / "c")], "even number")
    # a resume checks the start population's contents, not only its name
    save_population(start, random_state(4, 12).population())
    one_line_error(capsys, [*argv, "--resume"], "--from")


def test_config_errors_from_the_library_are_value_errors(tmp_path):
    with pytest.raises(ValueError, match="generations"):
        evolve(EvolveConfig(**{**SMALL, "generations": 0}), tmp_path / "x")
    with pytest.raises(RunFolderError):
        evolve(EvolveConfig(**SMALL), tmp_path / "none", resume=True)
    (tmp_path / "file").write_text("x")
    with pytest.raises(RunFolderError, match="not a folder"):
        evolve(EvolveConfig(**SMALL), tmp_path / "file")
    assert not (tmp_path / "x").exists()


# --- progress bar -----------------------------------------------------------------------


class FakeTerminal(io.StringIO):
    def isatty(self):
        return True


def test_progress_bar_draws_on_a_terminal_only(tmp_path):
    terminal, pipe = FakeTerminal(), io.StringIO()
    bars = [ProgressBar(30, stream=terminal, rate=1e9), ProgressBar(30, stream=pipe)]
    evolve(EvolveConfig(**SMALL), tmp_path / "run", hook=lambda s, st: [bar(s, st) for bar in bars] and None)
    for bar in bars:
        bar.close()
    assert pipe.getvalue() == ""
    text = terminal.getvalue()
    assert text.count("\r") == 30
    assert text.endswith("\n")
    assert "30/30" in text
    assert "best" in text
    assert "gen/s" in text
    assert "#" * 24 in text


# --- reproduce ----------------------------------------------------------------------------


def test_reproduce_pipeline_ships_ancestor_replicates_and_solutions(tmp_path, monkeypatch):
    monkeypatch.setattr(experiment_module, "QUICK_GENERATIONS", (3, 2))
    lines = []
    result = reproduce(tmp_path / "out", quick=True, log=lines.append)
    out = tmp_path / "out"
    names = sorted(p.name for p in out.iterdir())
    conditions = ("control", "sigmoid", "squared", "sinusoidal")
    expected = ["ancestor.json", "history",
                *sorted([f"{c}.json" for c in conditions]
                        + [f"{c}-r{r}.json" for c in conditions for r in range(1, 6)])]
    assert names == sorted(expected)
    assert len(list((out / "history").iterdir())) == 21
    ancestor = load_population(out / "ancestor.json")
    assert (ancestor.meta["seed"], ancestor.meta["generations"], ancestor.meta["from"]) == (
        experiment_module.ANCESTOR_SEED, 3, "random")
    for c in conditions:
        replicates = [load_population(out / f"{c}-r{r}.json") for r in range(1, 6)]
        seeds = [p.meta["seed"] for p in replicates]
        assert seeds == list(experiment_module.DESCENDANT_SEEDS[c])
        assert all(p.meta["from"] == "ancestor.json" and p.meta["generations"] == 2 for p in replicates)
        best = [p.meta["fitness"][0] for p in replicates]
        solution = load_population(out / f"{c}.json")
        assert solution.meta["fitness"][0] == min(best)
        winner = replicates[solution.meta["replicate"] - 1]
        assert solution.genomes == winner.genomes
        assert solution.meta["condition"]["interference"] == experiment_module.CONDITIONS[c].interference
        assert result.solutions[c]["check"]["far"].shape == (12,)
    assert any(line.startswith("total:") for line in lines)
    assert not (out / ".work").exists()
    assert set(result.seconds) >= {"ancestor", "total"}


def test_reproduce_quick_needs_out(capsys):
    one_line_error(capsys, ["reproduce", "--quick"], "--out")


def test_job_queue_api_runs_stops_and_resumes_a_spec(tmp_path):
    from types import SimpleNamespace

    from selfcause.evolution.evolve import checkpoint_generation, has_checkpoint
    from selfcause.queue.worker import run_job_evolution

    spec = SimpleNamespace(interference="none", lam=0.0, duration=2.0, generations=30, seed=4,
                           population_size=10, mutation=None, start="random")
    out = tmp_path / "job"
    assert not has_checkpoint(out)

    class Stop(Exception):
        pass

    def hook(stats, state):
        if stats.generation == 23:
            raise Stop

    with pytest.raises(Stop):
        run_job_evolution(spec, out, hook=hook, checkpoint_every=10)
    assert has_checkpoint(out)
    assert checkpoint_generation(out) == 20
    result = run_job_evolution(spec, out, resume=True)
    assert result.completed
    assert [s.generation for s in result.history] == list(range(1, 31))
    evolve(EvolveConfig(**SMALL), tmp_path / "straight")
    assert same_outputs(out, tmp_path / "straight")


def test_evolve_dir_resume_generations_extends_a_finished_run_from_its_folder_alone(tmp_path, capsys):
    """`selfcause evolve DIR --resume --generations N`: no other flag; the checkpoint has the settings, and
    the extended run is, byte for byte, the run that asked for N from the start."""
    straight, extended = tmp_path / "straight", tmp_path / "extended"
    assert run_cli(capsys, evolve_args(straight, generations=45))[0] == 0
    assert run_cli(capsys, evolve_args(extended, generations=20))[0] == 0
    code, out, err = run_cli(capsys, ["evolve", str(extended), "--resume", "--generations", "45"])
    assert code == 0, err
    assert "45 generations" in out
    for name in ("population.json", "best.json", "history.csv", "checkpoint.json"):
        assert read(extended, name) == read(straight, name), name
    code, _, _ = run_cli(capsys, ["evolve", str(extended), "--resume"])  # its own total: nothing to do
    assert code == 0
    assert read(extended, "population.json") == read(straight, "population.json")
    one_line_error(capsys, ["evolve", str(extended), "--resume", "--generations", "50", "--seed", "9"],
                   "--seed 4, not 9")
    one_line_error(capsys, ["evolve", str(extended), "--resume", "--generations", "30"],
                   "--generations 45, not 30")
    one_line_error(capsys, ["evolve", str(tmp_path / "fresh"), "--generations", "5"], "--interference",
                   "required for a new run")
    one_line_error(capsys, ["evolve", "--resume"], "--out")
