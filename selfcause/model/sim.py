"""The Python front of the model: checked conditions in, named results out.

    >>> from selfcause import load_genome, simulate
    >>> run = simulate(load_genome("data/populations/ancestor.json"), "clock",
    ...                interference="squared", lam=0.5, duration=50)
    >>> run.to_frame()            # one row per light and sample
    >>> run.final_distance        # (12,) distance to each light at t = T
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass, replace

import numpy as np

from selfcause import kernels
from selfcause.core.checked import finite as finite
from selfcause.core.params import N_NEURONS
from selfcause.genomes.types import Genome, Population
from selfcause.model.conditions import CUSTOM_KIND as CUSTOM_KIND
from selfcause.model.conditions import MAX_DURATION as MAX_DURATION
from selfcause.model.conditions import Condition, as_lights
from selfcause.model.conditions import parse_lights as parse_lights
from selfcause.model.interventions import LESIONS as LESIONS
from selfcause.model.interventions import NEURON_LESION as NEURON_LESION
from selfcause.model.interventions import PROBE_KINDS as PROBE_KINDS
from selfcause.model.interventions import REPLAY_MODES as REPLAY_MODES
from selfcause.model.interventions import SIDES as SIDES
from selfcause.model.interventions import NeuronLesion as NeuronLesion
from selfcause.model.interventions import Probe, Replay, kernel_extras

# Condition and what it holds (lesions, probes, replays) are checked in conditions.py and
# interventions.py; this module runs them. Their names stay importable from here, as ever.


def _condition(condition: Condition | None, overrides: dict) -> Condition:
    if condition is None:
        return Condition(**overrides)
    return replace(condition, **overrides) if overrides else condition


@dataclass(frozen=True)
class Trajectories:
    """What `simulate` recorded: data[light, sample, column], time first within a light.

    The model's record, which draws nothing: ``selfcause.simulate`` returns a
    :class:`selfcause.notebook.Run`, a Trajectories with ``plot()`` and ``plot_timeseries()``."""

    condition: Condition
    lights: np.ndarray
    labels: np.ndarray
    data: np.ndarray
    fitness: np.ndarray
    final: np.ndarray
    columns: tuple = kernels.RECORD_COLUMNS

    def __repr__(self) -> str:  # one line: the numbers are run.data, run.column(name), run.to_frame()
        from selfcause.core.reprs import trajectories_line

        return trajectories_line(self)

    def _repr_html_(self) -> str:
        from selfcause.core.reprs import trajectories_html

        return trajectories_html(self)

    def column(self, name: str) -> np.ndarray:
        """(n_lights, n_samples) values of one recorded variable."""
        return self.data[:, :, self.columns.index(name)]

    @property
    def t(self) -> np.ndarray:
        return self.data[0, :, 0]

    @property
    def mean_fitness(self) -> float:
        return float(self.fitness.mean())

    @property
    def final_distance(self) -> np.ndarray:
        """Distance from the robot's centre to each light after the last update."""
        return np.hypot(self.final[:, 0] - self.lights[:, 0], self.final[:, 1] - self.lights[:, 1])

    def distance(self, samples: slice = slice(None)) -> np.ndarray:
        """(n_lights, n_samples) distance from the robot's centre to its light (of ``samples``
        alone, given a slice of them)."""
        return np.hypot(self.column("x")[:, samples] - self.lights[:, :1],
                        self.column("y")[:, samples] - self.lights[:, 1:])

    def to_frame(self):
        """A pandas DataFrame: light, light_x, light_y, then every recorded column."""
        import pandas as pd

        n_lights, n_samples, _ = self.data.shape
        frame = pd.DataFrame(self.data.reshape(n_lights * n_samples, -1), columns=list(self.columns))
        frame.insert(0, "light", np.repeat(self.labels, n_samples))
        frame.insert(1, "light_x", np.repeat(self.lights[:, 0], n_samples))
        frame.insert(2, "light_y", np.repeat(self.lights[:, 1], n_samples))
        return frame


def simulate(genome: Genome, lights="clock", condition: Condition | None = None, *,
             record_every: int = 1, **overrides) -> Trajectories:
    """Run one genome on each light and record every variable.

    condition or keyword overrides (interference, lam, duration, lesions,
    probes, light_on) say how; record_every thins the recording (every sample
    is still simulated).
    """
    cond = _condition(condition, overrides)
    xy, labels = as_lights(lights)
    if int(record_every) < 1:
        raise ValueError(f"record_every: must be >= 1, got {record_every}")
    extras = _replay_and_clamps(genome, xy, labels, cond) if cond.needs_recording else {}
    rec, fitness, final = kernels.record_trials(
        genome.tau, genome.bias, genome.weights, xy, cond.kind_code, cond.lam, cond.n_steps,
        int(record_every), cond.env_gain(), cond.psi_gain(), cond.probe_array(), cond.params,
        psi_table=cond.psi_table(), **extras)
    return Trajectories(cond, xy, labels, rec, fitness, final)


def neuron_outputs(genome: Genome, run: Trajectories) -> np.ndarray:
    """(n_lights, n_samples, N) outputs σ(y_i + β_i) of a recorded run (from its neuron states).

    Their means are what a neuron clamped to 'mean' is held at, so e^x is selfcause.kernels.elementary's
    (the same bits on every CPU; numpy's exp depends on its SIMD level)."""
    from selfcause.kernels.elementary import exp

    states = np.stack([run.column(f"n{i}") for i in range(N_NEURONS)], axis=2)
    return 1.0 / (1.0 + exp(-(states + genome.bias)))


SOURCE_CHUNK_BYTES = 64 * 2**20
"""The run replays and mean clamps are read from is recorded a few lights at a time, within this."""


def _read_source(genome: Genome, xy, cond: Condition) -> tuple[np.ndarray, np.ndarray]:
    """(ψ (2, n_lights, K + 1), mean output σ(y_i + β_i) over every sample (n_lights, N)) of a run."""
    n_lights, n_samples = xy.shape[0], cond.n_steps + 1
    per_light = n_samples * kernels.N_RECORD_COLUMNS * 8
    chunk = max(1, SOURCE_CHUNK_BYTES // per_light)
    psi = np.empty((2, n_lights, n_samples))
    mean_output = np.empty((n_lights, N_NEURONS))
    for start in range(0, n_lights, chunk):
        part = slice(start, min(n_lights, start + chunk))
        run = simulate(genome, xy[part], cond)
        psi[0, part], psi[1, part] = run.column("psi_left"), run.column("psi_right")
        mean_output[part] = neuron_outputs(genome, run).mean(axis=1)
    return psi, mean_output


def _replay_and_clamps(genome: Genome, xy, labels, cond: Condition) -> dict:
    """The record kernel's replay and clamp arrays, read from the run without them (a run that
    only holds constant:V replays needs no such run)."""
    if cond.neuron_lesions() or any(r.needs_recording for r in cond.replays):
        psi_of, mean_output = _read_source(genome, xy, cond.without_extensions())
    else:
        psi_of = np.zeros((2, xy.shape[0], cond.n_steps + 1))
        mean_output = np.zeros((xy.shape[0], N_NEURONS))
    return kernel_extras(cond, psi_of, mean_output, labels)


def trace(genome: Genome, lights="clock", condition: Condition | None = None, *, record_every: int = 10,
          **overrides) -> Trajectories:
    """A fast, thin `simulate`: only t, x, y, α, m_L and m_R, every record_every-th sample.

    Runs the batched SIMD kernel (about three times the speed of simulate), for
    long runs of many lights where only the paths and motors are shown. The
    last sample (t = T) is always kept. Probes are not supported here.
    """
    cond = _condition(condition, overrides)
    if cond.probes:
        raise ValueError("probes: trace() runs without probes; use simulate() for probe experiments")
    if cond.needs_recording:
        raise ValueError("replays and neuron lesions: trace() runs without them; use simulate()")
    every = int(record_every)
    if every < 1:
        raise ValueError(f"record_every: must be >= 1, got {record_every}")
    xy, labels = as_lights(lights)
    n = xy.shape[0]
    fitness, data = kernels.trace_trials(genome.tau[None], genome.bias[None], genome.weights[None],
                                         np.zeros(n, dtype=np.int64), np.ascontiguousarray(xy),
                                         cond.kind_code, cond.lam, cond.n_steps, every, cond.env_gain(),
                                         cond.psi_gain(), cond.params, _lanes(n), psi_table=cond.psi_table())
    steps = np.minimum(np.arange(data.shape[1]) * every, cond.n_steps)
    t = np.broadcast_to((steps * cond.params.dt)[None, :, None], (n, data.shape[1], 1))
    return Trajectories(cond, xy, labels, np.concatenate([t, data], axis=2), fitness,
                        data[:, -1, :3].copy(), ("t", *kernels.TRACE_COLUMNS))


def _lanes(n_trials: int) -> int:
    import numba

    return kernels.block_lanes(n_trials, numba.get_num_threads())


def _population_arrays(population) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    if isinstance(population, Genome):
        return population.tau[None], population.bias[None], population.weights[None]
    if isinstance(population, Population):
        return population.arrays()
    tau, bias, weights = population
    return (np.ascontiguousarray(tau, dtype=float), np.ascontiguousarray(bias, dtype=float),
            np.ascontiguousarray(weights, dtype=float))


def fitness_table(population, lights="clock", condition: Condition | None = None,
                  **overrides) -> np.ndarray:
    """(P, n_lights) fitness of every genome on every light (lower is better).

    population: a Population, a Genome, or arrays (tau (P,N), bias (P,N), weights (P,N,N)).
    Runs the batched parallel kernel; probes are not supported here (use simulate).
    """
    cond = _condition(condition, overrides)
    if cond.probes:
        raise ValueError("probes: scoring runs without probes; use simulate() for probe experiments")
    if cond.needs_recording:
        raise ValueError("replays and neuron lesions: scoring runs without them; use simulate()")
    tau, bias, weights = _population_arrays(population)
    xy, _ = as_lights(lights)
    n_pop, n_lights = tau.shape[0], xy.shape[0]
    genome_of_trial = np.repeat(np.arange(n_pop), n_lights)
    trial_lights = np.ascontiguousarray(np.tile(xy, (n_pop, 1)))
    fitness = kernels.score_trials(tau, bias, weights, genome_of_trial, trial_lights, cond.kind_code,
                                   cond.lam, cond.n_steps, cond.env_gain(), cond.psi_gain(), cond.params,
                                   _lanes(genome_of_trial.size), psi_table=cond.psi_table())
    return fitness.reshape(n_pop, n_lights)


def evaluate(population, lights="clock", condition: Condition | None = None, **overrides) -> np.ndarray:
    """(P,) mean fitness over the lights of every genome, in population order."""
    return fitness_table(population, lights, condition, **overrides).mean(axis=1)


def warm_up() -> None:
    """Compile (or load from Numba's cache) every kernel, so no user waits for it.

    Through the public functions, with a real (read-only) Genome and a Population,
    because Numba compiles read-only and writable arrays separately.
    """
    weights = np.zeros((10, 10))
    genome = Genome.from_arrays(np.ones(10), np.zeros(10), weights)
    probe = (Probe("left", "square", 0.0, 0.01, 1.0),)
    simulate(genome, [(1.0, 1.0)], Condition(duration=0.02, probes=probe))
    trace(genome, [(1.0, 1.0)], Condition(duration=0.02), record_every=1)
    fitness_table(Population((genome,)), [(1.0, 1.0)], Condition(duration=0.02))
    from selfcause.kernels.thinning import simplify, simplify_rows  # the figures' line thinning (kernels too)

    simplify(np.arange(3.0), np.zeros(3), 0.1)
    simplify_rows(np.arange(6.0).reshape(2, 3), np.zeros((2, 3)), 0.1)
    from selfcause.kernels import elementary  # a custom ψ's functions, the probes' and the clamps' exp

    elementary.warm_up()


__all__: Sequence[str] = (
    "LESIONS",
    "MAX_DURATION",
    "PROBE_KINDS",
    "Condition",
    "NeuronLesion",
    "Probe",
    "Replay",
    "Trajectories",
    "as_lights",
    "evaluate",
    "fitness_table",
    "neuron_outputs",
    "parse_lights",
    "simulate",
    "trace",
    "warm_up",
)

