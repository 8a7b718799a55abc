"""What fixes one GA run, and the one check of it.

    >>> from selfcause.evolution.runspec import RunSpec
    >>> run = RunSpec("sigmoid", 0.5, 10.0, generations=2000, seed=7,
    ...               start="data/populations/ancestor.json").checked()
    >>> run.condition, run.population_size, run.mutation, run.population

A run is its condition (interference ψ, λ, the trial duration T and, for a custom ψ, its
expression), its length in generations, its seed, its population size, the mutation σ of the GA
(CMA-ES's σ0), its start (a population file, or None for a random start) and its optimizer: the
paper's microbial GA (:mod:`selfcause.evolution.ga`) or CMA-ES (:mod:`selfcause.evolution.cmaes`).
:class:`RunSpec`
holds these and :meth:`RunSpec.checked` is their only check; what each front end adds is built on it:

* ``selfcause.evolution.evolve.EvolveConfig`` (a RunSpec and the name of its output genomes);
* ``selfcause.queue.records.JobSpec`` (a RunSpec the job queue keeps: start "random" or a file, the
  population size given, and the queue's limits :data:`MAX_GENERATIONS`, :data:`MAX_POPULATION`);
* ``selfcause.sweeps.run.SweepRun`` (a RunSpec that is one point of a sweep's grid);
* ``selfcause.evolution.experiment.reproduce``, whose runs are EvolveConfigs.

A value that does not pass raises :class:`RunSpecError` (a ValueError) naming the field, so a
front end can name it its own way (``--generations`` on the command line, ``generations`` in a
job): ``str(error)`` is the library's one line, ``error.field`` and ``error.detail`` its parts.
"""

from __future__ import annotations

import math
import numbers
import os
from dataclasses import dataclass
from typing import TYPE_CHECKING, Any, NamedTuple

import numpy as np

from selfcause.core.params import INTERFERENCE_KINDS

if TYPE_CHECKING:  # sim loads numba; it is imported when a run's condition is checked
    from selfcause.genomes.types import Population
    from selfcause.model.sim import Condition

__all__ = [
    "DEFAULT_POPULATION_SIZE",
    "MAX_GENERATIONS",
    "MAX_POPULATION",
    "MUTATION",
    "OPTIMIZERS",
    "CheckedRun",
    "RunSpec",
    "RunSpecError",
    "check_count",
    "check_mutation",
    "check_population_size",
]

DEFAULT_POPULATION_SIZE = 50
"""P of the paper: the population size of a random start when none is given."""
MUTATION = 0.04
"""Default mutation: σ of the Gaussian noise on a gene, as a fraction of the gene's range
(chosen by measurement: see :mod:`selfcause.evolution.ga`)."""
MAX_GENERATIONS = 1_000_000
"""The most generations the job queue takes in one run."""
MAX_POPULATION = 1000
"""The largest population the job queue (and ``selfcause evolve --population-size``) takes."""
CUSTOM_KIND = "custom"
OPTIMIZERS = ("microbial", "cmaes")
"""The optimizers a run can use: the paper's microbial GA (the default) and CMA-ES."""
CMAES_MIN_POPULATION = 4
"""The fewest candidates a generation CMA-ES takes (cma needs 3, and μ = P/2 of them)."""
"""The interference of a user's ψ(m), given by its expression (``psi``)."""

_LABELS = {"population_size": "population size", "start": "", "condition": ""}
"""How the library names a field in a message (the field's own name when not listed; "" for none:
the detail names the file, or is a Condition's own one-line message)."""


class RunSpecError(ValueError):
    """A run's setting that does not pass: ``field`` (a RunSpec field, or "condition" for the
    Condition's own check), ``detail`` (the message without the field's name)."""

    def __init__(self, field: str, detail: str):
        self.field, self.detail = field, detail
        label = _LABELS.get(field, field)
        super().__init__(f"{label}: {detail}" if label else detail)

    def __reduce__(self):
        return (type(self), (self.field, self.detail))


def _is_integer(value: Any) -> bool:
    return not isinstance(value, (bool, np.bool_)) and isinstance(value, (int, np.integer))


def check_count(field: str, value: Any, minimum: int, maximum: int | None = None) -> int:
    """``value`` as an int if it is an integer from ``minimum`` (to ``maximum``, when given)."""
    if not _is_integer(value) or value < minimum or (maximum is not None and value > maximum):
        wanted = f">= {minimum}" if maximum is None else f"from {minimum} to {maximum}"
        raise RunSpecError(field, f"expected an integer {wanted}, got {value!r}")
    return int(value)


def check_population_size(size: Any, maximum: int | None = None) -> int:
    """``size`` if it is an even number ≥ 2 (every member in exactly one tournament), ≤ ``maximum``."""
    if not _is_integer(size) or size < 2 or size % 2 or (maximum is not None and size > maximum):
        wanted = ">= 2" if maximum is None else f"from 2 to {maximum}"
        raise RunSpecError("population_size", f"must be an even number {wanted} (members are paired), "
                                              f"got {size}")
    return int(size)


def check_mutation(mutation: Any) -> float:
    """``mutation`` as a float if it is a finite number in (0, 1]."""
    real = isinstance(mutation, numbers.Real) and not isinstance(mutation, (bool, np.bool_))
    if not real or not math.isfinite(float(mutation)) or not 0.0 < float(mutation) <= 1.0:
        raise RunSpecError("mutation", f"must be > 0 and <= 1 (a fraction of each gene's range), "
                                       f"got {mutation}")
    return float(mutation)


class CheckedRun(NamedTuple):
    """A run's settings after :meth:`RunSpec.checked`: every value checked and in its canonical type."""

    condition: Condition
    generations: int
    seed: int
    population_size: int
    mutation: float
    start: str | None
    """The start population's path, or None for a random start."""
    population: Population | None
    """The start population (None for a random start)."""
    optimizer: str = "microbial"
    """One of :data:`OPTIMIZERS`."""


@dataclass(frozen=True)
class RunSpec:
    """Everything that fixes one GA run. One seed fixes a run.

    start is the path of a population file to start from (the ancestral-population protocol), or
    None for a random start. With a start file, population_size None means the file's size (and
    any other value must match it); without one it means :data:`DEFAULT_POPULATION_SIZE`.
    mutation is the σ of the mutation noise as a fraction of each gene's range (None: the
    default, :data:`MUTATION`; with CMA-ES, its initial step size σ0 in the same units). psi is the
    expression of ψ(m) when interference is 'custom'. optimizer is 'microbial' (the paper's GA) or
    'cmaes' (CMA-ES, :mod:`selfcause.evolution.cmaes`).
    """

    interference: str = "none"
    lam: float = 0.0
    duration: float = 10.0
    generations: int = 100
    seed: int = 0
    population_size: int | None = None
    mutation: float | None = MUTATION
    start: str | os.PathLike | None = None
    psi: str = ""
    """The expression of ψ(m) when interference is 'custom' (recorded as "psi" in every file)."""
    optimizer: str = "microbial"
    """'microbial' or 'cmaes' (recorded as "optimizer" in the files of CMA-ES runs only)."""

    def condition(self) -> Condition:
        """The checked Condition the population is scored in."""
        from selfcause.model.sim import Condition

        return Condition(self.interference, self.lam, self.duration, psi=self.psi)

    def start_file(self) -> str | None:
        """The start population's path, or None for a random start."""
        return None if self.start is None else os.fsdecode(self.start)

    def checked(self, *, max_generations: int | None = None, max_population: int | None = None,
              population: Population | None = None) -> CheckedRun:
        """Every setting checked (RunSpecError names the first that fails), the start file loaded.

        max_generations and max_population bound a run where it shares a machine (the job queue).
        population is the start file's population when the caller has read it already (a sweep
        checks many runs from one file).
        """
        if self.interference not in (*INTERFERENCE_KINDS, CUSTOM_KIND):
            raise RunSpecError("interference", f"unknown kind {self.interference!r}; choose one of "
                                               f"{', '.join(INTERFERENCE_KINDS)} or {CUSTOM_KIND}")
        try:
            condition = self.condition()
        except ValueError as exc:
            raise RunSpecError("condition", str(exc)) from None
        if self.optimizer not in OPTIMIZERS:
            raise RunSpecError("optimizer", f"unknown optimizer {self.optimizer!r}; choose "
                                            f"{' or '.join(OPTIMIZERS)}")
        generations = check_count("generations", self.generations, 1, max_generations)
        seed = check_count("seed", self.seed, 0)
        mutation = check_mutation(MUTATION if self.mutation is None else self.mutation)
        start = self.start_file()
        if start is None:
            size = DEFAULT_POPULATION_SIZE if self.population_size is None else self.population_size
            size = self._check_optimizer_size("population_size", check_population_size(size, max_population),
                                              f"got {size}")
            return CheckedRun(condition, generations, seed, size, mutation, None, None, self.optimizer)
        if self.population_size is not None:
            check_population_size(self.population_size, max_population)
        if population is None:
            from selfcause.genomes.files import load_population

            try:
                population = load_population(start)
            except ValueError as exc:
                raise RunSpecError("start", str(exc)) from None
        members = len(population)
        if self.population_size is not None and self.population_size != members:
            raise RunSpecError("start", f"{start} holds {members} genomes; population size "
                                        f"{self.population_size} does not match the {members} members")
        try:
            size = check_population_size(members, max_population)
        except RunSpecError:
            raise RunSpecError("start", f"{start}: has {members} members; the GA pairs members, so it "
                                        f"needs an even number" + ("" if max_population is None else
                                                                   f" from 2 to {max_population}")) from None
        size = self._check_optimizer_size("start", size, f"{start} holds {size} genomes")
        return CheckedRun(condition, generations, seed, size, mutation, start, population, self.optimizer)

    def _check_optimizer_size(self, field: str, size: int, got: str) -> int:
        if self.optimizer == "cmaes" and size < CMAES_MIN_POPULATION:
            raise RunSpecError(field, f"{got}; CMA-ES needs at least {CMAES_MIN_POPULATION} candidates "
                                      f"a generation")
        return size
