"""The Python front of the model: checked conditions in, named results out.

    >>> from selfcause import load_genome, simulate
    >>> run = simulate(load_genome("data/populations/ancestor.json"), "clock",
    ...                interference="squared", lam=0.5, duration=50)
    >>> run.to_frame()            # one row per light and sample
    >>> run.final_distance        # (12,) distance to each light at t = T
"""

from __future__ import annotations

import math
from collections.abc import Iterable, Sequence
from dataclasses import dataclass, field, replace

import numpy as np

from . import kernels
from .genome import Genome, Population
from .lights import clock_lights
from .params import (
    CUSTOM,
    DEFAULT_PARAMS,
    INTERFERENCE_KINDS,
    N_NEURONS,
    ModelParams,
    interference_code,
    n_updates,
)
from .psi import check as check_psi
from .psi import tabulate as tabulate_psi

CUSTOM_KIND = "custom"
"""The interference name of a user's ψ(m), given by its expression (Condition.psi)."""

MAX_DURATION = 10_000.0
"""Longest trial accepted (10^6 Euler steps), so a typo cannot hang a server."""

LESIONS = ("interference-left", "interference-right", "environment-left", "environment-right")
"""interference-X: ψ = 0 on side X. environment-X: s = 0 on side X (the light is invisible to it)."""

PROBE_KINDS = ("spike", "plateau", "spike-and-plateau", "square")
SIDES = ("left", "right")
REPLAY_MODES = ("own", "yoked", "delayed")
NEURON_LESION = "neuron:"
"""Prefix of a neuron lesion, 'neuron:I=mean' or 'neuron:I=VALUE', optionally '@T' (from time T on)."""


@dataclass(frozen=True)
class NeuronLesion:
    """Neuron `neuron`'s output σ(y + β) held at `value` (a number in [0, 1], or 'mean': its mean
    over the intact run of the same light) from time `onset` on."""

    neuron: int
    value: object
    onset: float = 0.0

    @classmethod
    def parse(cls, text: str) -> NeuronLesion:
        body = text[len(NEURON_LESION):] if text.startswith(NEURON_LESION) else text
        where, _, onset = body.partition("@")
        index, eq, value = where.partition("=")
        if not eq:
            raise ValueError(f"lesion: expected neuron:I=mean or neuron:I=VALUE[@T], got {text!r}")
        try:
            neuron = int(index)
        except ValueError:
            raise ValueError(f"lesion {text!r}: neuron number must be 0..9, got {index!r}") from None
        if not 0 <= neuron < N_NEURONS:
            raise ValueError(f"lesion {text!r}: neuron number must be 0..9, got {neuron}")
        if value.strip() != "mean":
            value = _finite(f"lesion {text!r}: value", value)
            if not 0.0 <= value <= 1.0:
                raise ValueError(f"lesion {text!r}: an output σ(y + β) lies in [0, 1], got {value:g}")
        else:
            value = "mean"
        start = _finite(f"lesion {text!r}: onset", onset) if onset else 0.0
        if start < 0:
            raise ValueError(f"lesion {text!r}: onset must be >= 0, got {start:g}")
        return cls(neuron, value, start)

    def text(self) -> str:
        value = self.value if self.value == "mean" else f"{self.value:g}"
        return f"{NEURON_LESION}{self.neuron}={value}" + (f"@{self.onset:g}" if self.onset else "")


@dataclass(frozen=True)
class Replay:
    """One sensor's ψ replayed from a recording instead of computed from its motor.

    own: the same light's recording (reproduces the intact run exactly); yoked: the
    recording of light `light`'s trial (same stimulation, not caused by this robot's
    movement), or with `offset` k > 0 ('yoked:+k'), each light takes the recording of the
    light k places further on (cyclically: on the clock, +6 is the opposite light);
    delayed: the own recording shifted by `delay` (ψ'(t) = ψ(max(0, t − δ))).
    The recording is the run in the same condition without replays and neuron lesions.
    """

    side: str
    mode: str
    light: int = 0
    delay: float = 0.0
    offset: int = 0

    def __post_init__(self):
        if self.side not in SIDES:
            raise ValueError(f"replay side: expected left or right, got {self.side!r}")
        if self.mode not in REPLAY_MODES:
            raise ValueError(f"replay: expected own, yoked:LIGHT or delayed:DT, got {self.mode!r}")
        delay = _finite("replay delay", self.delay)
        if self.mode == "delayed" and not delay > 0:
            raise ValueError(f"replay delay: must be > 0, got {delay:g}")
        object.__setattr__(self, "delay", delay)
        object.__setattr__(self, "light", int(self.light))
        object.__setattr__(self, "offset", int(self.offset))
        if self.mode == "yoked" and (self.light < 1) == (self.offset < 1):
            raise ValueError("replay yoked: give a light number >= 1 (yoked:3) or an offset >= 1 (yoked:+6)")

    @classmethod
    def parse(cls, text: str) -> Replay:
        """From 'SIDE,own', 'SIDE,yoked:LIGHT' or 'SIDE,delayed:DT', e.g. 'left,delayed:0.5'."""
        side, comma, how = (part.strip() for part in text.partition(","))
        if not comma:
            raise ValueError(f"replay: expected SIDE,own|yoked:LIGHT|delayed:DT, got {text!r}")
        mode, _, arg = how.partition(":")
        if mode == "own":
            return cls(side, mode)
        if mode == "yoked":
            try:
                if arg.startswith("+"):
                    return cls(side, mode, offset=int(arg[1:]))
                return cls(side, mode, light=int(arg))
            except ValueError:
                raise ValueError(f"replay {text!r}: yoked needs a light number or an offset, "
                                 "e.g. yoked:3 or yoked:+6") from None
        if mode == "delayed":
            return cls(side, mode, delay=_finite(f"replay {text!r}: delay", arg))
        return cls(side, mode)  # raises the one-line message

    def text(self) -> str:
        if self.mode == "yoked":
            return f"{self.side},yoked:" + (f"+{self.offset}" if self.offset else f"{self.light}")
        if self.mode == "delayed":
            return f"{self.side},delayed:{self.delay:g}"
        return f"{self.side},own"


def _finite(name: str, value) -> float:
    try:
        number = float(value)
    except (TypeError, ValueError):
        raise ValueError(f"{name}: expected a number, got {value!r}") from None
    if not math.isfinite(number):
        raise ValueError(f"{name}: expected a finite number, got {value!r}")
    return number


@dataclass(frozen=True)
class Probe:
    """An artificial stimulus p(t) added to one sensor's environmental stimulation.

    With u = t − onset, A = amplitude, d = duration, p = 0 before the onset and
    after it: square A while u < d (then 0); spike A·e^(−u/d); plateau
    A·min(1, u/d) (a ramp over d, then on for good); spike-and-plateau
    A·(1 + e^(−u/d))/2 (jumps to A, relaxes to A/2 and stays).
    """

    side: str
    kind: str
    onset: float
    duration: float
    amplitude: float

    def __post_init__(self):
        if self.side not in SIDES:
            raise ValueError(f"probe side: expected left or right, got {self.side!r}")
        if self.kind not in PROBE_KINDS:
            raise ValueError(f"probe kind: expected one of {', '.join(PROBE_KINDS)}, got {self.kind!r}")
        for name in ("onset", "duration", "amplitude"):
            object.__setattr__(self, name, _finite(f"probe {name}", getattr(self, name)))
        if self.onset < 0:
            raise ValueError(f"probe onset: must be >= 0, got {self.onset:g}")
        if self.duration <= 0:
            raise ValueError(f"probe duration: must be > 0, got {self.duration:g}")

    @classmethod
    def parse(cls, text: str) -> Probe:
        """From 'SIDE,KIND,ONSET,DURATION,AMPLITUDE', e.g. 'right,spike-and-plateau,8,0.5,1'."""
        parts = [p.strip() for p in text.split(",")]
        if len(parts) != 5:
            raise ValueError(f"probe: expected SIDE,KIND,ONSET,DURATION,AMPLITUDE, got {text!r}")
        return cls(parts[0], parts[1], *parts[2:])

    def values(self, t: np.ndarray) -> np.ndarray:
        """p(t) at the times t."""
        u = np.asarray(t, dtype=float) - self.onset
        on = u >= 0
        a, d = self.amplitude, self.duration
        if self.kind == "square":
            p = np.where(on & (u < d), a, 0.0)
        elif self.kind == "spike":
            p = a * np.exp(-np.maximum(u, 0.0) / d)
        elif self.kind == "plateau":
            p = a * np.minimum(1.0, np.maximum(u, 0.0) / d)
        else:
            p = a * (1.0 + np.exp(-np.maximum(u, 0.0) / d)) / 2.0
        return np.where(on, p, 0.0)


@dataclass(frozen=True)
class Condition:
    """Everything about a trial except the genome and the light: checked on construction."""

    interference: str = "none"
    lam: float = 0.0
    duration: float = 10.0
    lesions: frozenset = field(default_factory=frozenset)
    probes: tuple = ()
    light_on: bool = True
    params: ModelParams = DEFAULT_PARAMS
    replays: tuple = ()
    """Replay objects, at most one per side (simulate only)."""
    psi: str = ""
    """The expression of ψ(m) when interference is 'custom' (selfcause.psi), else empty."""

    def __post_init__(self):
        if self.interference == CUSTOM_KIND:
            object.__setattr__(self, "psi", check_psi(self.psi))
        elif self.psi:
            raise ValueError(f"psi: an expression needs interference 'custom', not {self.interference!r}")
        elif self.interference not in INTERFERENCE_KINDS:
            interference_code(self.interference)  # raises the one-line message
        lam = _finite("lam", self.lam)
        if not 0.0 <= lam <= 1.0:
            raise ValueError(f"lam: must be between 0 and 1, got {lam:g}")
        duration = _finite("duration", self.duration)
        if not 0.0 < duration <= MAX_DURATION:
            raise ValueError(f"duration: must be > 0 and <= {MAX_DURATION:g}, got {duration:g}")
        if n_updates(duration, self.params.dt) < 1:
            raise ValueError(f"duration: {duration:g} is shorter than one step ({self.params.dt:g})")
        lesions = frozenset(self.lesions)
        neurons = [NeuronLesion.parse(x) for x in lesions if x.startswith(NEURON_LESION)]
        unknown = sorted(x for x in lesions - set(LESIONS) if not x.startswith(NEURON_LESION))
        if unknown:
            raise ValueError(f"lesion: unknown {unknown[0]!r}; choose from {', '.join(LESIONS)} "
                             "or neuron:I=mean|VALUE")
        if len({n.neuron for n in neurons}) < len(neurons):
            raise ValueError("lesion: one neuron lesion per neuron")
        if len({n.onset for n in neurons}) > 1:
            raise ValueError("lesion: all neuron lesions of one run start at the same time")
        replays = tuple(self.replays)
        if not all(isinstance(r, Replay) for r in replays):
            raise ValueError("replays: expected Replay objects")
        if len({r.side for r in replays}) < len(replays):
            raise ValueError("replay: one replay per side")
        object.__setattr__(self, "replays", replays)
        probes = tuple(self.probes)
        if not all(isinstance(p, Probe) for p in probes):
            raise ValueError("probes: expected Probe objects")
        object.__setattr__(self, "lam", lam)
        object.__setattr__(self, "duration", duration)
        object.__setattr__(self, "lesions", lesions)
        object.__setattr__(self, "probes", probes)
        object.__setattr__(self, "light_on", bool(self.light_on))

    def with_(self, **changes) -> Condition:
        """A copy with some fields changed (and checked again)."""
        return replace(self, **changes)

    @property
    def n_steps(self) -> int:
        """K = round(T/Δt) Euler updates; K + 1 samples."""
        return n_updates(self.duration, self.params.dt)

    @property
    def kind_code(self) -> int:
        return CUSTOM if self.interference == CUSTOM_KIND else interference_code(self.interference)

    def env_gain(self) -> np.ndarray:
        on = self.light_on
        return np.array([float(on and "environment-left" not in self.lesions),
                         float(on and "environment-right" not in self.lesions)])

    def psi_gain(self) -> np.ndarray:
        return np.array([float("interference-left" not in self.lesions),
                         float("interference-right" not in self.lesions)])

    def psi_table(self) -> np.ndarray | None:
        """The tabulated ψ the kernels interpolate for a custom interference; None for a built-in one."""
        return tabulate_psi(self.psi) if self.interference == CUSTOM_KIND else None

    def record(self) -> dict:
        """interference, lam, duration (and psi for a custom ψ): how files record a condition."""
        out = {"interference": self.interference, "lam": self.lam, "duration": self.duration}
        if self.psi:
            out["psi"] = self.psi
        return out

    def neuron_lesions(self) -> tuple[NeuronLesion, ...]:
        """The neuron lesions among the lesions, by neuron number."""
        found = [NeuronLesion.parse(x) for x in self.lesions if x.startswith(NEURON_LESION)]
        return tuple(sorted(found, key=lambda n: n.neuron))

    @property
    def needs_recording(self) -> bool:
        """Replays and neuron lesions need the run without them first (record kernel only)."""
        return bool(self.replays) or any(x.startswith(NEURON_LESION) for x in self.lesions)

    def without_extensions(self) -> Condition:
        """The same condition without replays and neuron lesions: the run they are read from."""
        return self.with_(replays=(), lesions=frozenset(x for x in self.lesions
                                                         if not x.startswith(NEURON_LESION)))

    def probe_array(self) -> np.ndarray:
        """(2, K + 1): the summed probe stimulus on each side at t_k = kΔt."""
        t = np.arange(self.n_steps + 1) * self.params.dt
        probe = np.zeros((2, t.size))
        for p in self.probes:
            probe[SIDES.index(p.side)] += p.values(t)
        return probe


def as_lights(lights) -> tuple[np.ndarray, np.ndarray]:
    """(positions (n, 2), labels (n,)) from 'clock' or a sequence of (x, y) pairs.

    Clock lights are labelled by their clock number 1..12; other lights 1..n in order.
    """
    if isinstance(lights, str):
        if lights != "clock":
            raise ValueError(f"lights: expected 'clock' or (x, y) pairs, got {lights!r}")
        return clock_lights(), np.arange(1, 13)
    try:
        xy = np.array(lights, dtype=float).reshape(-1, 2)
    except (TypeError, ValueError):
        raise ValueError("lights: expected (x, y) pairs of numbers") from None
    if xy.shape[0] == 0:
        raise ValueError("lights: give at least one light")
    if not np.all(np.isfinite(xy)):
        raise ValueError("lights: every coordinate must be a finite number")
    return xy, np.arange(1, xy.shape[0] + 1)


def _condition(condition: Condition | None, overrides: dict) -> Condition:
    if condition is None:
        return Condition(**overrides)
    return replace(condition, **overrides) if overrides else condition


@dataclass(frozen=True)
class Trajectories:
    """What `simulate` recorded: data[light, sample, column], time first within a light."""

    condition: Condition
    lights: np.ndarray
    labels: np.ndarray
    data: np.ndarray
    fitness: np.ndarray
    final: np.ndarray
    columns: tuple = kernels.RECORD_COLUMNS

    def __repr__(self) -> str:  # one line: the numbers are run.data, run.column(name), run.to_frame()
        from .reprs import trajectories_line

        return trajectories_line(self)

    def _repr_html_(self) -> str:
        from .reprs import trajectories_html

        return trajectories_html(self)

    def plot(self, **options):
        """The trajectories in the arena, a plotly Figure (:func:`selfcause.figures.arena_figure`)."""
        from .figures import arena_figure

        return arena_figure(self, **options)

    def plot_timeseries(self, light: int = 0, genome: Genome | None = None, **options):
        """One light's sensors, motors and neurons: a plotly Figure (figures.timeseries_figure).

        light is the index of the light in this run (0 for the first; clock light h is h - 1);
        give the genome to see the neurons' outputs σ(y + β) rather than their states y.
        """
        from .figures import timeseries_figure

        if isinstance(light, bool) or not isinstance(light, (int, np.integer)) \
                or not 0 <= light < len(self.lights):
            raise ValueError(f"light: expected an index 0..{len(self.lights) - 1}, got {light!r}")
        return timeseries_figure(self, int(light), genome=genome, **options)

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

    def distance(self) -> np.ndarray:
        """(n_lights, n_samples) distance from the robot's centre to its light."""
        return np.hypot(self.column("x") - self.lights[:, :1], self.column("y") - self.lights[:, 1:])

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
    """(n_lights, n_samples, N) outputs σ(y_i + β_i) of a recorded run (from its neuron states)."""
    states = np.stack([run.column(f"n{i}") for i in range(N_NEURONS)], axis=2)
    return 1.0 / (1.0 + np.exp(-(states + genome.bias)))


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
    """The record kernel's replay and clamp arrays, read from the run without them."""
    psi_of, mean_output = _read_source(genome, xy, cond.without_extensions())
    extras = {}
    if cond.replays:
        replay = np.full((xy.shape[0], 2, cond.n_steps + 1), np.nan)
        for r in cond.replays:
            side = SIDES.index(r.side)
            psi = psi_of[side]
            if r.mode == "own":
                replay[:, side] = psi
            elif r.mode == "yoked" and r.offset:
                replay[:, side] = psi[(np.arange(xy.shape[0]) + r.offset) % xy.shape[0]]
            elif r.mode == "yoked":
                if r.light not in labels:
                    raise ValueError(f"replay yoked: no light {r.light} here (lights "
                                     f"{int(labels[0])}..{int(labels[-1])})")
                replay[:, side] = psi[list(labels).index(r.light)]
            else:
                shift = int(round(r.delay / cond.params.dt))
                if shift < 1:
                    raise ValueError(f"replay delay: {r.delay:g} is shorter than one step")
                shift = min(shift, psi.shape[1])
                replay[:, side, :shift] = psi[:, :1]
                replay[:, side, shift:] = psi[:, :psi.shape[1] - shift]
        extras["replay"] = replay
    neurons = cond.neuron_lesions()
    if neurons:
        clamp = np.full((xy.shape[0], N_NEURONS), np.nan)
        for n in neurons:
            clamp[:, n.neuron] = mean_output[:, n.neuron] if n.value == "mean" else n.value
        extras["clamp"] = clamp
        extras["clamp_step"] = int(round(neurons[0].onset / cond.params.dt))
    return extras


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
                        data[:, -1, :3].copy(), ("t",) + kernels.TRACE_COLUMNS)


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


def parse_lights(texts: Iterable[str]) -> list[tuple[float, float]]:
    """[(x, y), ...] from strings 'X,Y' as users type them ('-1.5,2')."""
    lights = []
    for text in texts:
        parts = text.split(",")
        if len(parts) != 2:
            raise ValueError(f"light: expected X,Y, got {text!r}")
        lights.append((_finite("light x", parts[0]), _finite("light y", parts[1])))
    return lights


__all__: Sequence[str] = (
    "Condition", "Probe", "Replay", "NeuronLesion", "neuron_outputs",
    "Trajectories", "simulate", "trace", "evaluate", "fitness_table", "warm_up",
    "as_lights", "parse_lights", "LESIONS", "PROBE_KINDS", "MAX_DURATION",
)
