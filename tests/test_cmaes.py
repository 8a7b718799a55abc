"""Tests of CMA-ES beside the microbial GA (selfcause.evolution.cmaes): seeds, exact resume, the files,
refusals."""

from __future__ import annotations

import json
import os
import signal
import subprocess
import sys
import time
from pathlib import Path

import numpy as np
import pytest
from evolve_helpers import OUTPUTS, read

from selfcause import cli
from selfcause.evolution.cmaes import CMAState, cma_state_from_population, random_cma_state, step
from selfcause.evolution.evolve import EvolveConfig, RunFolderError, evolve, read_checkpoint
from selfcause.evolution.ga import genes, random_state
from selfcause.evolution.runspec import RunSpec, RunSpecError
from selfcause.genomes.files import load_genome, load_population, save_population
from selfcause.model.sim import Condition, evaluate

RUN_FILES = (*OUTPUTS, "checkpoint.json")
SMALL = dict(interference="none", lam=0.0, duration=2.0, generations=30, seed=4, population_size=10,
             optimizer="cmaes")


def evolve_args(out, *extra, generations=30, seed=4, duration="2", optimizer="cmaes"):
    return ["evolve", "--interference", "none", "--lam", "0", "--duration", duration,
            "--generations", str(generations), "--seed", str(seed), "--population-size", "10",
            "--optimizer", optimizer, "--out", str(out), *extra]


def run_cli(capsys, argv):
    code = cli.main(argv)
    captured = capsys.readouterr()
    return code, captured.out, captured.err


def one_line_error(capsys, argv, *fragments):
    code, _, err = run_cli(capsys, argv)
    assert code == 2, err
    assert err.count("\n") == 1, err
    for fragment in fragments:
        assert fragment in err, err
    return err


def all_same(a, b) -> bool:
    return all(read(a, name) == read(b, name) for name in RUN_FILES)


# --- the state holds everything: restored every generation, the run is the same to the bit -------------


def first_genes_score(arrays, lights):
    """A quick stand-in for the simulation: only genes 0-4 matter (the other 95 drift, so cma's
    per-coordinate limits come into play). The test is about the state, not the model."""
    return np.sum((genes(*arrays)[:, :5] - 1.0) ** 2, axis=1) + 0.0 * lights[0, 0]


@pytest.mark.slow  # every generation saved and restored, in five cma regimes (about 8 s)
@pytest.mark.parametrize(("size", "sigma0", "rescale", "path"), [
    (10, 0.04, None, None),
    (4, 0.04, None, None),                      # fewer candidates: cma decomposes C only every few tells
    (10, 0.5, None, "sigma_vec"),               # steps above a third of the range: cma caps each coordinate
    (10, 0.04, [1.0001, 1e12], "sigma_vec"),    # cma moves C's coordinate scales into its scaling
    (10, 0.04, [1e8, 1.0001], "coordinates"),   # cma re-parametrises along C's eigenbasis
])
def test_a_state_restored_from_its_json_every_generation_runs_the_same_bits(size, sigma0, rescale, path):
    straight, restored = random_cma_state(3, size, sigma0), random_cma_state(3, size, sigma0)
    for generation in range(30):
        restored = CMAState.from_json_dict(json.loads(json.dumps(restored.to_json_dict())))
        limits = rescale if rescale and generation == 15 else [1e8, 1e12]  # cma's, or crossed in this ask
        for state in (straight, restored):
            state.engine.opts["conditioncov_alleviate"] = limits
        assert step(straight, first_genes_score) == step(restored, first_genes_score), generation
        assert json.dumps(straight.to_json_dict()) == json.dumps(restored.to_json_dict()), generation
    if path is not None:
        assert straight.to_json_dict()[path] is not None  # the case did take that path


# --- seeds ------------------------------------------------------------------------------------


def test_same_seed_same_files_other_seed_other_files(tmp_path, capsys):
    for name, seed in (("a", 4), ("b", 4), ("c", 5)):
        code, _, err = run_cli(capsys, evolve_args(tmp_path / name, seed=seed))
        assert code == 0, err
    assert all_same(tmp_path / "a", tmp_path / "b")
    assert all(read(tmp_path / "a", n) != read(tmp_path / "c", n) for n in RUN_FILES)


def test_numpys_global_generator_is_neither_used_nor_changed(tmp_path):
    for name, global_seed in (("a", 1), ("b", 2)):
        np.random.seed(global_seed)  # noqa: NPY002 - the legacy global generator is what is tested
        before = np.random.get_state()  # noqa: NPY002
        evolve(EvolveConfig(**SMALL), tmp_path / name)
        after = np.random.get_state()  # noqa: NPY002
        assert all(np.array_equal(x, y) for x, y in zip(before, after, strict=True))
    assert all_same(tmp_path / "a", tmp_path / "b")


@pytest.mark.slow  # two CMA-ES runs in subprocesses
def test_the_bits_do_not_depend_on_the_blas_thread_count(tmp_path):
    """OpenBLAS rounds differently with 2 threads than with 1 (measured): each run uses one."""
    for threads in ("1", "2"):
        env = {**os.environ, "OPENBLAS_NUM_THREADS": threads, "NUMBA_NUM_THREADS": "1"}
        argv = ["evolve", "--interference", "none", "--lam", "0", "--duration", "1", "--generations", "20",
                "--seed", "4", "--optimizer", "cmaes", "--out", str(tmp_path / threads)]  # P = 50
        done = subprocess.run([sys.executable, "-m", "selfcause.cli", *argv], capture_output=True, text=True,
                              env=env, timeout=300)
        assert done.returncode == 0, done.stderr
    assert all_same(tmp_path / "1", tmp_path / "2")


# --- exact resume --------------------------------------------------------------------------------


def test_stopped_at_half_and_crashed_between_checkpoints_then_resumed_equals_the_straight_run(tmp_path):
    config = EvolveConfig(**SMALL)
    evolve(config, tmp_path / "straight", checkpoint_every=4)
    stopped = evolve(config, tmp_path / "stopped", checkpoint_every=4,
                     hook=lambda stats, state: stats.generation != 15)
    assert not stopped.completed
    assert read_checkpoint(tmp_path / "stopped")[1].generation == 15

    def crash(stats, state):
        if stats.generation == 23:
            raise RuntimeError("power cut")

    with pytest.raises(RuntimeError):
        evolve(config, tmp_path / "stopped", resume=True, hook=crash, checkpoint_every=4)
    assert read_checkpoint(tmp_path / "stopped")[1].generation == 20  # the last checkpoint before 23
    done = evolve(config, tmp_path / "stopped", resume=True, checkpoint_every=4)
    assert done.completed
    assert [s.generation for s in done.history] == list(range(1, 31))
    assert all_same(tmp_path / "straight", tmp_path / "stopped")


@pytest.mark.slow  # two runs in subprocesses, one killed on the way
def test_sigkill_mid_run_then_resume_gives_the_files_of_an_uninterrupted_run(tmp_path):
    argv = evolve_args(tmp_path / "killed", "--checkpoint-every", "10", generations=250, seed=8, duration="1")
    command = [sys.executable, "-m", "selfcause.cli", *argv]
    process = subprocess.Popen(command, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
    checkpoint = tmp_path / "killed" / "checkpoint.json"
    generation, deadline = 0, time.monotonic() + 120
    try:
        while time.monotonic() < deadline and process.poll() is None and generation < 40:
            try:
                generation = json.loads(checkpoint.read_bytes())["state"]["generation"]
            except (OSError, ValueError):
                generation = 0
            time.sleep(0.005)
        process.send_signal(signal.SIGKILL)
    finally:
        process.wait(timeout=30)
    assert process.returncode == -signal.SIGKILL, "the run ended before it could be killed"
    assert 40 <= read_checkpoint(tmp_path / "killed")[1].generation < 250
    resumed = subprocess.run([*command, "--resume"], capture_output=True, text=True)
    assert resumed.returncode == 0, resumed.stderr
    straight = [sys.executable, "-m", "selfcause.cli",
                *evolve_args(tmp_path / "straight", generations=250, seed=8, duration="1")]
    assert subprocess.run(straight, capture_output=True).returncode == 0
    assert all_same(tmp_path / "straight", tmp_path / "killed")


def test_resume_with_more_generations_extends_a_run_to_the_files_of_a_longer_run(tmp_path, capsys):
    straight, extended = tmp_path / "straight", tmp_path / "extended"
    assert run_cli(capsys, evolve_args(straight, generations=30))[0] == 0
    assert run_cli(capsys, evolve_args(extended, generations=20))[0] == 0
    code, _, err = run_cli(capsys, ["evolve", str(extended), "--resume", "--generations", "30"])
    assert code == 0, err
    assert all_same(straight, extended)


def test_the_checkpoint_does_not_grow_with_the_run(tmp_path):
    sizes = []
    for generations in (5, 60):
        evolve(EvolveConfig(**{**SMALL, "generations": generations}), tmp_path / str(generations))
        sizes.append(len(read(tmp_path / str(generations), "checkpoint.json")))
    assert abs(sizes[1] - sizes[0]) < 0.05 * sizes[0], sizes  # only the digits of its numbers change


# --- the files --------------------------------------------------------------------------------------


def test_the_population_is_the_mean_and_the_last_generations_best_sorted_on_the_clock(tmp_path):
    result = evolve(EvolveConfig(**SMALL), tmp_path / "run")
    _, state, _ = read_checkpoint(tmp_path / "run")
    population = load_population(tmp_path / "run" / "population.json")
    members = {tuple(v) for v in genes(*population.arrays())}
    assert members == {tuple(state.mean_genes()), *map(tuple, state.elite)}
    assert len(population) == 10
    fitness = population.meta["fitness"]
    assert fitness == sorted(fitness)
    clock = evaluate(population, "clock", Condition("none", 0.0, 2.0))
    np.testing.assert_allclose(clock, fitness, rtol=1e-12)
    assert population.meta["optimizer"] == "cmaes"
    best = load_genome(tmp_path / "run" / "best.json")
    assert best.name == "none-lam0-T2-seed4-cmaes-0" == result.best.name
    np.testing.assert_array_equal(best.weights, population[0].weights)
    lines = read(tmp_path / "run", "history.csv").decode().splitlines()
    assert lines[0] == "generation,best,median,mean,diversity,phi"
    assert len(lines) == 31


def test_only_cmaes_runs_record_their_optimizer(tmp_path):
    evolve(EvolveConfig(**{**SMALL, "optimizer": "microbial"}), tmp_path / "ga")
    evolve(EvolveConfig(**SMALL), tmp_path / "cma")
    ga, cma = (json.loads(read(tmp_path / name, "checkpoint.json")) for name in ("ga", "cma"))
    assert "optimizer" not in ga["config"]
    assert "optimizer" not in load_population(tmp_path / "ga" / "population.json").meta
    assert cma["config"]["optimizer"] == "cmaes"
    assert cma["state"]["cma"] == "4.5.0"


def test_a_start_population_gives_the_mean_its_best_member(tmp_path):
    start = random_state(3, 12).population()
    state = cma_state_from_population(start, seed=1)
    np.testing.assert_allclose(state.mean_genes(), genes(*start.arrays())[0], rtol=0, atol=1e-12)
    assert state.size == 12
    assert random_cma_state(3, 12).mean_genes() == pytest.approx(genes(*start.arrays())[0], abs=1e-12)


def test_the_running_best_a_job_shows_is_the_best_member_on_the_generations_lights():
    from selfcause.evolution.evolve import condition_score
    from selfcause.model.lights import square_lights
    from selfcause.queue.worker import current_best

    spec = RunSpec("none", 0.0, 2.0, optimizer="cmaes")
    state = random_cma_state(2, 10)
    score = condition_score(spec.condition())
    stats = step(state, score)
    best = current_best(spec, state, stats)
    fitness = score(state.arrays(), square_lights(stats.phi))
    assert best["generation"] == 1
    assert best["fitness"] == fitness.min()
    k = int(fitness.argmin())
    np.testing.assert_array_equal(best["genome"]["weights"], state.weights[k])


# --- a real optimisation ---------------------------------------------------------------------------


@pytest.mark.parametrize("seed", [1, 2, 3])
def test_forty_generations_from_random_improve_on_the_start(tmp_path, seed):
    """At T = 5, P = 50: the run's best on the clock lights beats its start genome and the best of the
    GA's whole random start of that seed (measured over seeds 1-8: 7.46 vs 9.41 and 8.45, and so on)."""
    result = evolve(EvolveConfig("none", 0.0, 5.0, generations=40, seed=seed, optimizer="cmaes"), tmp_path)
    start = evaluate(random_state(seed, 50).arrays(), "clock", Condition("none", 0.0, 5.0))
    end = result.population.meta["fitness"][0]
    assert end < start[0]
    assert end < start.min()


# --- refusals -------------------------------------------------------------------------------------------


def test_a_resume_with_the_other_optimizer_is_refused_in_one_line(tmp_path, capsys):
    assert run_cli(capsys, evolve_args(tmp_path / "ga", generations=5, optimizer="microbial"))[0] == 0
    assert run_cli(capsys, evolve_args(tmp_path / "cma", generations=5))[0] == 0
    one_line_error(capsys, evolve_args(tmp_path / "ga", "--resume", generations=5),
                   "--optimizer 'microbial', not 'cmaes'")
    one_line_error(capsys, evolve_args(tmp_path / "cma", "--resume", generations=5, optimizer="microbial"),
                   "--optimizer 'cmaes', not 'microbial'")
    before = read(tmp_path / "cma", "checkpoint.json")
    with pytest.raises(RunFolderError, match="--optimizer 'cmaes', not 'microbial'"):
        evolve(EvolveConfig(**{**SMALL, "generations": 5, "optimizer": "microbial"}), tmp_path / "cma",
               resume=True)
    assert read(tmp_path / "cma", "checkpoint.json") == before


def _damage_c(state):
    state["C"] = state["C"][:-1]


def _damage_d(state):
    state["D"][3] = float("nan")


def _damage_version(state):
    state["cma"] = "3.0.0"


def _damage_missing(state):
    del state["ps"]


@pytest.mark.parametrize(("damage", "fragment"), [
    (_damage_c, "C: expected shape (100, 100), got (99, 100)"),
    (_damage_d, "D: holds non-finite values"),
    (_damage_version, "written by cma 3.0.0, this is cma 4.5.0"),
    (_damage_missing, "'ps'"),
])
def test_a_damaged_checkpoint_is_refused_in_one_line_and_left_as_it_is(tmp_path, capsys, damage, fragment):
    out = tmp_path / "run"
    evolve(EvolveConfig(**SMALL), out, hook=lambda stats, state: stats.generation < 10)
    checkpoint = json.loads(read(out, "checkpoint.json"))
    damage(checkpoint["state"])
    (out / "checkpoint.json").write_text(json.dumps(checkpoint))  # NaN as JSON's NaN token
    files = {name: read(out, name) for name in ("checkpoint.json", "history.csv")}
    one_line_error(capsys, ["evolve", str(out), "--resume"], "damaged checkpoint", fragment)
    assert {name: read(out, name) for name in files} == files


@pytest.mark.parametrize("argv", [
    ["evolve", "--interference", "none", "--lam", "0", "--duration", "2", "--generations", "3", "--seed", "1",
     "--optimizer", "cmaess", "--out", "{out}"],
    ["sweep", "--interference", "none", "--lam", "0", "--duration", "2", "--generations", "3", "--seeds", "1",
     "--optimizer", "GA", "--out", "{out}"],
    ["jobs", "submit", "--interference", "none", "--lam", "0", "--duration", "2", "--generations", "3",
     "--seed", "1", "--optimizer", "", "--home", "{out}"],
])
def test_bad_optimizer_values_are_refused_in_one_line(tmp_path, capsys, argv):
    out = tmp_path / "out"
    one_line_error(capsys, [a.format(out=out) for a in argv], "--optimizer", "invalid choice")
    assert not out.exists()


def test_the_library_refuses_an_unknown_optimizer_and_too_few_candidates(tmp_path):
    with pytest.raises(RunSpecError, match="unknown optimizer 'ga'; choose microbial or cmaes") as caught:
        RunSpec(optimizer="ga").checked()
    assert caught.value.field == "optimizer"
    with pytest.raises(RunSpecError, match="got 2; CMA-ES needs at least 4"):
        RunSpec(population_size=2, optimizer="cmaes").checked()
    small = tmp_path / "two.json"
    save_population(small, random_state(1, 2).population())
    with pytest.raises(RunSpecError, match="holds 2 genomes; CMA-ES needs at least 4"):
        RunSpec(start=small, optimizer="cmaes").checked()
    RunSpec(population_size=2).checked()  # the GA takes two
    assert not Path(tmp_path / "run").exists()
