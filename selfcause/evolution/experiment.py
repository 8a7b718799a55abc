"""The paper's experiment protocol: its conditions, seeds and run lengths, and :func:`reproduce`.

    >>> from selfcause.evolution.experiment import CONDITIONS, reproduce
    >>> result = reproduce("data/populations")              # hours; quick=True for a smoke run
    >>> result.solutions["sigmoid"]["check"]["end"].max()

:func:`reproduce` regenerates ``data/populations`` (see that folder's README): an ancestor evolved
from random, then :data:`N_REPLICATES` replicates of each of :data:`CONDITIONS` evolved from it.
Every run is an :func:`selfcause.evolution.evolve.evolve` run; :func:`phototaxis_check` measures how close a
solution gets to, and stays near, the clock lights. The names are importable from
:mod:`selfcause.evolution.evolve` too.
"""

from __future__ import annotations

import os
import shutil
import time
from collections.abc import Callable
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np

from selfcause.evolution.evolve import EvolveConfig, EvolveResult, _prepare, evolve
from selfcause.evolution.run_folder import RunFolderError, history_csv, read_checkpoint, run_exists
from selfcause.evolution.runspec import DEFAULT_POPULATION_SIZE, MUTATION
from selfcause.genomes.files import save_population, write_atomic
from selfcause.genomes.types import Genome, Population
from selfcause.model.sim import Condition, simulate

__all__ = [
    "ANCESTOR",
    "ANCESTOR_GENERATIONS",
    "ANCESTOR_SEED",
    "CONDITIONS",
    "DESCENDANT_GENERATIONS",
    "DESCENDANT_SEEDS",
    "N_REPLICATES",
    "QUICK_GENERATIONS",
    "Experiment",
    "ReproduceResult",
    "default_reproduce_dir",
    "phototaxis_check",
    "reproduce",
]


# --- checking a solution ---------------------------------------------------------------


def phototaxis_check(genome: Genome, condition: Condition, *, settle: float = 50.0,
                     long: float = 200.0) -> dict:
    """How close ``genome`` gets to, and stays near, each of the 12 clock lights.

    Returns {"fitness": mean clock fitness at the condition's duration T,
    "end": (12,) distance at t = T, "far": (12,) the largest distance over
    settle ≤ t ≤ long}, distances from the robot's centre to the light.
    """
    short = simulate(genome, "clock", condition)
    run_long = simulate(genome, "clock", condition.with_(duration=long))
    late = run_long.t >= settle - 1e-9
    return {"fitness": short.mean_fitness, "end": short.final_distance,
            "far": run_long.distance()[:, late].max(axis=1)}


# --- the paper's experiments ------------------------------------------------------------


@dataclass(frozen=True)
class Experiment:
    """One condition of the paper: interference ψ, λ and the evolution's trial duration T."""

    interference: str
    lam: float
    duration: float

    def condition(self) -> Condition:
        return Condition(self.interference, self.lam, self.duration)

    def config(self, generations: int, seed: int, name: str, start: str | None = None) -> EvolveConfig:
        """The run of this condition: from ``start`` (None: a random start of
        :data:`DEFAULT_POPULATION_SIZE`), at the default mutation, its genomes called ``name-k``."""
        return EvolveConfig(self.interference, self.lam, self.duration, generations, seed,
                            population_size=DEFAULT_POPULATION_SIZE if start is None else None,
                            mutation=MUTATION, start=start, name=name)


ANCESTOR = Experiment("none", 0.0, 10.0)
"""Experiment 1: no interference, evolved from a random population."""
ANCESTOR_SEED = 2
"""Seed of the ancestral run: the first of 1, 2, 3, ... whose solution meets the phototaxis criteria
(seed 1 does not; 2, 3 and 4 do; see data/populations/README.md)."""
ANCESTOR_GENERATIONS = 5000

CONDITIONS = {
    "control": Experiment("none", 0.5, 10.0),
    "sigmoid": Experiment("sigmoid", 0.5, 10.0),
    "squared": Experiment("squared", 0.5, 20.0),
    "sinusoidal": Experiment("sinusoidal", 0.5, 20.0),
}
"""The descendant conditions, each evolved from the ancestral population."""
N_REPLICATES = 5
DESCENDANT_SEEDS = {name: tuple(100 * (k + 1) + r for r in range(1, N_REPLICATES + 1))
                    for k, name in enumerate(CONDITIONS)}
"""Replicate r (1..5) of the k-th condition (1 control, 2 sigmoid, 3 squared, 4 sinusoidal) has
seed 100·k + r."""
DESCENDANT_GENERATIONS = 4000
"""Generations of every descendant run: past the point of large fitness gains in every replicate
(pilot runs and the shipped histories; see data/populations/README.md)."""
QUICK_GENERATIONS = (1000, 100)
"""--quick: generations of the ancestor and of each descendant."""


@dataclass(frozen=True)
class ReproduceResult:
    """What :func:`reproduce` wrote and how long each step took."""

    out_dir: str
    files: tuple[str, ...]
    solutions: dict
    """condition -> {"replicate": r, "fitness": ..., "check": phototaxis_check(...)}."""
    seconds: dict
    """step name -> wall seconds, and "total"."""


def default_reproduce_dir() -> str | None:
    """The project's data/populations folder, when the package runs from a source checkout."""
    from selfcause.core.paths import source_checkout

    checkout = source_checkout()
    folder = None if checkout is None else checkout / "data" / "populations"
    return str(folder) if folder is not None and folder.is_dir() else None


ProgressFactory = Callable[[int, str], Any]
"""``progress(generations, label)`` -> a generation hook with ``close()``, e.g. the CLI's ProgressBar."""


def _run_step(config: EvolveConfig, work: str, label: str, progress: ProgressFactory | None) -> EvolveResult:
    """Evolve in ``work``, continuing a checkpoint of the same run, or starting afresh."""
    resume = False
    if run_exists(work):
        try:
            saved, _, _ = read_checkpoint(work)
            record, _ = _prepare(config)
            resume = saved == record
        except RunFolderError:
            resume = False
        if not resume:
            shutil.rmtree(work)
    bar = progress(config.generations, label) if progress else None
    try:
        return evolve(config, work, resume=resume, hook=bar)
    finally:
        if bar is not None:
            bar.close()


def _ship(population: Population, path: str, extra: dict) -> None:
    meta = dict(population.meta)
    meta.update(extra)
    save_population(path, Population(population.genomes, meta))


def reproduce(out_dir: str | os.PathLike, *, quick: bool = False, log: Callable[[str], None] | None = None,
              progress: ProgressFactory | None = None) -> ReproduceResult:
    """Regenerate the shipped populations into ``out_dir``, from the fixed seeds of this module.

    1. the ancestor: ψ none, λ 0, T 10, from random, seed :data:`ANCESTOR_SEED`,
       :data:`ANCESTOR_GENERATIONS` generations -> ``ancestor.json``;
    2. for each of :data:`CONDITIONS`, :data:`N_REPLICATES` replicates evolved from
       ``ancestor.json`` for :data:`DESCENDANT_GENERATIONS` generations, with
       the seeds of :data:`DESCENDANT_SEEDS` -> ``{condition}-r{1..5}.json``; the
       condition's solution is the fittest member over its replicates (mean
       clock fitness in the condition, at its T), and ``{condition}.json`` is a
       copy of that replicate, the solution first.

    Every generation's statistics go to ``history/{name}.csv``. quick uses
    :data:`QUICK_GENERATIONS` instead. The runs' checkpoints live in
    ``out_dir/.work`` while the protocol runs, so an interrupted reproduce
    continues where it stopped; the folder is removed at the end. progress, if given, makes each
    run's generation hook: ``progress(generations, label)``, closed with ``.close()`` after the run
    (``selfcause reproduce`` passes the CLI's progress bar on a terminal).
    """
    log = log or (lambda text: None)
    out_dir = os.fsdecode(out_dir)
    (Path(out_dir) / "history").mkdir(parents=True, exist_ok=True)
    work = str(Path(out_dir) / ".work")
    anc_generations, desc_generations = QUICK_GENERATIONS if quick else (ANCESTOR_GENERATIONS,
                                                                          DESCENDANT_GENERATIONS)
    t_total = time.perf_counter()
    seconds: dict[str, float] = {}
    files: list[str] = []

    def ship(result: EvolveResult, name: str, extra: dict, history: bool = True) -> str:
        path = str(Path(out_dir) / f"{name}.json")
        _ship(result.population, path, extra)
        if history:
            write_atomic(Path(out_dir) / "history" / f"{name}.csv", history_csv(list(result.history)))
        files.append(path)
        return path

    config = ANCESTOR.config(anc_generations, ANCESTOR_SEED, "ancestor")
    result = _run_step(config, str(Path(work) / "ancestor"), "ancestor", progress)
    ancestor_path = ship(result, "ancestor", {"experiment": "1 ancestor"})
    seconds["ancestor"] = result.seconds
    check = phototaxis_check(result.population[0], config.condition())
    solutions = {"ancestor": {"replicate": None, "fitness": result.population.meta["fitness"][0],
                              "check": check}}
    log(f"ancestor: {anc_generations} generations in {result.seconds:.1f} s, clock fitness "
        f"{result.population.meta['fitness'][0]:.4f}; end distance max {check['end'].max():.3f}, "
        f"50<=t<=200 max {check['far'].max():.3f}")

    for name, experiment in CONDITIONS.items():
        results = []
        for r, seed in enumerate(DESCENDANT_SEEDS[name], start=1):
            label = f"{name}-r{r}"
            config = experiment.config(desc_generations, seed, label, start=ancestor_path)
            res = _run_step(config, str(Path(work) / label), label, progress)
            seconds[label] = res.seconds
            log(f"{label}: {desc_generations} generations in {res.seconds:.1f} s, "
                f"clock fitness {res.population.meta['fitness'][0]:.4f}")
            results.append(res)
        best_fitness = [res.population.meta["fitness"][0] for res in results]
        winner = int(np.argmin(best_fitness))
        for r, res in enumerate(results, start=1):
            ship(res, f"{name}-r{r}", {"experiment": name, "replicate": r})
        ship(results[winner], name,
             {"experiment": name, "replicate": winner + 1, "solution": "genomes[0]",
              "replicate_best_fitness": best_fitness}, history=False)
        solution = results[winner].population[0]
        check = phototaxis_check(solution, experiment.condition())
        solutions[name] = {"replicate": winner + 1, "fitness": best_fitness[winner], "check": check}
        log(f"{name}: solution from replicate {winner + 1}, clock fitness {best_fitness[winner]:.4f}; "
            f"end distance max {check['end'].max():.3f}, 50<=t<=200 max {check['far'].max():.3f}")
    shutil.rmtree(work, ignore_errors=True)
    seconds["total"] = time.perf_counter() - t_total
    log(f"total: {seconds['total']:.1f} s")
    return ReproduceResult(out_dir, tuple(files), solutions, seconds)
