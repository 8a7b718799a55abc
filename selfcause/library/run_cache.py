"""A small in-memory cache of simulation runs, shared by the app's pages.

    >>> run = cached_simulate(genome, "clock", Condition("squared", 0.5, 20))  # computed
    >>> cached_simulate(genome, "clock", Condition("squared", 0.5, 20)) is run  # remembered
    True

Runs are keyed by the genome's numbers (:func:`genome_digest`), the lights, the (hashable,
checked) condition and the recording step, and bounded by :data:`RUN_CACHE_BYTES` and
:data:`RUN_CACHE_ENTRIES` (the least recently used are dropped). Nothing is written to disk.
What is computed from one run (the lines a figure draws of it) is remembered with the run by
:func:`selfcause.core.memo.derived`.
"""

from __future__ import annotations

import threading
from collections import OrderedDict
from typing import Any

import numpy as np

from selfcause.genomes.types import Genome

__all__ = ["RUN_CACHE_BYTES", "RUN_CACHE_ENTRIES", "cached_simulate", "cached_trace", "clear_run_cache",
           "genome_digest"]

_RUNS: OrderedDict = OrderedDict()
_RUNS_LOCK = threading.Lock()
RUN_CACHE_BYTES = 400_000_000
"""Upper bound on the memory the cached runs hold (the least recently used are dropped)."""
RUN_CACHE_ENTRIES = 24


def genome_digest(genome: Genome) -> str:
    """A short hash of a genome's numbers (its name and metadata do not count): the first 16 hex
    digits of the SHA-256 that runs record of their start population
    (:func:`selfcause.evolution.evolve.population_digest`)."""
    from selfcause.evolution.evolve import (
        population_digest,  # imported here: it loads numba, which a run needs anyway
    )

    return population_digest(genome.tau, genome.bias, genome.weights)[:16]


def _lights_key(lights) -> Any:
    if isinstance(lights, str):
        return lights
    return tuple((float(x), float(y)) for x, y in np.asarray(lights, dtype=float).reshape(-1, 2))


def cached_simulate(genome: Genome, lights, condition, record_every: int = 1):
    """``sim.simulate(genome, lights, condition, record_every=...)``, remembered.

    Keyed by the genome's numbers, the lights and the (hashable, checked)
    condition; bounded by :data:`RUN_CACHE_BYTES` and :data:`RUN_CACHE_ENTRIES`.
    """
    return _cached_run("simulate", genome, lights, condition, record_every)


def cached_trace(genome: Genome, lights, condition, record_every: int = 10):
    """``sim.trace(...)`` (the fast, thin run for long durations), remembered like cached_simulate."""
    return _cached_run("trace", genome, lights, condition, record_every)


def _cached_run(kind: str, genome: Genome, lights, condition, record_every: int):
    from selfcause.model import sim

    key = (kind, genome_digest(genome), _lights_key(lights), condition, int(record_every))
    with _RUNS_LOCK:
        if key in _RUNS:
            _RUNS.move_to_end(key)
            return _RUNS[key]
    run = getattr(sim, kind)(genome, lights, condition, record_every=record_every)
    with _RUNS_LOCK:
        _RUNS[key] = run
        _RUNS.move_to_end(key)
        total = sum(r.data.nbytes for r in _RUNS.values())
        while len(_RUNS) > 1 and (len(_RUNS) > RUN_CACHE_ENTRIES or total > RUN_CACHE_BYTES):
            _, old = _RUNS.popitem(last=False)
            total -= old.data.nbytes
    return run


def clear_run_cache() -> None:
    """Forget every cached run."""
    with _RUNS_LOCK:
        _RUNS.clear()
