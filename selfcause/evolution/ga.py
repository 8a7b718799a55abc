"""The microbial genetic algorithm of Garner & Egbert (2022): an explicit state and one `step`.

    >>> from selfcause.evolution.evolve import condition_score
    >>> from selfcause.evolution.ga import random_state, step
    >>> from selfcause.model.sim import Condition
    >>> state = random_state(seed=1, size=50)
    >>> score = condition_score(Condition("none", 0.0, 10.0))   # score(arrays, lights) -> (P,) fitness
    >>> stats = step(state, score)                              # one generation, in place
    >>> stats.best, stats.median, stats.mean, stats.diversity

The GA does not simulate: ``step`` takes its scoring function, ``score((tau, bias, weights),
lights) -> fitness``, one number per member (lower is better), as evosax's ``tell`` takes the
fitness its caller computed. :func:`selfcause.evolution.evolve.condition_score` is the paper's: a member's
mean fitness F over the lights, in a condition (interference, λ, T).

One generation (README.md, "The model: the GA"):

1. draw φ ~ U[0, 2π) and score every member on ``square_lights(φ)``, the four
   lights at radius 3 and angles φ, φ + π/2, φ + π, φ + 3π/2 (with
   :func:`selfcause.evolution.evolve.condition_score`, a member's fitness is its mean F
   over the four; lower is better);
2. shuffle the members and pair them into P/2 tournaments, (order[0],
   order[1]), (order[2], order[3]), ...; the lower fitness wins, a tie goes to
   the first of the pair;
3. every loser is replaced by a mutated copy of its winner: Gaussian noise of
   standard deviation ``mutation × (hi − lo)`` on every evolvable gene, then
   clipped to the gene's bounds [lo, hi]. No recombination.

The evolvable genes, in this order (the "gene vector" of :func:`genes`):
τ_0..τ_9 in ``TAU_BOUNDS``, β_0..β_9 in ``BIAS_BOUNDS``, and the weights of rows
2..9 (row-major, ω[2][0], ω[2][1], ..., ω[9][9]) in ``WEIGHT_BOUNDS``: 100
genes. Rows 0 and 1 (the input neurons' incoming weights) stay exactly 0.

Randomness: the state owns one ``np.random.Generator(PCG64(seed))``; the
kernels never draw. The draw order is fixed, so one seed fixes a run:

* a random start (:func:`random_state`) draws τ = ``uniform(lo, hi, (P, 10))``,
  then the weights of rows 2..9 = ``uniform(lo, hi, (P, 8, 10))``; the biases are
  centre-crossing, β_i = −½ Σ_j ω[i][j] clipped to the bias bounds (no draw);
  a start from a saved population (:func:`state_from_population`) draws nothing;
* each generation draws, in order: φ = ``uniform(0, 2π)``; the tournament order
  = ``permutation(P)``; the mutation noise = ``standard_normal((P/2, 100))``,
  row k for the loser of tournament k, columns in gene-vector order.

Default mutation: :data:`MUTATION` = 0.04 of each gene's range (σ = 0.1196 for
τ, 0.4 for β and ω). Chosen by measuring, from random starts at T = 10, P = 50,
500 generations, the mean fitness on the 12 clock lights of the fittest final
member (lower is better; the target is 2.0 or better for most seeds):

========  =====  ========================================  ===========
mutation  seeds  clock fitness per seed                     ≤ 2.0
========  =====  ========================================  ===========
0.01      1-4    1.42 1.89 2.82 2.84                        2 of 4
0.02      1-4    1.24 1.53 2.30 2.88                        2 of 4
0.03      1-8    1.52 1.07 2.97 1.72 1.94 1.67 2.65 1.04    6 of 8
0.04      1-16   median 1.76, best 1.35, worst 1.99         16 of 16
0.05      1-8    1.40 1.89 2.10 1.34 2.03 2.45 2.50 1.84    4 of 8
0.06      1-8    1.66 1.83 1.91 2.00 2.08 1.83 1.19 1.71    7 of 8
0.07      1-8    2.40 1.67 1.84 2.11 1.92 1.96 1.73 1.82    6 of 8
0.10      1-4    2.16 2.40 1.88 2.92                        1 of 4
========  =====  ========================================  ===========

Per-generation statistics (:class:`GenerationStats`): best, median and mean of
that generation's fitness (on its four lights, before the tournaments), and the
population's diversity, the mean over the 100 evolvable genes of the
population's standard deviation (ddof 0) of the gene divided by the gene's
range (0 for a population of clones; about 0.29 for genes uniform over their
range), also of the population as scored, before the tournaments.
"""

from __future__ import annotations

import math
from collections.abc import Callable
from dataclasses import dataclass
from typing import Any, NamedTuple

import numpy as np

from selfcause.core.params import BIAS_BOUNDS, INPUT_NEURONS, N_NEURONS, TAU_BOUNDS, WEIGHT_BOUNDS
from selfcause.evolution.runspec import (
    DEFAULT_POPULATION_SIZE,
    MUTATION,
    check_count,
    check_mutation,
    check_population_size,
)
from selfcause.genomes.types import Population
from selfcause.model.lights import square_lights

__all__ = [
    "MUTATION",
    "N_GENES",
    "GAState",
    "GenerationHook",
    "GenerationStats",
    "Score",
    "StopEvolution",
    "check_mutation",
    "check_population_size",
    "diversity",
    "gene_bounds",
    "genes",
    "random_state",
    "run",
    "set_genes",
    "state_from_population",
    "step",
    "stop_requested",
]

# MUTATION (the default σ of the noise on a gene, as a fraction of its range: the table above),
# check_mutation and check_population_size are selfcause.evolution.runspec's (the one check of a run's
# settings), named here too, where the GA documents them.

_N_EVOLVED_ROWS = N_NEURONS - len(INPUT_NEURONS)
N_GENES = 2 * N_NEURONS + _N_EVOLVED_ROWS * N_NEURONS
"""Evolvable genes: τ (10), β (10) and the weights of rows 2..9 (80)."""
_FIRST_ROW = max(INPUT_NEURONS) + 1


def gene_bounds() -> tuple[np.ndarray, np.ndarray]:
    """(lo, hi), each (N_GENES,): the bounds of every evolvable gene, in gene-vector order."""
    parts = ((TAU_BOUNDS, N_NEURONS), (BIAS_BOUNDS, N_NEURONS), (WEIGHT_BOUNDS, _N_EVOLVED_ROWS * N_NEURONS))
    lo = np.concatenate([np.full(n, b[0]) for b, n in parts])
    hi = np.concatenate([np.full(n, b[1]) for b, n in parts])
    return lo, hi


def genes(tau: np.ndarray, bias: np.ndarray, weights: np.ndarray) -> np.ndarray:
    """(P, N_GENES) gene vectors: τ, β, then weight rows 2..9 row-major."""
    size = tau.shape[0]
    return np.concatenate([tau, bias, weights[:, _FIRST_ROW:, :].reshape(size, -1)], axis=1)


def set_genes(vectors: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """(tau (P, N), bias (P, N), weights (P, N, N)) from gene vectors; rows 0-1 of the weights are 0."""
    size = vectors.shape[0]
    n = N_NEURONS
    tau = np.ascontiguousarray(vectors[:, :n])
    bias = np.ascontiguousarray(vectors[:, n:2 * n])
    weights = np.zeros((size, n, n))
    weights[:, _FIRST_ROW:, :] = vectors[:, 2 * n:].reshape(size, _N_EVOLVED_ROWS, n)
    return tau, bias, weights


def diversity(tau: np.ndarray, bias: np.ndarray, weights: np.ndarray) -> float:
    """Mean over the evolvable genes of (population std of the gene) / (gene's range)."""
    lo, hi = gene_bounds()
    return float(np.mean(genes(tau, bias, weights).std(axis=0) / (hi - lo)))


class GenerationStats(NamedTuple):
    """What one generation did; one row of history.csv."""

    generation: int
    """Generations completed, counting this one (1 for the first)."""
    best: float
    """Lowest fitness (mean F over the generation's four lights) in the population as scored."""
    median: float
    """Median fitness of the population as scored."""
    mean: float
    """Mean fitness of the population as scored."""
    diversity: float
    """Diversity of the population as scored (see the module docstring)."""
    phi: float
    """φ: angle of the generation's first light."""


HISTORY_FIELDS = GenerationStats._fields


class StopEvolution(Exception):
    """Raised by a hook to stop a run after the current generation (same as returning False)."""


GenerationHook = Callable[[GenerationStats, "GAState"], Any]
"""hook(stats, state), called after every generation; returning False stops the run."""

Score = Callable[[tuple[np.ndarray, np.ndarray, np.ndarray], np.ndarray], np.ndarray]
"""score((tau (P, N), bias (P, N), weights (P, N, N)), lights (L, 2)) -> (P,) fitness, lower is better."""


@dataclass
class GAState:
    """The whole state of a run: the population, the generator and the generation count.

    tau, bias (P, N) and weights (P, N, N) are float64 arrays that `step`
    replaces every generation; rng is the run's only source of randomness.
    """

    tau: np.ndarray
    bias: np.ndarray
    weights: np.ndarray
    rng: np.random.Generator
    generation: int = 0

    def __post_init__(self) -> None:
        self.tau = np.ascontiguousarray(self.tau, dtype=float)
        self.bias = np.ascontiguousarray(self.bias, dtype=float)
        self.weights = np.ascontiguousarray(self.weights, dtype=float)
        size = self.tau.shape[0]
        if (self.tau.shape != (size, N_NEURONS) or self.bias.shape != (size, N_NEURONS)
                or self.weights.shape != (size, N_NEURONS, N_NEURONS)):
            raise ValueError("population: expected tau (P, 10), bias (P, 10) and weights (P, 10, 10)")
        check_population_size(size)

    @property
    def size(self) -> int:
        """P, the number of members."""
        return self.tau.shape[0]

    def arrays(self) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        return self.tau, self.bias, self.weights

    def population(self, meta: dict | None = None) -> Population:
        """The members as a :class:`Population` (in state order)."""
        return Population.from_arrays(self.tau, self.bias, self.weights, meta=meta)

    def to_json_dict(self) -> dict:
        """Everything needed to continue the run, as JSON-ready plain values.

        Floats are written by Python's shortest-repr rule, so they read back
        exactly; the generator's state is ``rng.bit_generator.state``.
        """
        return {
            "generation": self.generation,
            "rng": self.rng.bit_generator.state,
            "tau": self.tau.tolist(),
            "bias": self.bias.tolist(),
            "weights": self.weights.tolist(),
        }

    @classmethod
    def from_json_dict(cls, d: dict) -> GAState:
        """The state `to_json_dict` wrote (raises ValueError on a bad dict)."""
        try:
            bit_generator = np.random.PCG64()
            bit_generator.state = d["rng"]
            generation = d["generation"]
            if not isinstance(generation, int) or isinstance(generation, bool) or generation < 0:
                raise ValueError(f"generation: expected a count, got {generation!r}")
            return cls(np.array(d["tau"], dtype=float), np.array(d["bias"], dtype=float),
                       np.array(d["weights"], dtype=float), np.random.Generator(bit_generator), generation)
        except (KeyError, TypeError) as exc:
            raise ValueError(f"not a GA state ({type(exc).__name__}: {exc})") from None


def _generator(seed: int) -> np.random.Generator:
    return np.random.Generator(np.random.PCG64(check_count("seed", seed, 0)))


def random_state(seed: int, size: int = DEFAULT_POPULATION_SIZE) -> GAState:
    """A random start: τ and ω uniform in their bounds, centre-crossing β_i = −½ Σ_j ω[i][j] (clipped)."""
    size = check_population_size(size)
    rng = _generator(seed)
    tau = rng.uniform(TAU_BOUNDS[0], TAU_BOUNDS[1], (size, N_NEURONS))
    weights = np.zeros((size, N_NEURONS, N_NEURONS))
    weights[:, _FIRST_ROW:, :] = rng.uniform(WEIGHT_BOUNDS[0], WEIGHT_BOUNDS[1],
                                            (size, _N_EVOLVED_ROWS, N_NEURONS))
    bias = np.clip(-0.5 * weights.sum(axis=2), BIAS_BOUNDS[0], BIAS_BOUNDS[1])
    return GAState(tau, bias, weights, rng)


def state_from_population(population: Population, seed: int) -> GAState:
    """A start from a saved population (the ancestral-population protocol); draws nothing."""
    tau, bias, weights = population.arrays()
    return GAState(tau, bias, weights, _generator(seed))


def step(state: GAState, score: Score, mutation: float = MUTATION) -> GenerationStats:
    """Run one generation on ``state`` (replacing its arrays and advancing its generator).

    ``score(arrays, lights)`` gives every member's fitness on the generation's four lights (see
    :data:`Score`). Returns the generation's statistics.
    """
    rng = state.rng
    size = state.size
    phi = float(rng.uniform(0.0, 2.0 * math.pi))
    fitness = np.asarray(score(state.arrays(), square_lights(phi)), dtype=float)
    if fitness.shape != (size,):
        raise ValueError(f"score: expected one fitness per member, shape ({size},), got {fitness.shape}")
    order = rng.permutation(size)
    noise = rng.standard_normal((size // 2, N_GENES))

    first, second = order[0::2], order[1::2]
    first_wins = fitness[first] <= fitness[second]
    winners = np.where(first_wins, first, second)
    losers = np.where(first_wins, second, first)

    vectors = genes(*state.arrays())
    stats = GenerationStats(state.generation + 1, float(fitness.min()), float(np.median(fitness)),
                            float(fitness.mean()), diversity(*state.arrays()), phi)
    lo, hi = gene_bounds()
    vectors[losers] = np.clip(vectors[winners] + noise * (mutation * (hi - lo)), lo, hi)
    state.tau, state.bias, state.weights = set_genes(vectors)
    state.generation += 1
    return stats


def run(state: GAState, score: Score, generations: int, mutation: float = MUTATION,
        hook: GenerationHook | None = None) -> list[GenerationStats]:
    """Step ``state`` until it has completed ``generations`` generations in all.

    ``hook(stats, state)`` is called after every generation; returning False
    (or raising :class:`StopEvolution`) stops the run early, leaving ``state``
    at a generation boundary. Returns the statistics of the generations run.
    """
    history = []
    while state.generation < generations:
        stats = step(state, score, mutation)
        history.append(stats)
        if stop_requested(hook, stats, state):
            break
    return history


def stop_requested(hook: GenerationHook | None, stats: GenerationStats, state: GAState) -> bool:
    """Whether ``hook`` (None: no hook) asks to stop after this generation: it returned False or
    raised :class:`StopEvolution`."""
    if hook is None:
        return False
    try:
        return hook(stats, state) is False
    except StopEvolution:
        return True
