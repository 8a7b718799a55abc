"""Evolution runs on disk (checkpoints, resume, output files) and the paper's experiments.

    >>> from selfcause.evolve import EvolveConfig, evolve
    >>> config = EvolveConfig(interference="sigmoid", lam=0.5, duration=10, generations=2000,
    ...                       seed=7, start="data/populations/ancestor.json")
    >>> result = evolve(config, "runs/sigmoid-7")              # or resume=True to continue
    >>> result.population.meta["fitness"][0], result.best.name

A run folder holds (see :func:`evolve`):

* ``checkpoint.json`` (``selfcause.checkpoint/2``): the run's settings and the GA
  state (population arrays as JSON floats, which read back exactly, the
  generator's ``bit_generator.state`` and the generation count), so its size
  does not grow with the run. Written atomically at the start, every
  ``checkpoint_every`` generations (default :data:`CHECKPOINT_EVERY`), when a
  hook stops the run and at the end. A run continued from it gives, bit for
  bit, the files of a run never stopped. ``selfcause.checkpoint/1`` files
  (the whole history inside) still resume.
* ``history.csv``: one row per generation (:data:`selfcause.ga.HISTORY_FIELDS`).
  Each checkpoint first appends (and syncs) the rows since the last one, then
  names their count, so the cost of a generation does not grow with the run and
  the file also shows a run in progress. A resume reads the checkpoint's rows
  from it and cuts off any written after that checkpoint.
* ``population.json`` (``selfcause.population/1``) and ``best.json``, written
  when the run completes: the final population sorted best-first by the mean
  fitness on the 12 clock lights in the run's own condition and duration, and
  its first member. These files hold no wall-clock times.

:func:`reproduce` regenerates ``data/populations`` (see that folder's README).
"""

from __future__ import annotations

import csv
import hashlib
import io
import json
import os
import shutil
import time
from collections.abc import Callable
from dataclasses import dataclass, field
from typing import Any

import numpy as np

from .ga import (
    HISTORY_FIELDS,
    MUTATION,
    GAState,
    GenerationHook,
    GenerationStats,
    StopEvolution,
    check_mutation,
    check_population_size,
    random_state,
    state_from_population,
    step,
)
from .genome import Genome, Population, _write_atomic, load_population, save_genome, save_population
from .sim import Condition, evaluate, simulate

__all__ = [
    "CHECKPOINT_EVERY",
    "DEFAULT_POPULATION_SIZE",
    "EvolveConfig",
    "EvolveResult",
    "RunFolderError",
    "evolve",
    "read_checkpoint",
    "run_exists",
    "has_checkpoint",
    "checkpoint_generation",
    "run_job_evolution",
    "phototaxis_check",
    "Experiment",
    "ANCESTOR",
    "CONDITIONS",
    "DESCENDANT_SEEDS",
    "DESCENDANT_GENERATIONS",
    "QUICK_GENERATIONS",
    "reproduce",
]

CHECKPOINT_FORMAT = "selfcause.checkpoint/2"
"""The checkpoint written now: settings and GA state; the history lives in history.csv."""
OLD_CHECKPOINT_FORMAT = "selfcause.checkpoint/1"
"""The checkpoint of earlier versions (the whole history inside), still read for a resume."""
CHECKPOINT_EVERY = 50
"""Default generations between checkpoints (about a quarter of a second of work at T = 10)."""
DEFAULT_POPULATION_SIZE = 50
"""P of the paper."""

CHECKPOINT_FILE = "checkpoint.json"
HISTORY_FILE = "history.csv"
POPULATION_FILE = "population.json"
BEST_FILE = "best.json"
RUN_FILES = (CHECKPOINT_FILE, HISTORY_FILE, POPULATION_FILE, BEST_FILE)


class RunFolderError(ValueError):
    """A run folder cannot be used as asked: it holds another run, or none to resume, or a bad checkpoint."""


# --- the run's settings ------------------------------------------------------------------


@dataclass(frozen=True)
class EvolveConfig:
    """Everything that fixes an evolution run. One seed fixes a run.

    start is the path of a population file to start from (the
    ancestral-population protocol), or None for a random start. With a start
    file, population_size None means the file's size (and any other value must
    match it); without one it means :data:`DEFAULT_POPULATION_SIZE`. mutation
    is the σ of the mutation noise as a fraction of each gene's range. name
    names the output genomes (``NAME-0`` is the best); by default it is made
    from the condition and the seed.
    """

    interference: str = "none"
    lam: float = 0.0
    duration: float = 10.0
    generations: int = 100
    seed: int = 0
    population_size: int | None = None
    mutation: float = MUTATION
    start: str | os.PathLike | None = None
    name: str | None = None
    psi: str = ""
    """The expression of ψ(m) when interference is 'custom' (recorded as "psi" in every file)."""

    def condition(self) -> Condition:
        """The checked Condition the population is scored in."""
        return Condition(self.interference, self.lam, self.duration, psi=self.psi)

    @property
    def run_name(self) -> str:
        if self.name is not None:
            return self.name
        return f"{self.interference}-lam{float(self.lam):g}-T{float(self.duration):g}-seed{self.seed}"


def _count(name: str, value: Any, minimum: int) -> int:
    if isinstance(value, bool) or not isinstance(value, (int, np.integer)) or value < minimum:
        raise ValueError(f"{name}: expected an integer >= {minimum}, got {value!r}")
    return int(value)


def population_digest(tau: np.ndarray, bias: np.ndarray, weights: np.ndarray) -> str:
    """SHA-256 of a population's arrays (little-endian float64, τ then β then ω): what a run records
    of its start population, so a census can find a run's ancestor by content."""
    h = hashlib.sha256()
    for array in (tau, bias, weights):
        h.update(np.ascontiguousarray(array, dtype="<f8").tobytes())
    return h.hexdigest()


def _prepare(config: EvolveConfig) -> tuple[dict, Population | None]:
    """The run's record (the settings a checkpoint keeps and a resume compares) and the start population."""
    condition = config.condition()
    generations = _count("generations", config.generations, 1)
    seed = _count("seed", config.seed, 0)
    mutation = check_mutation(config.mutation)
    if config.name is not None and (not isinstance(config.name, str) or not config.name.strip()):
        raise ValueError(f"name: expected a non-empty string, got {config.name!r}")
    start = None
    if config.start is None:
        size = DEFAULT_POPULATION_SIZE if config.population_size is None else config.population_size
        size = check_population_size(size)
        source, digest = "random", None
    else:
        start = load_population(config.start)
        source = os.path.basename(os.fsdecode(config.start))
        if config.population_size is not None and check_population_size(config.population_size) != len(start):
            raise ValueError(f"population size: {config.population_size} does not match the "
                             f"{len(start)} members of {os.fsdecode(config.start)}")
        try:
            size = check_population_size(len(start))
        except ValueError:
            raise ValueError(f"{os.fsdecode(config.start)}: has {len(start)} members; "
                             f"the GA pairs members, so it needs an even number") from None
        digest = population_digest(*start.arrays())
    record = {
        "interference": condition.interference, "lam": condition.lam, "duration": condition.duration,
        "generations": generations, "seed": seed, "population_size": size, "mutation": mutation,
        "from": source, "from_sha256": digest, "name": config.run_name,
    }
    if condition.psi:  # only for a custom ψ, so the records of built-in runs are unchanged
        record["psi"] = condition.psi
    return record, start


def _record_condition(record: dict) -> Condition:
    """The Condition a run's record describes (a custom ψ by its expression)."""
    return Condition(record["interference"], record["lam"], record["duration"], psi=record.get("psi", ""))


def _initial_state(record: dict, start: Population | None) -> GAState:
    if start is None:
        return random_state(record["seed"], record["population_size"])
    return state_from_population(start, record["seed"])


# --- checkpoints ----------------------------------------------------------------------


def run_exists(out_dir: str | os.PathLike) -> bool:
    """True if ``out_dir`` holds (part of) a run: a checkpoint, history or population file."""
    return any(os.path.exists(os.path.join(out_dir, name)) for name in RUN_FILES)


def _dumps(value: Any) -> bytes:
    return (json.dumps(value, allow_nan=False, separators=(",", ":")) + "\n").encode("utf-8")


def _write_checkpoint(out_dir: str, record: dict, state: GAState, history: list[GenerationStats],
                      written: int) -> int:
    """Append history[written:] to history.csv (synced), then atomically write the checkpoint that
    counts those rows; returns the rows now in the file. A crash in between leaves rows the
    checkpoint does not count, which a resume cuts off."""
    rows = history[written:]
    if rows:
        with open(os.path.join(out_dir, HISTORY_FILE), "ab") as fh:
            fh.write(_history_lines(rows))
            fh.flush()
            os.fsync(fh.fileno())
    checkpoint = {"format": CHECKPOINT_FORMAT, "config": record, "state": state.to_json_dict(),
                  "history_rows": len(history)}
    _write_atomic(os.path.join(out_dir, CHECKPOINT_FILE), _dumps(checkpoint))
    return len(history)


def _read_history(out_dir: str, rows: int) -> list[GenerationStats]:
    """The first ``rows`` rows of history.csv (what a checkpoint counts); rows after them are ignored."""
    path = os.path.join(out_dir, HISTORY_FILE)
    try:
        with open(path, "rb") as fh:
            lines = fh.read().split(b"\n")
    except OSError as exc:
        raise RunFolderError(f"{path}: cannot read the run's history ({exc.strerror or exc})") from None
    header = ",".join(HISTORY_FIELDS).encode()
    if lines[0] != header:
        raise RunFolderError(f"{path}: not a selfcause history (its first line is not {header.decode()})")
    complete = len(lines) - 2  # the header, and what follows the last newline
    if complete < rows:
        raise RunFolderError(f"{path}: damaged history ({max(complete, 0)} generations for a checkpoint "
                             f"at generation {rows})")
    history = []
    try:
        for number, line in enumerate(lines[1:rows + 1], start=1):
            cells = line.decode("ascii").split(",")
            stats = GenerationStats(int(cells[0]), *map(float, cells[1:]))
            if stats.generation != number or len(cells) != len(HISTORY_FIELDS):
                raise ValueError(f"row {number} is {line.decode('ascii', 'replace')!r}")
            history.append(stats)
    except (ValueError, TypeError) as exc:
        raise RunFolderError(f"{path}: damaged history ({exc})") from None
    return history


def read_checkpoint(out_dir: str | os.PathLike) -> tuple[dict, GAState, list[GenerationStats]]:
    """(the run's record of settings, its GA state, its history so far) from ``out_dir``'s checkpoint
    (and, for a ``selfcause.checkpoint/2`` file, the history.csv rows it counts)."""
    out_dir = os.fsdecode(out_dir)
    path = os.path.join(out_dir, CHECKPOINT_FILE)
    try:
        with open(path, "rb") as fh:
            data = json.loads(fh.read())
    except FileNotFoundError:
        raise RunFolderError(f"{out_dir}: no {CHECKPOINT_FILE} to resume from") from None
    except (OSError, ValueError) as exc:
        raise RunFolderError(f"{path}: cannot read the checkpoint ({exc})") from None
    if not isinstance(data, dict) or data.get("format") not in (CHECKPOINT_FORMAT, OLD_CHECKPOINT_FORMAT):
        raise RunFolderError(f"{path}: not a {CHECKPOINT_FORMAT} file")
    try:
        record = dict(data["config"])
        state = GAState.from_json_dict(data["state"])
        if data["format"] == OLD_CHECKPOINT_FORMAT:
            history = [GenerationStats(int(r[0]), *map(float, r[1:])) for r in data["history"]]
        else:
            rows = data["history_rows"]
            if isinstance(rows, bool) or not isinstance(rows, int) or rows != state.generation:
                raise ValueError(f"history_rows {rows!r} for generation {state.generation}")
    except (KeyError, TypeError, ValueError) as exc:
        raise RunFolderError(f"{path}: damaged checkpoint ({exc})") from None
    if data["format"] == CHECKPOINT_FORMAT:
        history = _read_history(out_dir, rows)
    if len(history) != state.generation:
        raise RunFolderError(f"{path}: damaged checkpoint (history of {len(history)} generations "
                             f"for generation {state.generation})")
    return record, state, history


_FLAG_OF = {"interference": "--interference", "lam": "--lam", "duration": "--duration",
            "generations": "--generations", "seed": "--seed", "population_size": "--population-size",
            "mutation": "--mutation", "from": "--from", "from_sha256": "--from (contents)", "name": "name",
            "psi": "--psi"}


def _check_same(out_dir: str, saved: dict, record: dict) -> None:
    """Refuse to resume with other settings; more generations than before extend the run.

    Extending is exact: a generation does not depend on how many follow it, so a run of 200
    continued to 300 writes the very files of a run of 300 (the checkpoint records the new total).
    """
    for key in record:
        if key == "generations" and isinstance(saved.get(key), int) and record[key] >= saved[key]:
            continue
        if key == "generations" and isinstance(saved.get(key), int):
            raise RunFolderError(
                f"{out_dir}: the checkpoint's run has --generations {saved[key]}, not {record[key]}; "
                f"resume with --generations {saved[key]}, or more to extend it")
        if saved.get(key) != record[key]:
            raise RunFolderError(
                f"{out_dir}: the checkpoint's run has {_FLAG_OF.get(key, key)} {_show(saved.get(key))}, "
                f"not {_show(record[key])}; resume with the settings of the original run")


def _show(value: Any) -> str:
    if isinstance(value, str) and len(value) == 64:  # a digest
        return value[:12] + "..."
    return repr(value) if isinstance(value, str) else f"{value}"


# --- output files -------------------------------------------------------------------


def _history_csv(history: list[GenerationStats]) -> bytes:
    return _history_header() + _history_lines(history)


def _history_header() -> bytes:
    buffer = io.StringIO()
    csv.writer(buffer, lineterminator="\n").writerow(HISTORY_FIELDS)
    return buffer.getvalue().encode("utf-8")


def _history_lines(history: list[GenerationStats]) -> bytes:
    """history.csv's rows for these generations (exactly the bytes the whole-file writer gave)."""
    buffer = io.StringIO()
    writer = csv.writer(buffer, lineterminator="\n")
    for s in history:
        writer.writerow([s.generation] + [repr(float(v)) for v in s[1:]])
    return buffer.getvalue().encode("utf-8")


def _provenance(record: dict) -> dict:
    return {
        "condition": _record_condition(record).record(),
        "seed": record["seed"],
        "generations": record["generations"],
        "mutation": record["mutation"],
        "population_size": record["population_size"],
        "from": record["from"],
    }


def _finish(out_dir: str, record: dict, state: GAState) -> tuple[Population, Genome]:
    """Sort the final population by clock fitness and write population.json and best.json."""
    condition = _record_condition(record)
    fitness = evaluate(state.arrays(), "clock", condition)
    order = np.argsort(fitness, kind="stable")
    name = record["name"]
    meta = {"name": name, **_provenance(record), "fitness_lights": "clock",
            "fitness": [float(f) for f in fitness[order]]}
    population = Population.from_arrays(state.tau[order], state.bias[order], state.weights[order],
                                        meta=meta, names=[f"{name}-{i}" for i in range(len(order))])
    best = Genome.from_arrays(population[0].tau, population[0].bias, population[0].weights,
                              name=f"{name}-0",
                              meta={"provenance": {**_provenance(record), "rank": 0},
                                    "fitness_lights": "clock", "fitness": float(fitness[order[0]])})
    save_population(os.path.join(out_dir, POPULATION_FILE), population)
    save_genome(os.path.join(out_dir, BEST_FILE), best)
    return population, best


# --- the run loop ------------------------------------------------------------------


@dataclass(frozen=True)
class EvolveResult:
    """What :func:`evolve` did."""

    out_dir: str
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
    returning False or raising :class:`selfcause.ga.StopEvolution` stops the run
    there, after writing a checkpoint, and the result has completed=False.
    Any other exception (KeyboardInterrupt included) leaves the last periodic
    checkpoint, from which a resume also continues exactly.
    """
    started = time.perf_counter()
    out_dir = os.fsdecode(out_dir)
    every = _count("checkpoint_every", checkpoint_every, 1)
    record, start = _prepare(config)
    if resume:
        saved, state, history = read_checkpoint(out_dir)
        _check_same(out_dir, saved, record)
        # history.csv is exactly the checkpoint's rows again: an old-format run's history moves out of
        # its checkpoint, and rows a crash left after the last checkpoint go.
        _write_atomic(os.path.join(out_dir, HISTORY_FILE), _history_csv(history))
    else:
        if run_exists(out_dir):
            raise RunFolderError(f"{out_dir}: holds a run already; continue it with --resume "
                                 f"or choose another --out")
        if os.path.exists(out_dir) and not os.path.isdir(out_dir):
            raise RunFolderError(f"{out_dir}: exists and is not a folder")
        try:
            os.makedirs(out_dir, exist_ok=True)
        except OSError as exc:
            raise RunFolderError(f"{out_dir}: cannot create the folder ({exc.strerror or exc})") from None
        state, history = _initial_state(record, start), []
        _write_atomic(os.path.join(out_dir, HISTORY_FILE), _history_header())
        _write_checkpoint(out_dir, record, state, history, 0)
    condition = _record_condition(record)
    generations, mutation = record["generations"], record["mutation"]
    written = len(history)  # rows in history.csv

    def result(completed, population=None, best=None):
        return EvolveResult(out_dir, completed, state.generation, tuple(history), population, best,
                            time.perf_counter() - started, record)

    while state.generation < generations:
        stats = step(state, condition, mutation)
        history.append(stats)
        stop = False
        if hook is not None:
            try:
                stop = hook(stats, state) is False
            except StopEvolution:
                stop = True
        if stop or state.generation % every == 0 or state.generation == generations:
            written = _write_checkpoint(out_dir, record, state, history, written)
        if stop and state.generation < generations:
            return result(False)
    population, best = _finish(out_dir, record, state)
    return result(True, population, best)


def has_checkpoint(out_dir: str | os.PathLike) -> bool:
    """True if ``out_dir`` holds a checkpoint that :func:`evolve` with resume=True can continue."""
    return os.path.isfile(os.path.join(os.fsdecode(out_dir), CHECKPOINT_FILE))


def checkpoint_generation(out_dir: str | os.PathLike) -> int:
    """The generation ``out_dir``'s checkpoint holds (what a resume starts from)."""
    return read_checkpoint(out_dir)[1].generation


def run_job_evolution(spec: Any, out_dir: str | os.PathLike, *, resume: bool = False,
                      hook: GenerationHook | None = None,
                      checkpoint_every: int = CHECKPOINT_EVERY) -> EvolveResult:
    """:func:`evolve` for a job queue's spec (fields of ``selfcause.jobs.JobSpec``).

    spec.start is "random" or a population file; spec.mutation None means the default.
    """
    config = EvolveConfig(
        interference=spec.interference, lam=spec.lam, duration=spec.duration,
        generations=spec.generations, seed=spec.seed, population_size=spec.population_size,
        mutation=MUTATION if spec.mutation is None else spec.mutation,
        start=None if spec.start in (None, "random") else spec.start, psi=getattr(spec, "psi", ""))
    return evolve(config, out_dir, resume=resume, hook=hook, checkpoint_every=checkpoint_every)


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


ProgressFactory = Callable[[int, str], Any]
"""``progress(generations, label)`` -> a generation hook with ``close()``, e.g. the CLI's ProgressBar."""


def default_reproduce_dir() -> str | None:
    """The project's data/populations folder, when the package runs from a source checkout."""
    from .paths import source_checkout

    checkout = source_checkout()
    folder = None if checkout is None else os.path.join(checkout, "data", "populations")
    return folder if folder is not None and os.path.isdir(folder) else None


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
    os.makedirs(os.path.join(out_dir, "history"), exist_ok=True)
    work = os.path.join(out_dir, ".work")
    anc_generations, desc_generations = QUICK_GENERATIONS if quick else (ANCESTOR_GENERATIONS,
                                                                          DESCENDANT_GENERATIONS)
    t_total = time.perf_counter()
    seconds: dict[str, float] = {}
    files: list[str] = []

    def ship(result: EvolveResult, name: str, extra: dict, history: bool = True) -> str:
        path = os.path.join(out_dir, f"{name}.json")
        _ship(result.population, path, extra)
        if history:
            _write_atomic(os.path.join(out_dir, "history", f"{name}.csv"), _history_csv(list(result.history)))
        files.append(path)
        return path

    config = EvolveConfig(ANCESTOR.interference, ANCESTOR.lam, ANCESTOR.duration, anc_generations,
                          ANCESTOR_SEED, DEFAULT_POPULATION_SIZE, MUTATION, None, "ancestor")
    result = _run_step(config, os.path.join(work, "ancestor"), "ancestor", progress)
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
            config = EvolveConfig(experiment.interference, experiment.lam, experiment.duration,
                                  desc_generations, seed, None, MUTATION, ancestor_path, label)
            res = _run_step(config, os.path.join(work, label), label, progress)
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
        check = phototaxis_check(solution, Condition(experiment.interference, experiment.lam,
                                                     experiment.duration))
        solutions[name] = {"replicate": winner + 1, "fitness": best_fitness[winner], "check": check}
        log(f"{name}: solution from replicate {winner + 1}, clock fitness {best_fitness[winner]:.4f}; "
            f"end distance max {check['end'].max():.3f}, 50<=t<=200 max {check['far'].max():.3f}")
    shutil.rmtree(work, ignore_errors=True)
    seconds["total"] = time.perf_counter() - t_total
    log(f"total: {seconds['total']:.1f} s")
    return ReproduceResult(out_dir, tuple(files), solutions, seconds)
