"""Bit-for-bit pins of today's kernels, so extending them (replay, neuron clamps, per-trial λ,
a tabulated ψ) cannot change a single number of the built-in conditions.

The digests were computed with main's code at ac71c69, before any of those extensions: the
census of 150 runs started with that code is resumed with the extended one, so every
simulated number, fitness and trace of the built-in kinds, lesions and probes must stay
exactly what it was. A failure here means a kernel change altered existing results.

Two cases were pinned again, once (issue 22): ``probes`` and ``dark``. Their probe waveforms
were computed with numpy's exp, which numpy dispatches to SIMD code chosen by the CPU (AVX2,
AVX-512/SVML), so their digests depended on the machine: ac71c69's failed on an AMD EPYC with
AVX2 and no AVX-512. The waveforms now use selfcause.kernels.elementary's exp (the same bits on
every CPU; tests/test_same_numbers.py checks), whose last bits differ from numpy's. Nothing
else moved: the built-in kinds without probes, the lesions and the GA never called numpy's
exp, sin or tanh on a value a kernel reads.
"""

from __future__ import annotations

import hashlib

import numpy as np
import pytest

from selfcause import Condition, Probe, load_genome, load_population
from selfcause.model.sim import fitness_table, simulate, trace

POP = "data/populations/"


def digest(*arrays) -> str:
    h = hashlib.sha256()
    for a in arrays:
        h.update(np.ascontiguousarray(a, dtype=np.float64).tobytes())
    return h.hexdigest()[:32]


PROBE = (Probe("right", "spike-and-plateau", 4.0, 0.5, 1.0), Probe("left", "square", 2.0, 1.0, 0.7))
CASES = {
    "none": ("control.json", Condition("none", 0.5, 15.0)),
    "sigmoid": ("sigmoid.json", Condition("sigmoid", 0.5, 15.0)),
    "squared": ("squared.json", Condition("squared", 0.5, 20.0)),
    "sinusoidal": ("sinusoidal.json", Condition("sinusoidal", 0.5, 20.0)),
    "lesions": ("squared.json", Condition("squared", 0.5, 20.0,
                                          lesions=frozenset({"interference-left", "environment-right"}))),
    "probes": ("sinusoidal.json", Condition("sinusoidal", 0.3, 12.0, probes=PROBE)),
    "dark": ("sigmoid.json", Condition("sigmoid", 0.5, 12.0, probes=PROBE, light_on=False)),
}

# probes and dark: pinned again with selfcause.kernels.elementary's exp in the waveform (see above).
SIMULATE = {'none': '52edf4b0358407e1a2e810e737a91622', 'sigmoid': 'd7812e9fcbe0bc156f4f3dba95061776',
            'squared': '9caef8ba72845bb4468f2d0be59a3d0e', 'sinusoidal': '4742e2523ec2058ca55accd82bb785f7',
            'lesions': 'd3572df8e465168aa027089201c1f73d', 'probes': '82fefa2e5977fdee73b74c261b61fd83',
            'dark': '19007d2019705c4bc387d2ff48669d9c'}
SCORE = {'none': '3caccc524b0e993e82db9cb75008e2b3', 'sigmoid': '17146e2e20ba532fc5ad2121692d2457',
         'squared': '2e519787a3507fda694396a1a4313caf', 'sinusoidal': 'e71cb3659fd19a8fa96bea3edae02bfe',
         'lesions': '382d7979b6c6974e6c736af5418089bc'}
TRACE = {'none': '8695defcb5818f307d30b9312a26d933', 'sigmoid': '6a498f82f300982dab1b0b6bc2859100',
         'squared': '50e25a1e1b1240c86c8a48055dfb9e3d', 'sinusoidal': 'cd37309708ce63d7a9715dfedc5657bd',
         'lesions': '8d51f65ba921295fb39fa43fe52c032d'}
GA = {'none': 'aa86bb6823fe2378aeaf5210f305aefc', 'sigmoid': '695476f685c9722c4c00b6293fc50b01',
      'squared': '40fd8215ab382f13081838ca87083220', 'sinusoidal': '44749d880787ae2b6fdf9fd339448afd'}
GA_T = {"none": 10.0, "sigmoid": 10.0, "squared": 20.0, "sinusoidal": 20.0}


@pytest.mark.parametrize("name", sorted(SIMULATE))
def test_simulate_is_bit_for_bit_what_main_computed(name):
    file, cond = CASES[name]
    run = simulate(load_genome(POP + file), "clock", cond)
    assert digest(run.data, run.fitness, run.final) == SIMULATE[name]


@pytest.mark.parametrize("name", sorted(SCORE))
def test_population_scores_and_traces_are_bit_for_bit_what_main_computed(name):
    file, cond = CASES[name]
    assert digest(fitness_table(load_population(POP + file), "clock", cond)) == SCORE[name]
    t = trace(load_genome(POP + file), "clock", cond, record_every=7)
    assert digest(t.data, t.fitness) == TRACE[name]


@pytest.mark.parametrize("kind", sorted(GA))
def test_four_ga_generations_are_bit_for_bit_what_main_computed(kind):
    from selfcause.evolution import ga
    from selfcause.evolution.evolve import condition_score

    state = ga.state_from_population(load_population(POP + "squared.json"), 11)
    history = ga.run(state, condition_score(Condition(kind, 0.5, GA_T[kind])), 4)
    assert digest(state.tau, state.bias, state.weights, [h.best for h in history],
                  [h.mean for h in history]) == GA[kind]
