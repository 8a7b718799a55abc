"""A trial's checked description: the Condition (interference, λ, T, lesions, probes, replays, ψ)
and the lights, from Python values or the text users type."""

from __future__ import annotations

from collections.abc import Iterable
from dataclasses import dataclass, field, replace

import numpy as np

from selfcause.core.checked import finite
from selfcause.core.params import (
    CUSTOM,
    DEFAULT_PARAMS,
    INTERFERENCE_KINDS,
    ModelParams,
    interference_code,
    n_updates,
)
from selfcause.model.interventions import LESIONS, NEURON_LESION, SIDES, NeuronLesion, Probe, Replay
from selfcause.model.lights import clock_lights
from selfcause.model.psi import check as check_psi
from selfcause.model.psi import tabulate as tabulate_psi

CUSTOM_KIND = "custom"
"""The interference name of a user's ψ(m), given by its expression (Condition.psi)."""

MAX_DURATION = 10_000.0
"""Longest trial accepted (10^6 Euler steps), so a typo cannot hang a server."""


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
    """The expression of ψ(m) when interference is 'custom' (selfcause.model.psi), else empty."""

    def __post_init__(self):
        if self.interference == CUSTOM_KIND:
            object.__setattr__(self, "psi", check_psi(self.psi))
        elif self.psi:
            raise ValueError(f"psi: an expression needs interference 'custom', not {self.interference!r}")
        elif self.interference not in INTERFERENCE_KINDS:
            interference_code(self.interference)  # raises the one-line message
        lam = finite("lam", self.lam)
        if not 0.0 <= lam <= 1.0:
            raise ValueError(f"lam: must be between 0 and 1, got {lam:g}")
        duration = finite("duration", self.duration)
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


def parse_lights(texts: Iterable[str]) -> list[tuple[float, float]]:
    """[(x, y), ...] from strings 'X,Y' as users type them ('-1.5,2')."""
    lights = []
    for text in texts:
        parts = text.split(",")
        if len(parts) != 2:
            raise ValueError(f"light: expected X,Y, got {text!r}")
        lights.append((finite("light x", parts[0]), finite("light y", parts[1])))
    return lights

