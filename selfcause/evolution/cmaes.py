"""CMA-ES beside the microbial GA: an explicit state and one `step`, the GA's shape (selfcause.evolution.ga).

    >>> from selfcause.evolution.cmaes import random_cma_state, step
    >>> from selfcause.evolution.evolve import condition_score
    >>> from selfcause.model.sim import Condition
    >>> state = random_cma_state(seed=1, size=50, sigma0=0.04)
    >>> stats = step(state, condition_score(Condition("none", 0.0, 10.0)))   # one generation, in place
    >>> stats.best, stats.median, stats.mean, stats.diversity

The optimizer is Hansen's ``cma`` package (:data:`CMA_VERSION`), its ``CMAEvolutionStrategy``
driven by ``ask`` and ``tell``. What is the GA's: the gene vector and its bounds
(:func:`selfcause.evolution.ga.genes`, :func:`~selfcause.evolution.ga.gene_bounds`: 100 genes, weight
rows 0-1 stay 0),
the scoring (every generation four lights ``square_lights(φ)``, φ ~ U[0, 2π) from the run's
generator, each candidate's fitness from the ``score`` it is handed, with
:func:`selfcause.evolution.evolve.condition_score` its mean F over the four; lower is better), P
evaluations a generation (cma's popsize = the population size), and the statistics
(:class:`selfcause.evolution.ga.GenerationStats` of the candidates as scored).

Search space: each gene scaled to [0, 1] by its range. cma's default boundary handling,
``BoundTransform``, keeps every candidate within [0, 1]: it maps cma's unbounded sample into the
box, the identity on [0.05, 0.95] and a quadratic within 0.05 of each bound (the bound itself
included), periodic beyond. The initial mean is the start genome, scaled (member 0 of a start
population, the best of a best-first file; from random, member 0 of the GA's random start of the
same seed). σ0 is the run's mutation (default 0.04): the GA's mutation σ as a fraction of each
gene's range, so both optimizers start with the same step. Everything else is cma's default:
weights and recombination (μ = P/2 positive log-weights, negative weights for the rest: active
CMA), CSA step-size adaptation, the full covariance matrix, cma's limit of each coordinate's
standard deviation to a third of its range; except mirrored sampling, which cma turns on below
P = 6 and which is off here (it carries candidates from one generation to the next). No
restarts, and cma's termination criteria are never asked (``stop`` is not called): a run ends
only at its generation count. cma writes no files and prints nothing (``verbose`` -9,
``verb_log`` 0), and never reads ``cma_signals.in``.

Randomness: the state owns one ``np.random.Generator(PCG64(seed))``; cma samples through it
(option ``randn``, option ``seed`` NaN: cma never seeds nor draws from numpy's global generator).
The draw order is fixed, so one seed fixes a run:

* a random start (:func:`random_cma_state`) draws what the GA's random start of P members draws
  (:func:`selfcause.evolution.ga.random_state`) and takes its member 0; a start from a population
  (:func:`cma_state_from_population`) draws nothing;
* each generation draws, in order: φ = ``uniform(0, 2π)``; cma's sample
  ``standard_normal((P, 100))``, row k for candidate k. Nothing else: cma's other uses of
  randomness (mirrors, TPA, elitism, injections) are off by default.

State (:meth:`CMAState.to_json_dict`): the generator's state, the generation count and what
cma's ``ask`` and ``tell`` read and write: the mean, σ, the evolution paths pc, pc2 and pσ,
the covariance matrix C with the eigenbasis B and axis lengths D it samples with, the sampler's
counters, cma's per-coordinate scaling (``sigma_vec``) and its linear re-parametrisation when it
has made one (above condition 1e12), and the last generation's best P − 1 candidates. Floats are
written by Python's shortest repr, so they read back exactly, and the size does not grow with the
run: cma's growing histories (best and median fitness, best-so-far) feed only its termination
criteria and its results, never the update, and are not kept. After every generation the kept
arrays are put in the memory layout a restore gives them (C order: BLAS rounds a Fortran-ordered
eigenbasis, as LAPACK returns it, differently), so a resumed run is, bit for bit, the run never
stopped. The population of a run (:meth:`CMAState.arrays`, what population.json holds
sorted by clock fitness) is the distribution mean, mapped into the bounds as cma maps every
candidate, then those P − 1 candidates.

CPU: cma's linear algebra is numpy's BLAS and LAPACK (OpenBLAS in numpy's wheels), which picks
its kernels by CPU type and splits work by thread count, and different kernels round the last bits
differently. Measured here (an AMD EPYC, numpy 2.4 with OpenBLAS 0.3.31, 300 generations of cma
alone): OpenBLAS's Haswell and Zen kernels gave identical bits; SandyBridge, Nehalem and Prescott
kernels each other bits; and with the Haswell kernels 1 and 2 threads gave different bits. So
every generation runs cma with one BLAS thread (threadpoolctl), and a run is exact on one machine
and on machines whose numpy and OpenBLAS builds pick the same kernels; elsewhere it drifts from
its last bits on (the microbial GA does not depend on BLAS).
"""

from __future__ import annotations

import contextlib
import math
import threading
import warnings
from dataclasses import dataclass

import numpy as np

from selfcause.evolution.ga import (
    GenerationStats,
    Score,
    diversity,
    gene_bounds,
    genes,
    random_state,
    set_genes,
)
from selfcause.evolution.runspec import CMAES_MIN_POPULATION as MIN_POPULATION
from selfcause.evolution.runspec import (
    DEFAULT_POPULATION_SIZE,
    MUTATION,
    check_count,
    check_mutation,
    check_population_size,
)
from selfcause.genomes.types import Population
from selfcause.model.lights import square_lights

with warnings.catch_warnings():  # cma warns at import when matplotlib (only for its plots) is missing
    warnings.filterwarnings("ignore", message="Could not import matplotlib", category=UserWarning)
    import cma
    from cma.transformations import DiagonalDecoding
    from cma.utilities.utils import ElapsedWCTime

__all__ = ["CMA_VERSION", "MIN_POPULATION", "CMAState", "cma_state_from_population", "random_cma_state",
           "step"]

CMA_VERSION = cma.__version__
"""The cma release in use; a checkpoint written by another one is refused (its resume would not be exact)."""
_N = len(gene_bounds()[0])


def _options(size: int, rng: np.random.Generator) -> dict:
    return {"popsize": size, "bounds": [0.0, 1.0], "BoundaryHandler": cma.BoundTransform,
            "randn": _StandardNormal(rng), "seed": math.nan, "CMA_mirrors": False,
            "verbose": -9, "verb_disp": 0, "verb_log": 0, "verb_plot": 0, "signals_filename": ""}


class _StandardNormal:
    """cma's ``randn(number, dimension)``, drawn from the run's generator."""

    def __init__(self, rng: np.random.Generator):
        self.rng = rng

    def __call__(self, *shape: int) -> np.ndarray:
        return self.rng.standard_normal(shape)


_BLAS_LOCK = threading.Lock()
_BLAS = []


@contextlib.contextmanager
def _one_blas_thread():
    """BLAS limited to one thread while cma computes (the bits depend on the thread count). The lock
    keeps two runs in threads of one process from restoring each other's limit mid-generation."""
    with _BLAS_LOCK:
        if not _BLAS:
            from threadpoolctl import ThreadpoolController

            _BLAS.append(ThreadpoolController())
        with _BLAS[0].limit(limits=1, user_api="blas"):
            yield


def _engine(x0: np.ndarray, sigma0: float, size: int, rng: np.random.Generator) -> cma.CMAEvolutionStrategy:
    return cma.CMAEvolutionStrategy(x0, sigma0, _options(size, rng))


def _to_genes(unit: np.ndarray) -> np.ndarray:
    lo, hi = gene_bounds()
    return np.clip(lo + (hi - lo) * unit, lo, hi)


def _to_unit(vectors: np.ndarray) -> np.ndarray:
    lo, hi = gene_bounds()
    return (vectors - lo) / (hi - lo)


@dataclass(eq=False)
class CMAState:
    """The whole state of a CMA-ES run: cma's engine, the generator it samples with, the generation
    count, and the last generation's best P − 1 candidates (gene vectors, best first as scored;
    None before the first generation)."""

    engine: cma.CMAEvolutionStrategy
    rng: np.random.Generator
    sigma0: float
    generation: int = 0
    elite: np.ndarray | None = None

    @property
    def size(self) -> int:
        """P, the candidates of a generation (and the members of :meth:`arrays`)."""
        return int(self.engine.popsize)

    def mean_genes(self) -> np.ndarray:
        """The distribution mean as a gene vector, mapped into the bounds as cma maps a candidate."""
        es = self.engine
        with _one_blas_thread():
            unit = es.to_phenotype(es.mean, into_bounds=es.boundary_handler.repair)
        return _to_genes(np.asarray(unit, dtype=float))

    def arrays(self) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """(tau, bias, weights) of the run's population: the mean, then the last generation's best
        P − 1 candidates (ValueError before the first generation)."""
        if self.elite is None:
            raise ValueError("a CMA-ES run has no population before its first generation")
        return set_genes(np.vstack([self.mean_genes()[None, :], self.elite]))

    @property
    def tau(self) -> np.ndarray:
        return self.arrays()[0]

    @property
    def bias(self) -> np.ndarray:
        return self.arrays()[1]

    @property
    def weights(self) -> np.ndarray:
        return self.arrays()[2]

    def population(self, meta: dict | None = None) -> Population:
        return Population.from_arrays(*self.arrays(), meta=meta)

    def to_json_dict(self) -> dict:
        """Everything needed to continue the run exactly, as JSON-ready plain values (see the module
        docstring); floats by Python's shortest repr."""
        es, sm = self.engine, self.engine.sm
        scaling = es.sigma_vec
        return {
            "generation": self.generation, "rng": self.rng.bit_generator.state, "cma": CMA_VERSION,
            "population_size": self.size, "sigma0": self.sigma0,
            "countiter": int(es.countiter), "countevals": int(es.countevals),
            "mean": es.mean.tolist(), "sigma": float(es.sigma),
            "pc": es.pc.tolist(), "pc2": es.pc2.tolist(), "ps": es.adapt_sigma.ps.tolist(),
            "C": sm.C.tolist(), "B": sm.B.tolist(), "D": sm.D.tolist(),
            "count_tell": int(sm.count_tell), "last_update": int(sm.last_update),
            "count_eigen": int(sm.count_eigen),
            "sigma_vec": None if np.ndim(scaling.scaling) == 0 and scaling.is_identity else
            {"scaling": np.broadcast_to(scaling.scaling, (_N,)).tolist(),
             "identity": bool(scaling.is_identity), "dim": int(scaling.dim)},
            "coordinates": None if es.gp.isidentity else
            {"matrix": es.gp._tf_matrix.tolist(), "inverse": es.gp._tf_matrix_inv.tolist()},
            "elite": None if self.elite is None else self.elite.tolist(),
        }

    @classmethod
    def from_json_dict(cls, d: dict) -> CMAState:
        """The state `to_json_dict` wrote; ValueError (one line) names a missing, misshapen or
        non-finite value."""
        try:
            return _restore(d)
        except (KeyError, TypeError) as exc:
            raise ValueError(f"not a CMA-ES state ({type(exc).__name__}: {exc})") from None


def _array(d: dict, key: str, shape: tuple, positive: bool = False) -> np.ndarray:
    try:
        value = np.array(d[key], dtype=float)
    except (ValueError, TypeError):
        raise ValueError(f"CMA-ES state: {key}: not an array of numbers") from None
    if value.shape != shape:
        raise ValueError(f"CMA-ES state: {key}: expected shape {shape}, got {value.shape}")
    if not np.all(np.isfinite(value)):
        raise ValueError(f"CMA-ES state: {key}: holds non-finite values")
    if positive and not np.all(value > 0):
        raise ValueError(f"CMA-ES state: {key}: must be positive")
    return value


def _count(d: dict, key: str) -> int:
    try:
        return check_count(key, d[key], 0)
    except ValueError as exc:
        raise ValueError(f"CMA-ES state: {exc}") from None


def _restore(d: dict) -> CMAState:
    if d["cma"] != CMA_VERSION:
        raise ValueError(f"written by cma {d['cma']}, this is cma {CMA_VERSION}: install cma=={d['cma']} "
                         f"to resume it exactly")
    size, sigma0 = check_population_size(d["population_size"]), check_mutation(d["sigma0"])
    bit_generator = np.random.PCG64()
    bit_generator.state = d["rng"]
    rng = np.random.Generator(bit_generator)
    es = _engine(np.full(_N, 0.5), sigma0, size, rng)  # cma's settings; its state is replaced below
    es.mean, es.sigma = _array(d, "mean", (_N,)), float(_array(d, "sigma", (), positive=True))
    es.mean_old = es.mean.copy()  # the next tell sets it before reading it
    es.countiter, es.countevals = _count(d, "countiter"), _count(d, "countevals")
    es.pc, es.pc2, es.adapt_sigma.ps = (_array(d, key, (_N,)) for key in ("pc", "pc2", "ps"))
    es.adapt_sigma._ps_updated_iteration = es.countiter
    sm = es.sm
    sm.C, sm.B = _array(d, "C", (_N, _N)), _array(d, "B", (_N, _N))
    sm.D = _array(d, "D", (_N,), positive=True)
    sm.count_tell, sm.last_update, sm.count_eigen = (_count(d, key) for key in
                                                     ("count_tell", "last_update", "count_eigen"))
    es.sigma_vec = DiagonalDecoding(1.0)  # cma's own start (a large sigma0 has made it a vector by now)
    if d["sigma_vec"] is not None:
        scaling = d["sigma_vec"]
        es.sigma_vec = DiagonalDecoding(_array(scaling, "scaling", (_N,), positive=True))
        es.sigma_vec.is_identity = bool(scaling["identity"])
        es.sigma_vec.dim = _count(scaling, "dim")  # 1 when cma widened its scalar: it sizes rates by it
        if es.sigma_vec.dim not in (1, _N):
            raise ValueError(f"CMA-ES state: sigma_vec: dim must be 1 or {_N}, got {es.sigma_vec.dim}")
    if d["coordinates"] is not None:
        gp = es.gp
        gp._tf_matrix = _array(d["coordinates"], "matrix", (_N, _N))
        gp._tf_matrix_inv = _array(d["coordinates"], "inverse", (_N, _N))
        gp.tf_pheno, gp.tf_geno, gp.isidentity = es._tfp, es._tfg, False
    _settle(es)
    es.timer = ElapsedWCTime()  # ask expects one after the first generation
    elite = None if d["elite"] is None else _array(d, "elite", (size - 1, _N))
    lo, hi = gene_bounds()
    if elite is not None and (np.any(elite < lo) or np.any(elite > hi)):
        raise ValueError("CMA-ES state: elite: genes outside their bounds")
    return CMAState(es, rng, sigma0, _count(d, "generation"), elite)


def _settle(es: cma.CMAEvolutionStrategy) -> None:
    """Put the arrays a checkpoint keeps in the memory layout a restore gives them (C order, own data).

    BLAS takes another code path for a Fortran-ordered matrix (cma's eigenbasis comes from LAPACK in
    Fortran order), and other paths round differently: a run settled after every generation and a
    run restored from its checkpoint then compute with the same bits.
    """
    def settled(a):
        return np.array(a, dtype=float, order="C")

    sm = es.sm
    es.mean, es.pc, es.pc2 = settled(es.mean), settled(es.pc), settled(es.pc2)
    es.adapt_sigma.ps = settled(es.adapt_sigma.ps)
    sm.C, sm.B, sm.D = settled(sm.C), settled(sm.B), settled(sm.D)
    if np.ndim(es.sigma_vec.scaling):
        es.sigma_vec.scaling = settled(es.sigma_vec.scaling)
    if not es.gp.isidentity:
        es.gp._tf_matrix, es.gp._tf_matrix_inv = settled(es.gp._tf_matrix), settled(es.gp._tf_matrix_inv)
    es._updateBDfromSM(sm)  # the engine's own names for C, B, D and diag(C)


def random_cma_state(seed: int, size: int = DEFAULT_POPULATION_SIZE, sigma0: float = MUTATION) -> CMAState:
    """A random start: the mean is member 0 of the GA's random start of ``size`` members and this seed
    (:func:`selfcause.evolution.ga.random_state`), whose generator the run goes on with."""
    size = _check_size(size)
    start = random_state(seed, size)
    return _start(genes(*start.arrays())[0], start.rng, size, sigma0)


def cma_state_from_population(population: Population, seed: int, sigma0: float = MUTATION) -> CMAState:
    """A start from a saved population: the mean is its member 0 (the best of a best-first file); draws
    nothing. P is the population's size."""
    tau, bias, weights = population.arrays()
    rng = np.random.Generator(np.random.PCG64(check_count("seed", seed, 0)))
    return _start(genes(tau, bias, weights)[0], rng, _check_size(len(population)), sigma0)


def _check_size(size: int) -> int:
    size = check_population_size(size)
    if size < MIN_POPULATION:
        raise ValueError(f"population size: CMA-ES needs at least {MIN_POPULATION} candidates a generation, "
                         f"got {size}")
    return size


def _start(vector: np.ndarray, rng: np.random.Generator, size: int, sigma0: float) -> CMAState:
    sigma0 = check_mutation(sigma0)
    unit = np.clip(_to_unit(vector), 0.0, 1.0)
    return CMAState(_engine(unit, sigma0, size, rng), rng, sigma0)


def step(state: CMAState, score: Score) -> GenerationStats:
    """Run one generation on ``state`` (cma's ask and tell, advancing its generator).

    ``score(arrays, lights)`` gives every candidate's fitness on the generation's four lights (see
    :data:`selfcause.evolution.ga.Score`). Returns the generation's statistics, of the candidates as scored.
    """
    size = state.size
    phi = float(state.rng.uniform(0.0, 2.0 * math.pi))
    with _one_blas_thread():
        candidates = state.engine.ask()
    vectors = _to_genes(np.asarray(candidates, dtype=float))
    arrays = set_genes(vectors)
    fitness = np.asarray(score(arrays, square_lights(phi)), dtype=float)
    if fitness.shape != (size,):
        raise ValueError(f"score: expected one fitness per candidate, shape ({size},), got {fitness.shape}")
    with _one_blas_thread():
        state.engine.tell(candidates, [float(f) for f in fitness])
    _settle(state.engine)
    order = np.argsort(fitness, kind="stable")
    state.elite = vectors[order[:size - 1]]
    state.generation += 1
    return GenerationStats(state.generation, float(fitness.min()), float(np.median(fitness)),
                           float(fitness.mean()), diversity(*arrays), phi)
