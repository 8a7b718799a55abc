"""Shared fixtures: random valid genomes, written from the genome bounds of the model."""

from __future__ import annotations

import numpy as np
import pytest

from selfcause.genome import Genome
from selfcause.params import BIAS_BOUNDS, TAU_BOUNDS, WEIGHT_BOUNDS


def random_genome(seed: int) -> Genome:
    """A genome drawn uniformly within the bounds (input rows zero), fixed by its seed."""
    rng = np.random.default_rng(seed)
    weights = rng.uniform(*WEIGHT_BOUNDS, (10, 10))
    weights[:2] = 0.0
    return Genome.from_arrays(rng.uniform(*TAU_BOUNDS, 10), rng.uniform(*BIAS_BOUNDS, 10), weights,
                              name=f"random-{seed}")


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
