"""Tests of selfcause.evolution.ga: the microbial GA's state, one generation, and its randomness."""

from __future__ import annotations

import copy
import json
import math
import re

import numpy as np
import pytest

from selfcause.core.params import BIAS_BOUNDS, TAU_BOUNDS, WEIGHT_BOUNDS
from selfcause.evolution import ga
from selfcause.evolution.evolve import condition_score
from selfcause.evolution.ga import (
    MUTATION,
    N_GENES,
    GAState,
    StopEvolution,
    diversity,
    gene_bounds,
    genes,
    random_state,
    run,
    set_genes,
    state_from_population,
    step,
)
from selfcause.genomes.types import Population
from selfcause.model import sim
from selfcause.model.lights import square_lights

FAST_CONDITION = sim.Condition("none", 0.0, 2.0)
FAST = condition_score(FAST_CONDITION)


def in_bounds(state: GAState) -> bool:
    return bool(
        np.all((state.tau >= TAU_BOUNDS[0]) & (state.tau <= TAU_BOUNDS[1]))
        and np.all((state.bias >= BIAS_BOUNDS[0]) & (state.bias <= BIAS_BOUNDS[1]))
        and np.all((state.weights >= WEIGHT_BOUNDS[0]) & (state.weights <= WEIGHT_BOUNDS[1]))
    )


# --- the random start ------------------------------------------------------------------


def test_random_start_is_uniform_centre_crossing_and_leaves_input_rows_zero():
    state = random_state(seed=3, size=200)
    assert state.tau.shape == (200, 10)
    assert state.weights.shape == (200, 10, 10)
    assert state.generation == 0
    assert in_bounds(state)
    assert np.all(state.weights[:, :2, :] == 0.0)
    expected_bias = np.clip(-0.5 * state.weights.sum(axis=2), *BIAS_BOUNDS)
    np.testing.assert_array_equal(state.bias, expected_bias)
    assert np.all(state.bias[:, :2] == 0.0)
    # uniform over the range: mean near the centre, std near range / sqrt(12)
    w = state.weights[:, 2:, :]
    assert abs(w.mean()) < 0.1
    assert abs(w.std() - 10 / math.sqrt(12)) < 0.1
    assert abs(state.tau.mean() - sum(TAU_BOUNDS) / 2) < 0.05


def test_random_start_draw_order_is_documented_one():
    state = random_state(seed=11, size=4)
    rng = np.random.Generator(np.random.PCG64(11))
    tau = rng.uniform(*TAU_BOUNDS, (4, 10))
    rows = rng.uniform(*WEIGHT_BOUNDS, (4, 8, 10))
    np.testing.assert_array_equal(state.tau, tau)
    np.testing.assert_array_equal(state.weights[:, 2:, :], rows)
    assert state.rng.bit_generator.state == rng.bit_generator.state


def test_same_seed_same_start_different_seed_different_start():
    a, b, c = random_state(5, 10), random_state(5, 10), random_state(6, 10)
    for x, y in zip(a.arrays(), b.arrays(), strict=True):
        np.testing.assert_array_equal(x, y)
    assert not np.array_equal(a.weights, c.weights)


@pytest.mark.parametrize("size", [0, 1, 3, 49, -2, 2.0, True])
def test_population_size_must_be_even(size):
    with pytest.raises(ValueError, match="even"):
        random_state(1, size)


def test_bad_seed_and_mutation_are_rejected():
    with pytest.raises(ValueError, match="seed"):
        random_state(-1, 10)
    for bad in (0.0, -0.1, 1.5, float("nan")):
        with pytest.raises(ValueError, match="mutation"):
            ga.check_mutation(bad)


# --- gene vectors and diversity -----------------------------------------------------------


def test_gene_vector_round_trip_and_bounds():
    state = random_state(1, 6)
    vectors = genes(*state.arrays())
    assert vectors.shape == (6, N_GENES) == (6, 100)
    for x, y in zip(set_genes(vectors), state.arrays(), strict=True):
        np.testing.assert_array_equal(x, y)
    lo, hi = gene_bounds()
    assert lo[0] == TAU_BOUNDS[0]
    assert hi[9] == TAU_BOUNDS[1]
    assert lo[10] == BIAS_BOUNDS[0]
    assert lo[20] == WEIGHT_BOUNDS[0]
    assert lo.shape == (100,)
    # gene 20 is ω[2][0]
    assert vectors[0, 20] == state.weights[0, 2, 0]
    assert vectors[0, 99] == state.weights[0, 9, 9]


def test_diversity_is_zero_for_clones_and_about_0_29_for_uniform_genes():
    clones = random_state(1, 2)
    clones.tau[1], clones.bias[1], clones.weights[1] = clones.tau[0], clones.bias[0], clones.weights[0]
    assert diversity(*clones.arrays()) == 0.0
    many = random_state(2, 2000)
    # τ and ω uniform (std/range = 1/sqrt(12) = 0.289); centre-crossing β are narrower
    assert 0.2 < diversity(*many.arrays()) < 0.29


# --- one generation -----------------------------------------------------------------


def expected_generation(state: GAState, condition, mutation):
    """One generation recomputed from the README's GA protocol and the documented draw order."""
    rng = copy.deepcopy(state.rng)
    phi = rng.uniform(0.0, 2 * math.pi)
    fitness = sim.fitness_table(state.arrays(), square_lights(phi), condition).mean(axis=1)
    order = rng.permutation(state.size)
    noise = rng.standard_normal((state.size // 2, N_GENES))
    lo, hi = gene_bounds()
    vectors = genes(*state.arrays())
    new = vectors.copy()
    for k in range(state.size // 2):
        a, b = order[2 * k], order[2 * k + 1]
        winner, loser = (a, b) if fitness[a] <= fitness[b] else (b, a)
        new[loser] = np.clip(vectors[winner] + noise[k] * (mutation * (hi - lo)), lo, hi)
    return phi, fitness, new, rng


def test_step_follows_the_documented_tournaments_mutation_and_draw_order():
    state = random_state(7, 12)
    phi, fitness, new, rng = expected_generation(state, FAST_CONDITION, MUTATION)
    stats = step(state, FAST)
    np.testing.assert_array_equal(genes(*state.arrays()), new)
    assert state.rng.bit_generator.state == rng.bit_generator.state
    assert state.generation == 1
    assert stats.generation == 1
    assert stats.phi == phi
    assert stats.best == fitness.min()
    assert stats.mean == pytest.approx(fitness.mean(), rel=1e-15)
    assert stats.median == np.median(fitness)
    assert np.all(state.weights[:, :2, :] == 0.0)
    assert in_bounds(state)


def test_every_member_is_in_exactly_one_tournament_winners_survive_unchanged():
    state = random_state(8, 20)
    before = genes(*state.arrays())
    step(state, FAST, mutation=0.3)
    after = genes(*state.arrays())
    unchanged = np.all(after == before, axis=1)
    # exactly P/2 winners are kept; every loser now differs (noise on every gene)
    assert unchanged.sum() == 10
    assert np.all(np.any(after[~unchanged] != before[~unchanged], axis=1))


def test_ties_go_to_the_first_of_the_pair():
    state = random_state(9, 10)
    rng = copy.deepcopy(state.rng)
    rng.uniform(0.0, 2 * math.pi)
    order = rng.permutation(10)
    before = genes(*state.arrays())
    step(state, lambda arrays, lights: np.ones(10))  # every tournament a tie
    after = genes(*state.arrays())
    np.testing.assert_array_equal(after[order[0::2]], before[order[0::2]])
    assert np.all(np.any(after[order[1::2]] != before[order[1::2]], axis=1))


def test_large_mutation_is_clipped_to_the_bounds():
    state = random_state(10, 10)
    for _ in range(3):
        step(state, FAST, mutation=1.0)
    assert in_bounds(state)
    assert np.any(state.tau == TAU_BOUNDS[0])
    assert np.any(state.weights == WEIGHT_BOUNDS[1])
    assert np.all(state.weights[:, :2, :] == 0.0)


def test_stats_are_ordered_and_diversity_falls_under_selection():
    state = random_state(12, 20)
    history = run(state, FAST, 40)
    assert [s.generation for s in history] == list(range(1, 41))
    for s in history:
        assert s.best <= s.median
        assert s.best <= s.mean
        assert 0.0 <= s.diversity < 0.3
        assert 0.0 <= s.phi < 2 * math.pi
    assert history[-1].diversity < history[0].diversity


# --- the state: copying, JSON, starting from a population ------------------------------------


def test_state_json_round_trip_continues_identically():
    a = random_state(13, 10)
    run(a, FAST, 3)
    b = GAState.from_json_dict(json.loads(json.dumps(a.to_json_dict())))
    assert b.generation == 3
    sa, sb = step(a, FAST), step(b, FAST)
    assert sa == sb
    for x, y in zip(a.arrays(), b.arrays(), strict=True):
        np.testing.assert_array_equal(x, y)


def test_bad_state_dicts_are_rejected():
    good = random_state(1, 4).to_json_dict()
    for broken, says in (({}, "not a GA state"),
                         ({**good, "tau": [[1.0] * 10] * 3}, "population: expected tau (P, 10)"),
                         ({**good, "generation": -1}, "generation: expected a count, got -1"),
                         ({**good, "rng": {"bit_generator": "MT19937"}}, "state must be for a PCG64 RNG")):
        with pytest.raises(ValueError, match=re.escape(says)):
            GAState.from_json_dict(broken)


def test_state_from_population_draws_nothing_and_keeps_the_members():
    source = random_state(14, 6)
    population = Population.from_arrays(*source.arrays())
    state = state_from_population(population, seed=99)
    for x, y in zip(state.arrays(), source.arrays(), strict=True):
        np.testing.assert_array_equal(x, y)
    assert state.rng.bit_generator.state == np.random.Generator(np.random.PCG64(99)).bit_generator.state
    with pytest.raises(ValueError, match="even"):
        state_from_population(Population(population.genomes[:5]), seed=1)
    assert len(state.population()) == 6


# --- run and its hook --------------------------------------------------------------------


def test_run_hook_sees_every_generation_and_can_stop_it():
    seen = []
    state = random_state(15, 10)
    history = run(state, FAST, 10, hook=lambda stats, st: seen.append((stats.generation, st.generation)))
    assert seen == [(g, g) for g in range(1, 11)]
    assert len(history) == 10

    state = random_state(15, 10)
    run(state, FAST, 10, hook=lambda stats, st: stats.generation < 4)
    assert state.generation == 4

    def raiser(stats, st):
        if stats.generation == 2:
            raise StopEvolution

    state = random_state(15, 10)
    run(state, FAST, 10, hook=raiser)
    assert state.generation == 2
    # continuing to 10 gives what an uninterrupted run gives
    run(state, FAST, 10)
    straight = random_state(15, 10)
    run(straight, FAST, 10)
    np.testing.assert_array_equal(state.weights, straight.weights)


@pytest.mark.slow
def test_500_generations_from_random_reach_clock_fitness_2_at_the_default_mutation():
    # The GA protocol at T = 10, P = 50; 16 of 16 seeds measured reach <= 2.0 (README of
    # data/populations); this checks one of them (about 3 s).
    condition = sim.Condition("none", 0.0, 10.0)
    state = random_state(1, 50)
    run(state, condition_score(condition), 500)
    assert sim.evaluate(state.arrays(), "clock", condition).min() <= 2.0
