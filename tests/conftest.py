"""Shared fixtures and the one random genome of the tests, written from the genome bounds of the model."""

from __future__ import annotations

from functools import partial

import numpy as np
import pytest

from selfcause.core.params import BIAS_BOUNDS, INPUT_NEURONS, TAU_BOUNDS, WEIGHT_BOUNDS
from selfcause.genomes.types import Genome


def distance_to_polyline(xs, ys, px, py) -> np.ndarray:
    """Each point (xs, ys)'s distance to the polyline through (px, py), by brute force (to check
    lines thinned for drawing against every sample)."""
    xs, ys, px, py = (np.asarray(v, dtype=float) for v in (xs, ys, px, py))
    ax, ay, bx, by = px[:-1], py[:-1], px[1:], py[1:]
    dx, dy = bx - ax, by - ay
    length2 = np.where(dx * dx + dy * dy > 0, dx * dx + dy * dy, 1.0)
    u = np.clip(((xs[:, None] - ax) * dx + (ys[:, None] - ay) * dy) / length2, 0, 1)
    return np.hypot(xs[:, None] - (ax + u * dx), ys[:, None] - (ay + u * dy)).min(axis=1)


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


served_genome = partial(random_genome, name=None, centred=True)
"""The genomes of the solutions the page tests serve (unnamed, centred)."""


@pytest.fixture
def store(tmp_path, monkeypatch):
    """A shipped folder of its own (ancestor, squared) and an empty user store, through $SELFCAUSE_DATA
    and $SELFCAUSE_HOME; the user library's folder. The page tests use it for every test."""
    from selfcause.genomes.files import save_population
    from selfcause.genomes.types import Population

    data = tmp_path / "populations"
    data.mkdir()
    for name, cond in (("ancestor", ("none", 0.0, 10.0)), ("squared", ("squared", 0.5, 20.0))):
        meta = {"condition": dict(zip(("interference", "lam", "duration"), cond, strict=True)), "seed": 1,
                "fitness": [2.0, 3.0]}
        save_population(data / f"{name}.json", Population([served_genome(1), served_genome(2)], meta=meta))
    monkeypatch.setenv("SELFCAUSE_DATA", str(data))
    monkeypatch.setenv("SELFCAUSE_HOME", str(tmp_path / "home"))
    return tmp_path / "home" / "library"


@pytest.fixture
def genome_file(tmp_path):
    """Path of a saved random genome file."""
    from selfcause.genomes.files import save_genome

    path = tmp_path / "genome.json"
    save_genome(path, random_genome(7))
    return path


@pytest.fixture
def population_file(tmp_path):
    """Path of a saved population of five random genomes."""
    from selfcause.genomes.files import save_population
    from selfcause.genomes.types import Population

    path = tmp_path / "population.json"
    save_population(path, Population(tuple(random_genome(s) for s in range(5)), {"condition": "test"}))
    return path
