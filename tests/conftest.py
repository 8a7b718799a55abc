"""Shared fixtures and the one random genome of the tests, written from the genome bounds of the model."""

from __future__ import annotations

import numpy as np
import pytest

from selfcause.genome import Genome
from selfcause.params import BIAS_BOUNDS, INPUT_NEURONS, TAU_BOUNDS, WEIGHT_BOUNDS


def random_genome(seed: int, name: str | None = "random-{seed}", *, centred: bool = False) -> Genome:
    """A valid genome fixed by its seed (input rows zero), named ``name`` with the seed filled in (or None).

    Weights are uniform within their bounds; so are the time constants and biases, unless ``centred``:
    then the time constants are uniform in [0.2, 3] and each bias is minus half its row of weights
    (clipped to the bounds), so every neuron starts near the middle of its range (the solutions the
    page, library and browser tests serve).
    """
    rng = np.random.default_rng(seed)
    name = None if name is None else name.format(seed=seed)
    weights = rng.uniform(*WEIGHT_BOUNDS, (10, 10))
    weights[list(INPUT_NEURONS)] = 0.0
    if centred:
        bias = np.clip(-0.5 * weights.sum(axis=1), *BIAS_BOUNDS)
        return Genome.from_arrays(rng.uniform(0.2, 3, 10), bias, weights, name=name)
    return Genome.from_arrays(rng.uniform(*TAU_BOUNDS, 10), rng.uniform(*BIAS_BOUNDS, 10), weights, name=name)


@pytest.fixture
def genome_file(tmp_path):
    """Path of a saved random genome file."""
    from selfcause.genome import save_genome

    path = tmp_path / "genome.json"
    save_genome(path, random_genome(7))
    return path


@pytest.fixture
def population_file(tmp_path):
    """Path of a saved population of five random genomes."""
    from selfcause.genome import Population, save_population

    path = tmp_path / "population.json"
    save_population(path, Population(tuple(random_genome(s) for s in range(5)), {"condition": "test"}))
    return path
