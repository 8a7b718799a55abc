"""What the extensions beyond the paper add to a trial: lesions, probes and ψ replays, checked.

NeuronLesion, Replay and Probe are parsed from the text users type ('neuron:3=mean@10',
'left,yoked:+6', 'right,spike,8,0.5,1') and checked on construction; kernel_extras turns a
condition's replays and neuron lesions into the record kernel's arrays, from the run without them.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from selfcause.core.checked import finite
from selfcause.core.params import N_NEURONS

LESIONS = ("interference-left", "interference-right", "environment-left", "environment-right")
"""interference-X: ψ = 0 on side X. environment-X: s = 0 on side X (the light is invisible to it)."""

PROBE_KINDS = ("spike", "plateau", "spike-and-plateau", "square")
SIDES = ("left", "right")
REPLAY_MODES = ("own", "yoked", "delayed", "mean", "constant")
"""own, yoked:LIGHT|+K and delayed:DT replay a recording of ψ(t); mean replays its mean over the
trial and constant:V the value V, each a constant for the whole trial."""
NEURON_LESION = "neuron:"
"""Prefix of a neuron lesion, 'neuron:I=mean' or 'neuron:I=VALUE', optionally '@T' (from time T on)."""



@dataclass(frozen=True)
class NeuronLesion:
    """Neuron `neuron`'s output σ(y + β) held at `value` (a number in [0, 1], or 'mean': its mean
    over the intact run of the same light) from time `onset` on. `neuron` is the index 0..9 the files
    use (the trajectory columns n0..n9): the paper's neuron `neuron` + 1."""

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
            raise ValueError(f"lesion {text!r}: neuron index must be 0..9 (the paper's neurons 1..10), "
                             f"got {index!r}") from None
        if not 0 <= neuron < N_NEURONS:
            raise ValueError(f"lesion {text!r}: neuron index must be 0..9 (the paper's neurons 1..10), "
                             f"got {neuron}")
        if value.strip() != "mean":
            value = finite(f"lesion {text!r}: value", value)
            if not 0.0 <= value <= 1.0:
                raise ValueError(f"lesion {text!r}: an output σ(y + β) lies in [0, 1], got {value:g}")
        else:
            value = "mean"
        start = finite(f"lesion {text!r}: onset", onset) if onset else 0.0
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
    delayed: the own recording shifted by `delay` (ψ'(t) = ψ(max(0, t − δ)));
    mean: the mean of the light's own recording over its K + 1 samples, as a constant for
    the whole trial (does the controller need only the mean of its interference?);
    constant: `value` (in [0, 1], the range of every ψ) for the whole trial.
    The recording is the run in the same condition without replays and neuron lesions.
    """

    side: str
    """"left", "right" or "both"."""
    mode: str
    """One of REPLAY_MODES."""
    light: int = 0
    """yoked: the clock light (0..11) whose recording is replayed."""
    delay: float = 0.0
    """delayed: δ, in time units."""
    offset: int = 0
    value: float = 0.0
    """constant: the value of ψ for the whole trial."""

    def __post_init__(self):
        if self.side not in SIDES:
            raise ValueError(f"replay side: expected left or right, got {self.side!r}")
        if self.mode not in REPLAY_MODES:
            raise ValueError(f"replay: expected own, yoked:LIGHT, delayed:DT, mean or constant:V, "
                             f"got {str(self.mode)[:40]!r}")
        delay = finite("replay delay", self.delay)
        if self.mode == "delayed" and not delay > 0:
            raise ValueError(f"replay delay: must be > 0, got {delay:g}")
        object.__setattr__(self, "delay", delay)
        value = finite("replay constant", self.value)
        if self.mode == "constant" and not 0.0 <= value <= 1.0:
            raise ValueError(f"replay constant: ψ lies in [0, 1], got {value:g}")
        object.__setattr__(self, "value", value)
        object.__setattr__(self, "light", int(self.light))
        object.__setattr__(self, "offset", int(self.offset))
        if self.mode == "yoked" and (self.light < 1) == (self.offset < 1):
            raise ValueError("replay yoked: give a light number >= 1 (yoked:3) or an offset >= 1 (yoked:+6)")

    @classmethod
    def parse(cls, text: str) -> Replay:
        """From 'SIDE,own', 'SIDE,yoked:LIGHT', 'SIDE,delayed:DT', 'SIDE,mean' or 'SIDE,constant:V',
        e.g. 'left,delayed:0.5'."""
        side, comma, how = (part.strip() for part in text.partition(","))
        if not comma:
            raise ValueError(f"replay: expected SIDE,own|yoked:LIGHT|delayed:DT|mean|constant:V, "
                             f"got {text[:60]!r}")
        mode, colon, arg = how.partition(":")
        if mode in ("own", "mean"):
            if colon:
                raise ValueError(f"replay {text[:60]!r}: {mode} takes no value")
            return cls(side, mode)
        if mode == "constant":
            if not colon:
                raise ValueError(f"replay {text[:60]!r}: give the value, e.g. constant:0.3")
            return cls(side, mode, value=finite(f"replay {text[:60]!r}: constant", arg))
        if mode == "yoked":
            try:
                if arg.startswith("+"):
                    return cls(side, mode, offset=int(arg[1:]))
                return cls(side, mode, light=int(arg))
            except ValueError:
                raise ValueError(f"replay {text!r}: yoked needs a light number or an offset, "
                                 "e.g. yoked:3 or yoked:+6") from None
        if mode == "delayed":
            return cls(side, mode, delay=finite(f"replay {text!r}: delay", arg))
        return cls(side, mode)  # raises the one-line message

    def text(self) -> str:
        if self.mode == "yoked":
            return f"{self.side},yoked:" + (f"+{self.offset}" if self.offset else f"{self.light}")
        if self.mode == "delayed":
            return f"{self.side},delayed:{self.delay:g}"
        if self.mode == "constant":
            return f"{self.side},constant:{self.value:g}"
        return f"{self.side},{self.mode}"

    @property
    def needs_recording(self) -> bool:
        """Whether this replay reads the run without replays (constant:V does not)."""
        return self.mode != "constant"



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
            object.__setattr__(self, name, finite(f"probe {name}", getattr(self, name)))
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
        """p(t) at the times t (e^x is selfcause.kernels.elementary's: the same bits on every CPU)."""
        from selfcause.kernels.elementary import exp

        u = np.asarray(t, dtype=float) - self.onset
        on = u >= 0
        a, d = self.amplitude, self.duration
        if self.kind == "square":
            p = np.where(on & (u < d), a, 0.0)
        elif self.kind == "spike":
            p = a * exp(-np.maximum(u, 0.0) / d)
        elif self.kind == "plateau":
            p = a * np.minimum(1.0, np.maximum(u, 0.0) / d)
        else:
            p = a * (1.0 + exp(-np.maximum(u, 0.0) / d)) / 2.0
        return np.where(on, p, 0.0)



def trial_means(psi: np.ndarray) -> np.ndarray:
    """(n_lights,) each row's mean over its K + 1 samples, correctly rounded (math.fsum), so the
    constant a mean replay feeds the kernel is the same number on every CPU."""
    return np.array([math.fsum(row) / row.size for row in np.asarray(psi, dtype=float)])


def kernel_extras(cond, psi_of: np.ndarray, mean_output: np.ndarray, labels) -> dict:
    """The record kernel's replay and clamp arrays for cond's replays and neuron lesions.

    psi_of (2, n_lights, K + 1) and mean_output (n_lights, N) are read from the run of the
    same lights in cond.without_extensions(); labels are the lights' labels.
    """
    n_lights = psi_of.shape[1]
    extras = {}
    if cond.replays:
        replay = np.full((n_lights, 2, cond.n_steps + 1), np.nan)
        for r in cond.replays:
            side = SIDES.index(r.side)
            psi = psi_of[side]
            if r.mode == "own":
                replay[:, side] = psi
            elif r.mode == "yoked" and r.offset:
                replay[:, side] = psi[(np.arange(n_lights) + r.offset) % n_lights]
            elif r.mode == "mean":
                replay[:, side] = trial_means(psi)[:, None]
            elif r.mode == "constant":
                replay[:, side] = r.value
            elif r.mode == "yoked":
                if r.light not in labels:
                    raise ValueError(f"replay yoked: no light {r.light} here (lights "
                                     f"{int(labels[0])}..{int(labels[-1])})")
                replay[:, side] = psi[list(labels).index(r.light)]
            else:
                shift = round(r.delay / cond.params.dt)
                if shift < 1:
                    raise ValueError(f"replay delay: {r.delay:g} is shorter than one step")
                shift = min(shift, psi.shape[1])
                replay[:, side, :shift] = psi[:, :1]
                replay[:, side, shift:] = psi[:, :psi.shape[1] - shift]
        extras["replay"] = replay
    neurons = cond.neuron_lesions()
    if neurons:
        clamp = np.full((n_lights, N_NEURONS), np.nan)
        for n in neurons:
            clamp[:, n.neuron] = mean_output[:, n.neuron] if n.value == "mean" else n.value
        extras["clamp"] = clamp
        extras["clamp_step"] = round(neurons[0].onset / cond.params.dt)
    return extras
