"""The Probes page's state: parsed from the URL, checked, run under conditions A and B, and back into a URL.

Pure Python (no Dash components), like pages/_rainclouds_state.py: ``ProbeState``,
``probes_from_query`` and ``build_probes`` (the probe on one clock light, or with the light removed,
and each condition's response to it).
"""

from __future__ import annotations

from dataclasses import dataclass, field, replace

from selfcause.analysis.paper import probe_response
from selfcause.core.params import DT
from selfcause.library import Library, Solution, cached_simulate, default_library
from selfcause.model.sim import Probe

from ._analysis_common import (
    DEFAULT_LAM,
    OWN,
    at_least_one_step,
    check_interference,
    check_lam,
    condition_for,
    get_solution,
    lesion_text,
    lesion_words,
    num_text,
    number,
    own_duration,
    parse_lesions,
    pick_solution,
    solution_default,
)
from ._common import heavy, query_string
from ._protocol import parse_query

PR_MAX_T = 200.0
"""Longest probe run (every sample of every variable is recorded)."""
NO_PROBE = "no-probe"
"""A token of a probe-page condition: this run gets no probe (the unstimulated baseline)."""
DEFAULT_PROBE = Probe("right", "spike-and-plateau", 8.0, 0.5, 1.0)
"""The paper's Figure 11: a spike-and-plateau on the right sensor at t = 8."""
DARK_LIGHTS = [(0.0, 3.0)]
"""With the light removed its position does not matter: one trial is run."""
RESPONSE_SPAN = 5.0
"""The probe table reads the motor response over onset ≤ t ≤ onset + this."""


def parse_probe_condition(value) -> frozenset:
    """A probe-page condition: lesion ids and optionally ``no-probe``, from a list or URL text."""
    if value is None:
        return frozenset()
    items = str(value).split(",") if isinstance(value, str) else list(value)
    tokens = {str(i).strip() for i in items}
    no_probe = NO_PROBE in tokens
    return parse_lesions(tokens - {NO_PROBE}) | ({NO_PROBE} if no_probe else set())


def probe_condition_text(tokens) -> str:
    text = lesion_text(tokens - {NO_PROBE})
    if NO_PROBE in tokens:
        return NO_PROBE if text == "intact" else f"{text},{NO_PROBE}"
    return text


def probe_condition_words(tokens) -> str:
    words = lesion_words(tokens - {NO_PROBE})
    return f"{words}, no probe" if NO_PROBE in tokens else words


def probe_text(probe: Probe) -> str:
    return ",".join([probe.side, probe.kind] + [num_text(v) for v in (probe.onset, probe.duration,
                                                                       probe.amplitude)])


def check_light(value) -> int | None:
    """``off`` (None: the light removed) or a clock light 1..12."""
    if value is None or str(value) in ("off", "none", ""):
        return None
    h = number("light", value, 1, 12)
    if h != int(h):
        raise ValueError(f"light: expected off or a clock light 1..12, got {value}")
    return int(h)


def check_probe_duration(value) -> float:
    return at_least_one_step("duration", number("duration", value, 0.0, PR_MAX_T, lo_open=True))


@dataclass(frozen=True)
class ProbeState:
    solution: str | None = None
    light: int | None = None
    probe: Probe = DEFAULT_PROBE
    a: frozenset = frozenset()
    b: frozenset = field(default_factory=lambda: frozenset({"interference-left"}))
    duration: float = 20.0
    """Without a duration in the URL: the solution's own evolution T (:func:`own_duration`)."""
    interference: str = OWN
    lam: float = DEFAULT_LAM

    def to_query(self) -> str:
        params = {"solution": self.solution, "light": "off" if self.light is None else str(self.light),
                  "probe": probe_text(self.probe), "a": probe_condition_text(self.a),
                  "b": probe_condition_text(self.b), "duration": num_text(self.duration),
                  "interference": self.interference}
        if self.interference != OWN:
            params["lam"] = num_text(self.lam)
        return query_string(params)


def probes_from_query(query: dict, library: Library | None = None) -> tuple[ProbeState, list[str]]:
    """The page state of a URL; without ``duration`` T is the solution's own evolution T."""
    library = library or default_library()
    chosen = solution_default(library, query, "squared")
    base = ProbeState(solution=pick_solution(library, "squared"), duration=own_duration(chosen, DT, PR_MAX_T))
    state, problems = parse_query(query, base, {
        "solution": lambda raw: library.get(raw).id, "light": check_light, "probe": Probe.parse,
        "a": parse_probe_condition, "b": parse_probe_condition, "duration": check_probe_duration,
        "interference": check_interference, "lam": check_lam})
    if state.probe.onset >= state.duration:
        problems.append(f"URL probe onset {state.probe.onset:g}: after the end of the run "
                        f"(T = {state.duration:g}); using the default probe and duration.")
        state = replace(state, probe=base.probe, duration=max(base.duration, base.probe.onset + 1))
    return state, problems


@dataclass(frozen=True)
class ProbeView:
    state: ProbeState
    solution: Solution
    genome: object
    runs: dict
    """{"A: intact": Trajectories, "B: no left interference": Trajectories} (full recordings)."""
    light_index: int
    responses: dict
    """{run label: probe_response(...) of the shown light}."""


@heavy
def build_probes(solution, light, side, kind, onset, probe_duration, amplitude, a, b, duration,
                 interference, lam, library: Library | None = None) -> ProbeView:
    """Conditions A and B with the probe (unless no-probe), on one clock light or with the light removed."""
    library = library or default_library()
    chosen = get_solution(library, solution)
    light = check_light(light)
    probe = Probe(side, kind, number("probe onset", onset), number("probe duration", probe_duration),
                  number("probe amplitude", amplitude))
    duration = check_probe_duration(duration)
    if probe.onset >= duration:
        raise ValueError(f"probe onset: {probe.onset:g} is not before the end of the run (T = {duration:g})")
    interference = check_interference(interference)
    genome = library.genome(chosen)
    lights = DARK_LIGHTS if light is None else "clock"
    runs, responses = {}, {}
    tokens = {"A": parse_probe_condition(a), "B": parse_probe_condition(b)}
    for name, chosen_tokens in tokens.items():
        condition = condition_for(chosen, interference, lam, duration,
                                  lesions=chosen_tokens - {NO_PROBE},
                                  probes=() if NO_PROBE in chosen_tokens else (probe,),
                                  light_on=light is not None)
        label = f"{name}: {probe_condition_words(chosen_tokens)}"
        run = cached_simulate(genome, lights, condition)
        runs[label] = run
    index = 0 if light is None else light - 1
    for label, run in runs.items():
        responses[label] = probe_response(run, probe.onset, RESPONSE_SPAN, light=index)
    weight = lam if interference != OWN else DEFAULT_LAM
    state = ProbeState(chosen.id, light, probe, tokens["A"], tokens["B"], duration, interference,
                       float(weight))
    return ProbeView(state, chosen, genome, runs, index, responses)
