"""The populations shipped in data/populations meet the judged criteria.

The independent pure-Python model of tests/reference.py (slow: a trial of
T = 200 takes a few tenths of a second to a few seconds) checks the ancestor
on all 12 clock lights and each descendant solution on the two lights where
the fast core finds it strays farthest; the fast core checks all 12 lights.
"""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np
import pytest
from reference import clock_lights as reference_clock_lights
from reference import reference_trajectory

from selfcause.evolution.experiment import (
    ANCESTOR,
    ANCESTOR_GENERATIONS,
    ANCESTOR_SEED,
    CONDITIONS,
    DESCENDANT_GENERATIONS,
    DESCENDANT_SEEDS,
    N_REPLICATES,
)
from selfcause.genomes.files import load_population
from selfcause.model.sim import Condition, evaluate, simulate

DATA = Path(__file__).resolve().parent.parent / "data" / "populations"
EXPERIMENTS = {"ancestor": ANCESTOR, **CONDITIONS}
SETTLE, LONG = 50.0, 200.0


def solution(name):
    return load_population(DATA / f"{name}.json")[0]


def condition_of(name) -> Condition:
    e = EXPERIMENTS[name]
    return Condition(e.interference, e.lam, e.duration)


def reference_distance(genome, light, condition, duration):
    run = reference_trajectory(genome.tau, genome.bias, genome.weights, light, condition.interference,
                               condition.lam, duration)
    t = np.array(run["t"])
    d = np.hypot(np.array(run["x"]) - light[0], np.array(run["y"]) - light[1])
    return t, d


def long_run(name):
    """(fast-core run of T = 200 on the 12 clock lights, mask of 50 <= t <= 200)."""
    run = simulate(solution(name), "clock", condition_of(name).with_(duration=LONG))
    return run, run.t >= SETTLE - 1e-9


# --- what the files record ------------------------------------------------------------------


@pytest.mark.parametrize("name", list(EXPERIMENTS))
def test_files_record_condition_seed_generations_and_fitness(name):
    e = EXPERIMENTS[name]
    files = [name] if name == "ancestor" else [name] + [f"{name}-r{r}" for r in range(1, N_REPLICATES + 1)]
    for stem in files:
        population = load_population(DATA / f"{stem}.json")
        meta = population.meta
        assert meta["condition"] == {"interference": e.interference, "lam": e.lam, "duration": e.duration}
        assert len(population) == meta["population_size"] == 50
        fitness = np.array(meta["fitness"])
        assert fitness.shape == (50,)
        assert np.all(np.diff(fitness) >= 0)
        assert (DATA / "history" / f"{stem}.csv").exists() or stem == name != "ancestor"
        if name == "ancestor":
            assert (meta["seed"], meta["generations"], meta["from"]) == (
                ANCESTOR_SEED, ANCESTOR_GENERATIONS, "random")
        else:
            assert meta["generations"] == DESCENDANT_GENERATIONS
            assert meta["from"] == "ancestor.json"
            assert meta["seed"] in DESCENDANT_SEEDS[name]
    # the recorded fitness is the fast core's clock fitness of the member
    np.testing.assert_allclose(evaluate(solution(name), "clock", condition_of(name))[0],
                               load_population(DATA / f"{name}.json").meta["fitness"][0], rtol=1e-12)


@pytest.mark.parametrize("name", list(CONDITIONS))
def test_the_solution_is_the_fittest_member_over_the_replicates(name):
    shipped = load_population(DATA / f"{name}.json")
    replicates = [load_population(DATA / f"{name}-r{r}.json") for r in range(1, N_REPLICATES + 1)]
    best = [p.meta["fitness"][0] for p in replicates]
    assert [p.meta["seed"] for p in replicates] == list(DESCENDANT_SEEDS[name])
    assert shipped.meta["fitness"][0] == min(best)
    assert shipped.genomes == replicates[int(np.argmin(best))].genomes


# --- phototaxis -------------------------------------------------------------------------
# One reference trial of T = 200 gives both criteria: the sample at t = T (the
# evolution's trial) and the samples for 50 <= t <= 200. Over 200 time units the
# orbits near a light amplify rounding differences between the two
# implementations, so they are compared sample by sample over the evolution's
# trial only; after that each must meet the criterion on its own.


def check_with_reference(name, lights):
    genome, condition = solution(name), condition_of(name)
    run, _late = long_run(name)
    early = run.t <= condition.duration + 1e-9
    ends, fars = [], []
    for index in lights:
        t, d = reference_distance(genome, tuple(run.lights[index]), condition, LONG)
        at_end = int(np.argmin(np.abs(t - condition.duration)))
        ends.append(d[at_end])
        fars.append(d[t >= SETTLE - 1e-9].max())
        np.testing.assert_allclose(d[early], run.distance()[index, early], atol=1e-6)
    return np.array(ends), np.array(fars)


def test_ancestor_reaches_and_stays_near_every_clock_light_in_the_reference_model():
    ends, fars = check_with_reference("ancestor", range(12))
    assert ends.max() < 0.5, np.round(ends, 3)
    assert fars.max() < 1.0, np.round(fars, 3)


@pytest.mark.parametrize("name", list(EXPERIMENTS))
def test_solution_stays_within_one_of_every_clock_light_for_50_to_200(name):
    run, late = long_run(name)
    far = run.distance()[:, late].max(axis=1)
    assert far.max() < 1.0, dict(zip(range(1, 13), np.round(far, 3), strict=True))
    if name == "ancestor":
        assert run.distance()[:, round(condition_of(name).duration / 0.01)].max() < 0.5
    else:
        # the independent model agrees on the two lights where the solution strays farthest
        _, fars = check_with_reference(name, np.argsort(far)[-2:])
        assert fars.max() < 1.0, np.round(fars, 3)


def test_clock_lights_of_the_reference_and_the_core_agree():
    ours = simulate(solution("ancestor"), "clock", condition_of("ancestor"), record_every=1000).lights
    theirs = np.array([(x, y) for _, x, y in reference_clock_lights()])
    np.testing.assert_allclose(ours, theirs, atol=1e-12)
    assert math.isclose(theirs[11][1], 3.0)
