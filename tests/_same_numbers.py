"""The numbers tests/test_same_numbers.py compares across CPU settings.

Run as a script (``python tests/_same_numbers.py``) in a child process whose environment hides CPU
features from numpy, Numba or the C library, it prints one JSON object: every case's digest and
what the child's numpy, Numba and C library actually used. The parent calls :func:`digests` in
its own, default, process and compares.

A digest's name says what computes it, since not everything is independent of the C library:
``input:`` what selfcause computes before a kernel runs (ψ tables, probe waveforms), ``batch:``
the scoring kernel (vmath's own exp and sin/cos), ``record:`` the record kernel behind simulate()
(Numba's math.exp/sin/cos, which call the C library) and ``ga:`` evolutions (their lights come
from Python's math, the C library too).
"""

from __future__ import annotations

import json
import math
import os
import sys
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parent))  # test_pinned, when run as a script

CUSTOM_PSI = "0.5*(1+tanh(10*(abs(m)-0.4)))"
"""The custom ψ measured to change with NPY_DISABLE_CPU_FEATURES (numpy's tanh)."""
PSI_TABLES = (CUSTOM_PSI, "1/(1 + exp(-50*(abs(m) - 0.5)))", "(sin(8*m) + 1)/2", "(cos(3*m) + 1)/2",
              "log(2 + m)/log(3)", "sqrt(2 + m)*0.5 - 0.3", "abs(m)**1.5", "0.9*abs(m)**3", "abs(m)**2")
"""One expression per function of the ψ language (and ** with integer and fractional exponents)."""
LIBM_PROBE = 6.858307049559322
"""An argument whose math.exp glibc rounds differently with and without FMA (its last bit)."""


def _probes():
    from selfcause import Probe

    return tuple(Probe(side, kind, onset, duration, 0.8)
                 for side in ("left", "right")
                 for kind, onset, duration in (("spike", 0.7, 0.37), ("plateau", 1.3, 0.9),
                                               ("spike-and-plateau", 2.1, 0.113), ("square", 0.2, 1.7)))


def digests() -> dict:
    """{name: digest} of every case: test_pinned's, a custom ψ's and the inputs of the kernels."""
    from test_pinned import CASES, GA, GA_T, POP, SCORE, SIMULATE, TRACE, digest

    from selfcause import Condition, load_genome, load_population
    from selfcause.evolution import ga
    from selfcause.evolution.evolve import condition_score
    from selfcause.model.psi import tabulate
    from selfcause.model.sim import fitness_table, simulate, trace

    out = {}
    for name in SIMULATE:
        file, cond = CASES[name]
        run = simulate(load_genome(POP + file), "clock", cond)
        out[f"record:{name}"] = digest(run.data, run.fitness, run.final)
    for name in SCORE:
        file, cond = CASES[name]
        out[f"batch:score:{name}"] = digest(fitness_table(load_population(POP + file), "clock", cond))
    for name in TRACE:
        file, cond = CASES[name]
        run = trace(load_genome(POP + file), "clock", cond, record_every=7)
        out[f"batch:trace:{name}"] = digest(run.data, run.fitness)
    custom = Condition("custom", 0.5, 12.0, psi=CUSTOM_PSI)
    for kind in (*GA, "custom"):
        state = ga.state_from_population(load_population(POP + "squared.json"), 11)
        cond = custom if kind == "custom" else Condition(kind, 0.5, GA_T[kind])
        history = ga.run(state, condition_score(cond), 4)
        out[f"ga:{kind}"] = digest(state.tau, state.bias, state.weights, [h.best for h in history],
                                   [h.mean for h in history])
    run = simulate(load_genome(POP + "sigmoid.json"), "clock", custom)
    out["record:custom"] = digest(run.data, run.fitness, run.final)
    out["batch:score:custom"] = digest(fitness_table(load_population(POP + "sigmoid.json"), "clock", custom))
    run = trace(load_genome(POP + "sigmoid.json"), "clock", custom, record_every=7)
    out["batch:trace:custom"] = digest(run.data, run.fitness)
    clamped = Condition("squared", 0.5, 12.0, lesions=frozenset({"neuron:3=mean", "neuron:6=mean"}))
    run = simulate(load_genome(POP + "squared.json"), "clock", clamped)
    out["record:neuron-mean"] = digest(run.data, run.fitness, run.final)
    for text in PSI_TABLES:
        out[f"input:psi:{text}"] = digest(tabulate(text))
    out["input:probes"] = digest(Condition("none", 0.0, 9.0, probes=_probes()).probe_array())
    run = simulate(load_genome(POP + "control.json"), "clock", Condition("none", 0.0, 9.0, probes=_probes()))
    out["record:all-probes"] = digest(run.data, run.fitness, run.final)
    return out


def environment() -> dict:
    """What this process computes with: numpy's enabled CPU features, Numba's CPU and the C library's exp."""
    import numba
    from numpy._core import _multiarray_umath as umath

    return {"numpy_features": sorted(k for k, on in umath.__cpu_features__.items() if on),
            "numba_cpu": numba.config.CPU_NAME or "host",
            "libm_exp": math.exp(LIBM_PROBE).hex(),
            "env": {k: os.environ.get(k) for k in ("NPY_DISABLE_CPU_FEATURES", "NUMBA_CPU_NAME",
                                                   "GLIBC_TUNABLES")}}


if __name__ == "__main__":
    print(json.dumps({"digests": digests(), "environment": environment()}))
