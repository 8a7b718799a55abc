"""The fast kernels against the independent reference, closed forms and each other."""

from __future__ import annotations

import math

import numba
import numpy as np
import pytest
from baseline_kernel import baseline_score_trials
from conftest import random_genome
from reference import reference_fitness, reference_trajectory

from selfcause import kernels
from selfcause.core.params import DEFAULT_PARAMS, INTERFERENCE_KINDS
from selfcause.genomes.types import Genome, Population
from selfcause.model.lights import clock_lights
from selfcause.model.sim import LESIONS, Condition, Probe, fitness_table, simulate, trace

KINDS = INTERFERENCE_KINDS
LESION_SETS = [(), ("interference-left",), ("interference-right", "environment-left"),
               ("environment-right",), ("interference-left", "interference-right")]


def _compare_with_reference(genome, light, kind, lam, duration, lesions=(), probes=(), light_on=True):
    run = simulate(genome, [light], Condition(kind, lam, duration, frozenset(lesions), tuple(probes),
                                              light_on))
    ref = reference_trajectory(genome.tau.tolist(), genome.bias.tolist(), genome.weights.tolist(),
                               light, kind, lam, duration, lesions=lesions,
                               probes=[(p.side, p.kind, p.onset, p.duration, p.amplitude) for p in probes],
                               light_on=light_on)
    for name in kernels.RECORD_COLUMNS:
        ours = run.column(name)[0]
        theirs = np.array(ref[name])
        assert ours.shape == theirs.shape, name
        np.testing.assert_allclose(ours, theirs, rtol=0, atol=1e-7, err_msg=name)
    return run


@pytest.mark.parametrize("kind", KINDS)
@pytest.mark.parametrize("seed", [1, 2, 3])
def test_record_kernel_matches_reference_every_column(kind, seed):
    rng = np.random.default_rng(100 + seed)
    light = tuple(rng.uniform(-3, 3, 2))
    _compare_with_reference(random_genome(seed), light, kind, float(rng.uniform(0.2, 0.8)), 10.0)


@pytest.mark.parametrize("lesions", LESION_SETS, ids=lambda ls: "+".join(ls) or "intact")
@pytest.mark.parametrize("kind", KINDS)
def test_lesions_match_reference(kind, lesions):
    _compare_with_reference(random_genome(11), (1.0, 2.5), kind, 0.5, 5.0, lesions)


@pytest.mark.parametrize("kind", ["spike", "plateau", "spike-and-plateau", "square"])
def test_probes_match_reference(kind):
    probes = (Probe("right", kind, 1.5, 0.7, 2.0), Probe("left", "square", 0.5, 1.0, -1.0))
    run = _compare_with_reference(random_genome(5), (0.0, 3.0), "squared", 0.5, 4.0, probes=probes)
    assert np.ptp(run.column("probe_right")) > 0


def test_probe_without_the_light_matches_reference():
    run = _compare_with_reference(random_genome(8), (2.0, 2.0), "sinusoidal", 0.3, 4.0,
                                  probes=(Probe("left", "spike-and-plateau", 1.0, 0.5, 1.0),),
                                  light_on=False)
    assert np.all(run.column("env_left") == 0)
    assert np.all(run.column("env_right") == 0)


def test_fitness_matches_reference():
    genome = random_genome(4)
    run = simulate(genome, [(3.0, 0.0)], interference="sigmoid", lam=0.5, duration=10)
    expected = reference_fitness(genome.tau.tolist(), genome.bias.tolist(), genome.weights.tolist(),
                                 (3.0, 0.0), "sigmoid", 0.5, 10.0)
    assert run.fitness[0] == pytest.approx(expected, rel=1e-12)


# --- closed forms ------------------------------------------------------------------------------

def _genome(weights=None, tau=None, bias=None):
    return Genome.from_arrays(np.ones(10) if tau is None else tau,
                              np.zeros(10) if bias is None else bias,
                              np.zeros((10, 10)) if weights is None else weights)


def test_uncoupled_input_neuron_relaxes_to_its_input():
    """A still robot sees a constant light; τ ẏ = −y + I relaxes as I + (y0 − I)e^(−t/τ)."""
    tau = np.ones(10)
    tau[0] = 0.5
    run = simulate(_genome(tau=tau), [(0.0, 2.0)], interference="none", lam=0.2, duration=3)
    s = run.column("env_left")[0]
    assert np.ptp(s) == 0  # the robot does not move, so the reading is constant
    drive = DEFAULT_PARAMS.input_weight * 0.8 * s[0]
    t = run.t
    y0 = run.column("n0")[0]
    euler = drive * (1 - (1 - DEFAULT_PARAMS.dt / 0.5) ** np.arange(t.size))
    np.testing.assert_allclose(y0, euler, rtol=1e-12, atol=1e-12)
    np.testing.assert_allclose(y0, drive * (1 - np.exp(-t / 0.5)), atol=0.02 * drive)


def test_equal_motors_drive_straight_at_their_summed_speed():
    weights = np.zeros((10, 10))
    weights[8, 3] = weights[9, 3] = 2.0  # both motors driven alike by neuron 3
    bias = np.zeros(10)
    bias[3] = 1.0
    run = simulate(_genome(weights, bias=bias), [(5.0, 5.0)], interference="none", lam=0, duration=5)
    m_l, m_r = run.column("motor_left")[0], run.column("motor_right")[0]
    np.testing.assert_array_equal(m_l, m_r)
    assert m_l[-1] > 0.25
    np.testing.assert_array_equal(run.column("alpha")[0], math.pi / 2)
    np.testing.assert_allclose(run.column("x")[0], 0.0, atol=1e-12)
    expected_y = np.concatenate([[0.0], np.cumsum(DEFAULT_PARAMS.dt * (m_l + m_r))[:-1]])
    np.testing.assert_allclose(run.column("y")[0], expected_y, rtol=1e-12, atol=1e-15)


def test_opposite_motors_turn_on_the_spot():
    weights = np.zeros((10, 10))
    weights[8, 3], weights[9, 3] = 2.0, -2.0  # o is odd, so y9 = −y8 and m_R = −m_L
    run = simulate(_genome(weights), [(1.0, 1.0)], interference="none", lam=0, duration=5)
    m_l, m_r = run.column("motor_left")[0], run.column("motor_right")[0]
    np.testing.assert_allclose(m_r, -m_l, rtol=0, atol=1e-15)  # o is odd up to rounding
    assert np.abs(m_l).max() > 0.2
    np.testing.assert_allclose(run.column("x")[0], 0.0, atol=1e-12)
    np.testing.assert_allclose(run.column("y")[0], 0.0, atol=1e-12)
    rate = (m_r - m_l) * DEFAULT_PARAMS.radius
    expected = math.pi / 2 + np.concatenate([[0.0], np.cumsum(DEFAULT_PARAMS.dt * rate)[:-1]])
    np.testing.assert_allclose(run.column("alpha")[0], expected, rtol=0, atol=1e-12)


def test_light_dead_ahead_gives_equal_readings():
    run = simulate(random_genome(3), [(0.0, 3.0)], interference="none", lam=0, duration=0.01)
    assert run.column("env_left")[0, 0] == pytest.approx(run.column("env_right")[0, 0], rel=1e-14)
    assert run.column("env_left")[0, 0] > 0


def test_mirroring_the_world_swaps_left_and_right():
    """A genome with neurons 0↔1 and 8↔9 swapped, on the mirrored light, runs the mirror image."""
    genome = random_genome(21)
    perm = np.array([1, 0, 2, 3, 4, 5, 6, 7, 9, 8])
    mirrored = Genome.from_arrays(genome.tau[perm], genome.bias[perm], genome.weights[np.ix_(perm, perm)])
    for kind in KINDS:
        a = simulate(genome, [(1.2, 2.0)], interference=kind, lam=0.5, duration=5)
        b = simulate(mirrored, [(-1.2, 2.0)], interference=kind, lam=0.5, duration=5)
        close = dict(rtol=0, atol=1e-9)
        np.testing.assert_allclose(b.column("x"), -a.column("x"), **close)
        np.testing.assert_allclose(b.column("y"), a.column("y"), **close)
        np.testing.assert_allclose(b.column("alpha"), math.pi - a.column("alpha"), **close)
        for left, right in [("env_left", "env_right"), ("psi_left", "psi_right"),
                            ("motor_left", "motor_right"), ("n0", "n1"), ("n8", "n9")]:
            np.testing.assert_allclose(b.column(left), a.column(right), err_msg=left, **close)


# --- null checks -------------------------------------------------------------------------------

def test_interference_lesions_change_nothing_when_lambda_is_zero():
    genome = random_genome(9)
    intact = simulate(genome, "clock", interference="squared", lam=0.0, duration=5)
    lesioned = simulate(genome, "clock", interference="squared", lam=0.0, duration=5,
                        lesions=frozenset({"interference-left", "interference-right"}))
    for name in ("x", "y", "alpha", "motor_left", "motor_right", "input_left", "input_right"):
        np.testing.assert_array_equal(intact.column(name), lesioned.column(name))
    assert np.any(intact.column("psi_left") != lesioned.column("psi_left"))


def test_probe_on_a_sensor_that_leads_nowhere_changes_nothing_downstream():
    genome = random_genome(13)
    weights = genome.weights.copy()
    weights[:, 0] = 0.0  # neuron 0 (left input) feeds no one
    deaf = Genome.from_arrays(genome.tau, genome.bias, weights)
    plain = simulate(deaf, [(2.0, 1.0)], interference="sigmoid", lam=0.5, duration=5)
    probed = simulate(deaf, [(2.0, 1.0)], interference="sigmoid", lam=0.5, duration=5,
                      probes=(Probe("left", "square", 1.0, 2.0, 3.0),))
    assert np.any(plain.column("n0") != probed.column("n0"))
    for name in ("x", "y", "alpha", "motor_left", "motor_right", "n8", "n9", "env_right"):
        np.testing.assert_array_equal(plain.column(name), probed.column(name))


def test_same_inputs_same_outputs():
    a = simulate(random_genome(2), "clock", interference="sinusoidal", lam=0.5, duration=3)
    b = simulate(random_genome(2), "clock", interference="sinusoidal", lam=0.5, duration=3)
    np.testing.assert_array_equal(a.data, b.data)


# --- the batched scorer against the recorder and the baseline -------------------------------------

def _population(n, seed0=0):
    return Population(tuple(random_genome(seed0 + s) for s in range(n)))


@pytest.mark.parametrize("kind", KINDS)
def test_scoring_kernel_matches_record_kernel(kind):
    population = _population(7, seed0=30)
    lesions = frozenset({"interference-right", "environment-left"})
    table = fitness_table(population, "clock", interference=kind, lam=0.5, duration=20, lesions=lesions)
    for p, genome in enumerate(population):
        run = simulate(genome, "clock", interference=kind, lam=0.5, duration=20, lesions=lesions,
                       record_every=50)
        np.testing.assert_allclose(table[p], run.fitness, rtol=1e-9)


@pytest.mark.parametrize("kind", KINDS)
def test_scoring_kernel_matches_straightforward_baseline(kind):
    population = _population(10, seed0=50)
    tau, bias, weights = population.arrays()
    lights = clock_lights()
    genome_of_trial = np.repeat(np.arange(10), 12)
    trial_lights = np.ascontiguousarray(np.tile(lights, (10, 1)))
    gains = np.ones(2)
    args = (tau, bias, weights, genome_of_trial, trial_lights, KINDS.index(kind), 0.5, 3000, gains, gains,
            DEFAULT_PARAMS)
    np.testing.assert_allclose(kernels.score_trials(*args), baseline_score_trials(*args), rtol=1e-9)


def test_scoring_is_the_same_on_one_thread_and_two():
    population = _population(6, seed0=70)
    before = numba.get_num_threads()
    try:
        numba.set_num_threads(1)
        one = fitness_table(population, "clock", interference="sigmoid", lam=0.5, duration=5)
        numba.set_num_threads(min(2, numba.config.NUMBA_NUM_THREADS))
        two = fitness_table(population, "clock", interference="sigmoid", lam=0.5, duration=5)
    finally:
        numba.set_num_threads(before)
    np.testing.assert_array_equal(one, two)


def test_a_trial_scores_the_same_alone_or_in_a_block():
    """Blocks are padded: a short last block must not change any trial's fitness."""
    population = _population(kernels.LANES // 12 + 2, seed0=90)
    together = fitness_table(population, "clock", interference="squared", lam=0.5, duration=4)
    alone = fitness_table(population[3], [(x, y) for x, y in clock_lights()[5:6]],
                          interference="squared", lam=0.5, duration=4)
    assert together[3, 5] == alone[0, 0]


def test_record_kernel_equals_its_python_function():
    genome = random_genome(17)
    args = (genome.tau, genome.bias, genome.weights, np.array([[1.0, 2.0]]), 3, 0.5, 40, 1,
            np.ones(2), np.array([1.0, 0.0]), np.zeros((2, 41)), DEFAULT_PARAMS)
    jitted = kernels.record_trials(*args)
    no_extras = (np.zeros((1, 2, 1)), np.zeros(2), np.full((1, 10), np.nan), 41, kernels.NO_TABLE)
    plain = kernels._record_kernel.py_func(*args, *no_extras)
    for a, b in zip(jitted, plain, strict=True):
        np.testing.assert_allclose(a, b, rtol=1e-13, atol=1e-15)


def test_recording_every_nth_sample_keeps_the_same_run():
    genome = random_genome(19)
    full = simulate(genome, "clock", interference="squared", lam=0.5, duration=2)
    thin = simulate(genome, "clock", interference="squared", lam=0.5, duration=2, record_every=10)
    np.testing.assert_array_equal(thin.data, full.data[:, ::10])
    np.testing.assert_array_equal(thin.fitness, full.fitness)
    np.testing.assert_array_equal(thin.final, full.final)


def test_all_lesion_names_are_accepted():
    run = simulate(random_genome(1), "clock", interference="squared", lam=0.5, duration=1,
                   lesions=frozenset(LESIONS))
    assert np.all(run.column("env_left") == 0)
    assert np.all(run.column("psi_right") == 0)


@pytest.mark.parametrize("every", [1, 7, 10])
def test_fast_trace_follows_the_recorded_run(every):
    genome = random_genome(23)
    lesions = frozenset({"interference-left"})
    full = simulate(genome, "clock", interference="sinusoidal", lam=0.5, duration=3.05, lesions=lesions)
    thin = trace(genome, "clock", interference="sinusoidal", lam=0.5, duration=3.05, lesions=lesions,
                 record_every=every)
    index = np.minimum(np.arange(thin.t.size) * every, full.t.size - 1)
    assert index[-1] == full.t.size - 1  # the last sample is always kept
    np.testing.assert_allclose(thin.t, full.t[index], rtol=0, atol=1e-12)
    for name in ("x", "y", "alpha", "motor_left", "motor_right"):
        np.testing.assert_allclose(thin.column(name), full.column(name)[:, index], rtol=0, atol=1e-9,
                                   err_msg=name)
    np.testing.assert_allclose(thin.fitness, full.fitness, rtol=1e-9)
    np.testing.assert_allclose(thin.final_distance, full.final_distance, rtol=1e-9)
