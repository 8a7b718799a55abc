"""The Lesions page's state: parsed from the URL, checked, run intact and lesioned, and back into a URL.

Pure Python (no Dash components), like pages/_rainclouds_state.py: ``LesionState``,
``lesions_from_query`` and ``build_lesions`` (the 12 clock lights intact and lesioned by the fast
trace kernel, and the shown light's every variable). Its clamp checks serve Explore's clamped
neuron too.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field, replace

from selfcause.analysis.paper import (
    REACH_THRESHOLD,
    LesionComparison,
    one_light,
    orbit_types,
    threshold_shares,
)
from selfcause.library import DEFAULT_EVOLUTION_DURATION, Library, Solution, cached_simulate, default_library
from selfcause.model.sim import Condition

from ._analysis_common import (
    DEFAULT_LAM,
    OWN,
    cached_trace,
    check_interference,
    check_lam,
    condition_for,
    get_solution,
    lesion_text,
    num_text,
    number,
    own_duration,
    parse_lesions,
    pick_solution,
    query_take,
    solution_default,
)
from ._common import checked_psi, first, heavy, query_string
from ._neurons import NEURON_KEY, OLD_NEURON_KEY, check_neuron, check_paper_neuron
from ._protocol import parse_query

LE_MAX_T = 1000.0
"""Longest run on the Lesions page (10^5 steps, run by the fast trace kernel)."""
LE_MIN_SLIDER = 10.0
LE_MAX_THRESHOLD = 10.0
TRACE_SAMPLES = 5000
"""Samples kept per light of a lesion run (decimated evenly); the arena thins them further."""
DEFAULT_LESIONS = frozenset({"interference-left"})


DEFAULT_SERIES_LIGHT = 1
"""The clock light whose time series Lesions shows when the URL does not pick one."""


@dataclass(frozen=True)
class LesionState:
    solution: str | None = None
    lesions: frozenset = DEFAULT_LESIONS
    duration: float = DEFAULT_EVOLUTION_DURATION
    """Without a duration in the URL: the solution's own evolution T (:func:`own_duration`)."""
    threshold: float = REACH_THRESHOLD
    interference: str = OWN
    lam: float = DEFAULT_LAM
    neuron: int | None = None
    """A neuron whose output is clamped (a neuron lesion, beyond the paper), or None."""
    clamp: str = "mean"
    clamp_from: float = 0.0
    psi: str = ""
    """The expression of ψ(m) when interference is 'custom'."""
    light: int = DEFAULT_SERIES_LIGHT
    """The clock light (1..12) whose intact and lesioned time series are shown."""

    def to_query(self) -> str:
        params = {"solution": self.solution, "lesions": lesion_text(self.lesions),
                  "duration": num_text(self.duration), "threshold": num_text(self.threshold),
                  "interference": self.interference, "light": str(self.light)}
        if self.interference != OWN:
            params["lam"] = num_text(self.lam)
        if self.neuron is not None:
            params.update({NEURON_KEY: str(self.neuron + 1), "clamp": self.clamp,
                           "clamp_from": num_text(self.clamp_from)})
        if self.interference == "custom":
            params["psi"] = self.psi
        return query_string(params)

    def neuron_lesion(self) -> frozenset:
        """{'neuron:I=mean@T'} for the chosen neuron, or nothing."""
        if self.neuron is None:
            return frozenset()
        onset = f"@{self.clamp_from:g}" if self.clamp_from else ""
        return frozenset({f"neuron:{self.neuron}={self.clamp}{onset}"})


def check_lesion_duration(value) -> float:
    return number("duration", value, LE_MIN_SLIDER, LE_MAX_T)


def check_threshold(value) -> float:
    return number("threshold", value, 0.0, LE_MAX_THRESHOLD, lo_open=True)


def check_some_lesions(value, neuron=None) -> frozenset:
    lesions = parse_lesions(value)
    if not lesions and neuron is None:
        raise ValueError("lesions: pick at least one lesion (or a neuron) to compare with the intact run")
    return lesions


def check_clamp(value) -> str:
    if str(value) not in ("mean", "0"):
        raise ValueError(f"clamp: expected mean or 0, got {str(value)[:40]!r}")
    return str(value)


def check_clamp_from(value) -> float:
    return number("clamp_from", value, 0.0, LE_MAX_T)


def check_clock_light(value) -> int:
    """A clock light 1..12 (its number on the clock face)."""
    h = number("light", value, 1, 12)
    if h != int(h):
        raise ValueError(f"light: expected a clock light 1..12, got {value}")
    return int(h)


def lesions_from_query(query: dict, library: Library | None = None) -> tuple[LesionState, list[str]]:
    """The page state of a URL; without ``duration`` T is the solution's own evolution T."""
    library = library or default_library()
    chosen = solution_default(library, query, "squared")
    base = LesionState(solution=pick_solution(library, "squared"),
                       duration=own_duration(chosen, LE_MIN_SLIDER, LE_MAX_T))
    clamped = first(query, NEURON_KEY) or first(query, OLD_NEURON_KEY)
    state, problems = parse_query(query, base, {
        "solution": lambda raw: library.get(raw).id,
        "lesions": lambda raw: check_some_lesions(raw, clamped),
        OLD_NEURON_KEY: check_neuron, "clamp": check_clamp, "clamp_from": check_clamp_from,
        "psi": checked_psi, "duration": check_lesion_duration, "threshold": check_threshold,
        "interference": check_interference, "lam": check_lam, "light": check_clock_light})
    # the paper's numbering, which wins over the old key's index
    neuron = query_take(query, problems, NEURON_KEY, check_paper_neuron, state.neuron)
    return replace(state, neuron=neuron), problems


@dataclass(frozen=True)
class LesionView:
    state: LesionState
    solution: Solution
    comparison: LesionComparison
    intact_types: object
    lesioned_types: object
    genome: object = None
    series: dict = field(default_factory=dict)
    """{"intact": Trajectories, "lesioned": Trajectories}: every variable of the chosen light only."""

    @property
    def light_index(self) -> int:
        return self.state.light - 1

    def shares(self) -> dict:
        """{run: {"light": {side: share}, "all": {side: share}}} of |m| < p over 0 ≤ t ≤ T (the census's
        measure, selfcause.analysis.strategies.below_threshold_share), for the shown light and for all 12."""
        window = (0.0, self.state.duration)
        c = self.comparison
        return {name: {"light": threshold_shares(self.series[name], window),
                       "all": threshold_shares(run, window)}
                for name, run in (("intact", c.intact), ("lesioned", c.lesioned))}

    @property
    def lesioned_condition(self) -> Condition:
        return self.comparison.lesioned.condition


def trace_every(condition: Condition) -> int:
    """Keep every k-th step so a run has at most about TRACE_SAMPLES samples per light."""
    return max(1, math.ceil(condition.n_steps / TRACE_SAMPLES))


@heavy
def build_lesions(solution, lesions, duration, threshold, interference, lam, neuron=None, clamp="mean",
                  clamp_from=0.0, library: Library | None = None, psi: str = "",
                  light=DEFAULT_SERIES_LIGHT) -> LesionView:
    """The solution on the 12 clock lights intact and lesioned (fast trace kernel, decimated), and the
    chosen clock light's every variable intact and lesioned (the record kernel, the same decimation).

    With a neuron lesion, both runs use the record kernel (the trace kernel does not clamp).
    """
    library = library or default_library()
    chosen = get_solution(library, solution)
    neuron = check_neuron(neuron)
    clamp = check_clamp(clamp)
    clamp_from = check_clamp_from(clamp_from)
    lesions = check_some_lesions(lesions, neuron)
    duration = check_lesion_duration(duration)
    threshold = check_threshold(threshold)
    interference = check_interference(interference)
    light = check_clock_light(light)
    intact = condition_for(chosen, interference, lam, duration, psi=psi or "")
    weight = lam if interference != OWN else DEFAULT_LAM
    state = LesionState(chosen.id, lesions, duration, threshold, interference, float(weight), neuron, clamp,
                        clamp_from, intact.psi if interference == "custom" else "", light)
    lesioned = intact.with_(lesions=lesions | state.neuron_lesion())
    genome, every = library.genome(chosen), trace_every(intact)
    run = cached_trace if neuron is None else cached_simulate
    comparison = LesionComparison(run(genome, "clock", intact, every), run(genome, "clock", lesioned, every),
                                  threshold)
    if neuron is None:  # the trace kernel keeps positions and motors only: record the shown light alone
        spot = comparison.intact.lights[light - 1:light]
        labels = comparison.intact.labels[light - 1:light]
        series = {name: replace(cached_simulate(genome, spot, condition, every), labels=labels)
                  for name, condition in (("intact", intact), ("lesioned", lesioned))}
    else:
        series = {"intact": one_light(comparison.intact, light - 1),
                  "lesioned": one_light(comparison.lesioned, light - 1)}
    return LesionView(state, chosen, comparison, orbit_types(comparison.intact),
                      orbit_types(comparison.lesioned), genome, series)
