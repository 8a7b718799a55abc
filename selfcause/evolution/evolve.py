"""The evolution loop: one run (the microbial GA, or CMA-ES) in a run folder, checkpointed and resumable.

    >>> from selfcause.evolution.evolve import EvolveConfig, evolve
    >>> config = EvolveConfig(interference="sigmoid", lam=0.5, duration=10, generations=2000,
    ...                       seed=7, start="data/populations/ancestor.json")
    >>> result = evolve(config, "runs/sigmoid-7")              # or resume=True to continue
    >>> result.population.meta["fitness"][0], result.best.name

:func:`evolve` writes the run folder of :mod:`selfcause.evolution.run_folder`: ``checkpoint.json``
(written atomically at the start, every ``checkpoint_every`` generations, default
:data:`CHECKPOINT_EVERY`, when a hook stops the run and at the end; a run continued from it gives,
bit for bit, the files of a run never stopped), ``history.csv``, and ``population.json`` and
``best.json`` when the run completes.

The run's settings are a :class:`selfcause.evolution.runspec.RunSpec` (checked there); the paper's
experiments and :func:`reproduce`, which regenerates ``data/populations``, are
:mod:`selfcause.evolution.experiment`, and the job queue's adaptor (:func:`run_job_evolution`) is
:mod:`selfcause.queue.worker`, both above this module.
"""

from __future__ import annotations

import functools
import os
import time
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from selfcause.core.folder_lock import folder_lock
from selfcause.evolution.ga import (
    GAState,
    GenerationHook,
    GenerationStats,
    Score,
    random_state,
    state_from_population,
    step,
)
from selfcause.evolution.ga import stop_requested as _stop_requested
from selfcause.evolution.run_folder import (
    RunFolderError,
    check_same,
    checkpoint_generation,
    finish_run,
    has_checkpoint,
    make_run_folder,
    population_digest,
    prepare_run_folder,
    read_checkpoint,
    record_condition,
    rewrite_history,
    run_exists,
    write_checkpoint,
)
from selfcause.evolution.runspec import DEFAULT_POPULATION_SIZE, MUTATION, RunSpec, check_count
from selfcause.genomes.types import Genome, Population
from selfcause.model.sim import Condition, fitness_table

__all__ = [
    "CHECKPOINT_EVERY",
    "DEFAULT_POPULATION_SIZE",
    "MUTATION",
    "EvolveConfig",
    "EvolveResult",
    "RunFolderError",
    "checkpoint_generation",
    "condition_score",
    "continue_run",
    "evolve",
    "has_checkpoint",
    "read_checkpoint",
    "run_exists",
]

CHECKPOINT_EVERY = 50
"""Default generations between checkpoints (about a quarter of a second of work at T = 10)."""


# --- the run's settings ------------------------------------------------------------------


@dataclass(frozen=True)
class EvolveConfig(RunSpec):
    """Everything that fixes an evolution run (a :class:`selfcause.evolution.runspec.RunSpec`) and the name
    of its output genomes. One seed fixes a run.

    start is the path of a population file to start from (the ancestral-population protocol), or
    None for a random start. With a start file, population_size None means the file's size (and
    any other value must match it); without one it means :data:`DEFAULT_POPULATION_SIZE`.
    mutation is the σ of the mutation noise as a fraction of each gene's range. name names the
    output genomes (``NAME-0`` is the best); by default it is made from the condition and the seed.
    """

    name: str | None = None

    @property
    def run_name(self) -> str:
        if self.name is not None:
            return self.name
        return (f"{self.interference}-lam{float(self.lam):g}-T{float(self.duration):g}-seed{self.seed}"
                + ("-cmaes" if self.optimizer == "cmaes" else ""))


def _prepare(config: EvolveConfig) -> tuple[dict, Population | None]:
    """The run's record (the settings a checkpoint keeps and a resume compares) and the start population."""
    run = config.checked()
    if config.name is not None and (not isinstance(config.name, str) or not config.name.strip()):
        raise ValueError(f"name: expected a non-empty string, got {config.name!r}")
    condition, start = run.condition, run.population
    record = {
        "interference": condition.interference, "lam": condition.lam, "duration": condition.duration,
        "generations": run.generations, "seed": run.seed, "population_size": run.population_size,
        "mutation": run.mutation, "from": "random" if run.start is None else Path(run.start).name,
        "from_sha256": None if start is None else population_digest(*start.arrays()), "name": config.run_name,
    }
    if condition.psi:  # only for a custom ψ, so the records of built-in runs are unchanged
        record["psi"] = condition.psi
    if run.optimizer != "microbial":  # only for CMA-ES, so the records of GA runs are unchanged
        record["optimizer"] = run.optimizer
    return record, start


def _initial_state(record: dict, start: Population | None) -> GAState:
    if record.get("optimizer") == "cmaes":
        from selfcause.evolution.cmaes import cma_state_from_population, random_cma_state

        if start is None:
            return random_cma_state(record["seed"], record["population_size"], record["mutation"])
        return cma_state_from_population(start, record["seed"], record["mutation"])
    if start is None:
        return random_state(record["seed"], record["population_size"])
    return state_from_population(start, record["seed"])


def condition_score(condition: Condition) -> Score:
    """The paper's scoring, for :func:`selfcause.evolution.ga.step`: ``score(arrays, lights)`` is every
    member's mean fitness F over the lights, in ``condition`` (interference, λ, T)."""
    return functools.partial(_mean_fitness, condition)


def _mean_fitness(condition: Condition, arrays: tuple, lights: np.ndarray) -> np.ndarray:
    return fitness_table(arrays, lights, condition).mean(axis=1)


# --- the run loop ------------------------------------------------------------------


@dataclass(frozen=True)
class EvolveResult:
    """What :func:`evolve` did."""

    out_dir: str
    """The run folder, as given."""
    completed: bool
    """False if a hook stopped the run (a checkpoint holds where it got to)."""
    generation: int
    """Generations completed so far."""
    history: tuple[GenerationStats, ...]
    """Every generation's statistics from the start of the run (also those before a resume)."""
    population: Population | None = None
    """The final population, best first (None until the run completes)."""
    best: Genome | None = None
    seconds: float = 0.0
    """Wall time of this call."""
    record: dict = field(default_factory=dict)
    """The run's settings as the checkpoint keeps them."""


def evolve(config: EvolveConfig, out_dir: str | os.PathLike, *, resume: bool = False,
           hook: GenerationHook | None = None, checkpoint_every: int = CHECKPOINT_EVERY) -> EvolveResult:
    """Run (or with resume=True, continue) the GA of ``config`` in the folder ``out_dir``.

    Without resume the folder must not hold a run already (it is created if
    needed); with resume it must hold this run's checkpoint, made with the same
    settings. ``hook(stats, state)`` is called after every generation;
    returning False or raising :class:`selfcause.evolution.ga.StopEvolution` stops the run
    there, after writing a checkpoint, and the result has completed=False.
    Any other exception (KeyboardInterrupt included) leaves the last periodic
    checkpoint, from which a resume also continues exactly. The folder is locked
    while the run goes (:mod:`selfcause.core.folder_lock`): if another process writes
    it, :class:`selfcause.core.folder_lock.FolderInUse` names that process.
    """
    started = time.perf_counter()
    out_dir = os.fsdecode(out_dir)
    every = check_count("checkpoint_every", checkpoint_every, 1)
    record, start = _prepare(config)
    if not resume:
        prepare_run_folder(out_dir)  # created, so that it can be locked
    elif not Path(out_dir).is_dir():
        read_checkpoint(out_dir)  # raises: names the missing folder's checkpoint
    with folder_lock(out_dir):  # one writer: a second process is refused, naming this one
        if resume:
            saved, state, history = read_checkpoint(out_dir)
            check_same(out_dir, saved, {"optimizer": "microbial", **record})
            rewrite_history(out_dir, history)  # exactly the checkpoint's rows again
        else:
            state, history = _initial_state(record, start), []
            make_run_folder(out_dir, record, state)
        return _run_loop(out_dir, record, state, history, hook, every, started)


def _run_loop(out_dir: str, record: dict, state: GAState, history: list, hook, every: int,
              started: float) -> EvolveResult:
    """Step the run to ``record["generations"]``, checkpointing; finish it (population.json, best.json)."""
    score = condition_score(record_condition(record))
    generations, advance = record["generations"], _step_of(record)
    written = len(history)  # rows in history.csv

    def result(completed, population=None, best=None):
        return EvolveResult(out_dir, completed, state.generation, tuple(history), population, best,
                            time.perf_counter() - started, record)

    while state.generation < generations:
        stats = advance(state, score)
        history.append(stats)
        stop = _stop_requested(hook, stats, state)
        if stop or state.generation % every == 0 or state.generation == generations:
            written = write_checkpoint(out_dir, record, state, history, written)
        if stop and state.generation < generations:
            return result(False)
    population, best = finish_run(out_dir, record, state)
    return result(True, population, best)


def _step_of(record: dict):
    """step(state, score) of the record's optimizer: the GA's with the run's mutation, or CMA-ES's."""
    if record.get("optimizer") == "cmaes":
        from selfcause.evolution.cmaes import step as cmaes_step

        return cmaes_step
    return functools.partial(step, mutation=record["mutation"])


def continue_run(out_dir: str | os.PathLike, generations: int | None = None, *,
                 expect: dict | None = None, hook: GenerationHook | None = None,
                 checkpoint_every: int = CHECKPOINT_EVERY) -> EvolveResult:
    """Resume the run checkpointed in ``out_dir`` with its own settings, to ``generations`` in all
    (default: the run's own total; more extends it, exactly as if asked for at the start).

    Nothing but the folder is needed (the start population is the checkpoint's concern, and the
    checkpoint knows it by name and digest). ``expect`` holds settings the caller named (keys of the
    run's record: ``seed``, ``lam``, ``from``, ...): each must match the run's, as with
    :func:`evolve` (a :class:`RunFolderError` names the first that does not).
    """
    started = time.perf_counter()
    out_dir = os.fsdecode(out_dir)
    every = check_count("checkpoint_every", checkpoint_every, 1)
    if not Path(out_dir).is_dir():
        read_checkpoint(out_dir)  # raises: names the missing folder's checkpoint
    with folder_lock(out_dir):  # one writer: a second process is refused, naming this one
        saved, state, history = read_checkpoint(out_dir)
        record = dict(saved)
        if generations is not None:
            record["generations"] = check_count("generations", generations, 1)
        check_same(out_dir, saved, {**(expect or {}), "generations": record["generations"]})
        rewrite_history(out_dir, history)  # exactly the checkpoint's rows again
        return _run_loop(out_dir, record, state, history, hook, every, started)
