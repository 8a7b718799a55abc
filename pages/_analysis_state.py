"""State of the Rainclouds, Lesions and Probes pages: parsed from the URL, checked, computed, back to a URL.

Pure Python (no Dash components) like pages/_explore_state.py: each page has a
frozen ``*State`` (what its controls hold; ``to_query()`` spells it as a URL),
a ``*_from_query(query)`` that refuses bad URL values one message each, and a
``build_*(control values)`` that checks the values (one-line ValueError /
LookupError naming the bad one), runs or fetches the simulations from the
server-side caches, and returns a ``*View`` the callbacks turn into figures.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field, replace

from selfcause.analysis import (
    REACH_THRESHOLD,
    LesionComparison,
    motor_samples,
    one_light,
    orbit_types,
    probe_response,
    psi_samples,
    threshold_shares,
)
from selfcause.library import DEFAULT_EVOLUTION_DURATION, Library, Solution, cached_simulate, default_library
from selfcause.params import DT
from selfcause.sim import Condition, Probe, Trajectories

from ._analysis_common import (
    DEFAULT_LAM,
    OWN,
    PAPER_SOLUTIONS,
    cached_trace,
    check_interference,
    condition_for,
    get_solution,
    lesion_text,
    lesion_words,
    num_text,
    number,
    parse_lesions,
    pick_solution,
    query_take,
)
from ._common import checked_psi, first, heavy, query_string
from ._neurons import NEURON_KEY, OLD_NEURON_KEY, check_neuron, check_paper_neuron
from ._protocol import parse_query

# --- Rainclouds --------------------------------------------------------------------------------

RC_MAX_T = 200.0
"""Latest window end on the Rainclouds page (the paper's window ends at 50)."""
RC_MAX_SOLUTIONS = 8


OWN_PSI = "own"
"""The Rainclouds ``psi`` value meaning: each solution's own interference ψ, as its run made it."""


@dataclass(frozen=True)
class RaincloudState:
    solutions: tuple = ()
    t0: float = 20.0
    t1: float = 50.0
    """The window is the paper's 20 ≤ t ≤ 50 whatever the solutions' evolution T (it does not depend on T)."""
    psi: bool | str = False
    """False: motor activity m (Figure 5); True: ψ = m² of it for every solution (Figure 8);
    ``"own"``: the interference ψ each solution made under its run's function (custom ψ included)."""
    interference: str = OWN
    lam: float = DEFAULT_LAM

    @property
    def own_psi(self) -> bool:
        return self.psi == OWN_PSI

    def to_query(self) -> str:
        psi = OWN_PSI if self.own_psi else "1" if self.psi else "0"
        params = {"solutions": ",".join(self.solutions), "t0": num_text(self.t0), "t1": num_text(self.t1),
                  "psi": psi, "interference": self.interference}
        if self.interference != OWN:
            params["lam"] = num_text(self.lam)
        return query_string(params)


def default_solutions(library: Library) -> tuple:
    """The paper's five where the library has them, else its first five solutions."""
    ids = [s.id for s in library.solutions()]
    chosen = tuple(s for s in PAPER_SOLUTIONS if s in ids)
    return chosen or tuple(ids[:5])


def check_solutions(library: Library, value) -> tuple:
    """Solution ids from a list or URL text ``ancestor,sigmoid``: at least one, each in the library."""
    items = value.split(",") if isinstance(value, str) else list(value or [])
    ids = tuple(dict.fromkeys(str(i).strip() for i in items if str(i).strip()))
    if not ids:
        raise ValueError("solutions: pick at least one")
    if len(ids) > RC_MAX_SOLUTIONS:
        raise ValueError(f"solutions: at most {RC_MAX_SOLUTIONS} at once, got {len(ids)}")
    for sid in ids:
        library.get(sid)
    return ids


def check_window(t0, t1) -> tuple[float, float]:
    start = number("window start t0", t0, 0.0, RC_MAX_T)
    end = _at_least_one_step("window end t1", number("window end t1", t1, 0.0, RC_MAX_T, lo_open=True))
    if not start < end:
        raise ValueError(f"window: the start {start:g} must be before the end {end:g}")
    return start, end


def _psi(raw) -> bool | str:
    """0 or False: motor activity; 1 or True: ψ = m²; ``own``: each solution's own ψ."""
    text = {"False": "0", "True": "1"}.get(str(raw), str(raw))
    if text not in ("0", "1", OWN_PSI):
        raise ValueError("psi: expected 0 (motor activity), 1 (ψ = m² for every solution) or own (each "
                         "solution's own ψ)")
    return OWN_PSI if text == OWN_PSI else text == "1"


def _lam(raw) -> float:
    return Condition(lam=number("lam", raw, 0.0, 1.0)).lam


def rainclouds_from_query(query: dict, library: Library | None = None) -> tuple[RaincloudState, list[str]]:
    library = library or default_library()
    problems: list[str] = []
    base = RaincloudState(solutions=default_solutions(library))
    solutions = query_take(query, problems, "solutions", lambda raw: check_solutions(library, raw),
                           base.solutions)
    t0 = query_take(query, problems, "t0", lambda raw: number("t0", raw, 0.0, RC_MAX_T), base.t0)
    t1 = query_take(query, problems, "t1",
                    lambda raw: _at_least_one_step("t1", number("t1", raw, 0.0, RC_MAX_T, lo_open=True)),
                    base.t1)
    if not t0 < t1:
        problems.append(f"URL t0={t0:g}, t1={t1:g}: the window must start before it ends; using 20..50.")
        t0, t1 = base.t0, base.t1
    psi = query_take(query, problems, "psi", _psi, base.psi)
    interference = query_take(query, problems, "interference", check_interference, base.interference)
    lam = query_take(query, problems, "lam", _lam, base.lam)
    return RaincloudState(solutions, t0, t1, psi, interference, lam), problems


@dataclass(frozen=True)
class RaincloudView:
    state: RaincloudState
    solutions: dict
    """{id: Solution}, in display order."""
    conditions: dict
    """{id: the Condition it ran in}."""
    runs: dict
    """{id: Trajectories}: every sample of every variable (the runs Explore shows, from the same cache)."""
    samples: dict
    """{id: {"motor_left": values, "motor_right": values}} within the window: m, m² (psi) or the
    recorded ψ (psi == "own")."""

    @property
    def window(self) -> tuple[float, float]:
        return self.state.t0, self.state.t1

    def psi_names(self) -> dict | None:
        """{id: the name of the function its ψ came from} in the own-ψ view, else None."""
        if not self.state.own_psi:
            return None
        return {sid: psi_function_name(c) for sid, c in self.conditions.items()}

    def thresholds(self) -> dict:
        """{id: p} of the solutions that ran under the sigmoid interference (its threshold |m| = p)."""
        return {sid: float(c.params.sigmoid_p) for sid, c in self.conditions.items()
                if c.interference == "sigmoid"}

    def shares(self) -> dict:
        """{id: {side: share}} of the window with |m| < p, for the sigmoid ones: the census's measure."""
        return {sid: threshold_shares(self.runs[sid], self.window) for sid in self.thresholds()}


def psi_function_name(condition: Condition) -> str:
    """``sigmoid``, ``squared``…, or ``custom ψ = EXPR`` for a user's function."""
    if condition.interference == "custom":
        return f"custom ψ = {condition.psi}"
    return condition.interference


@heavy
def build_rainclouds(solutions, t0, t1, psi, interference, lam,
                     library: Library | None = None) -> RaincloudView:
    """Every chosen solution on the 12 clock lights up to t1, its motors pooled over t0 ≤ t ≤ t1."""
    library = library or default_library()
    ids = check_solutions(library, solutions)
    start, end = check_window(t0, t1)
    interference = check_interference(interference)
    psi = _psi(psi)
    chosen, conditions, runs, samples = {}, {}, {}, {}
    for sid in ids:
        solution = library.get(sid)
        condition = condition_for(solution, interference, lam, end)
        run = cached_simulate(library.genome(solution), "clock", condition)
        chosen[sid], conditions[sid], runs[sid] = solution, condition, run
        samples[sid] = (psi_samples(run, (start, end)) if psi == OWN_PSI
                        else motor_samples(run, (start, end), squared=psi))
    weight = lam if interference != OWN else DEFAULT_LAM
    state = RaincloudState(ids, start, end, psi, interference, float(weight))
    return RaincloudView(state, chosen, conditions, runs, samples)


# --- Lesions -----------------------------------------------------------------------------------

LE_MAX_T = 1000.0
"""Longest run on the Lesions page (10^5 steps, run by the fast trace kernel)."""
LE_MIN_SLIDER = 10.0
LE_MAX_THRESHOLD = 10.0
TRACE_SAMPLES = 5000
"""Samples kept per light of a lesion run (decimated evenly); the arena thins them further."""
DEFAULT_LESIONS = frozenset({"interference-left"})


DEFAULT_SERIES_LIGHT = 1
"""The clock light whose time series Lesions shows when the URL does not pick one."""


def own_duration(solution: Solution | None, lo: float = 0.0, hi: float = math.inf) -> float:
    """The solution's evolution T (its recorded condition's duration), kept within [lo, hi]."""
    duration = DEFAULT_EVOLUTION_DURATION if solution is None else solution.evolution_duration
    return float(min(max(duration, lo), hi))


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


def solution_default(library: Library, query: dict, preferred: str) -> Solution | None:
    """The solution the URL names (if the library has it), else ``preferred`` (pick_solution), or None."""
    for sid in (first(query, "solution"), pick_solution(library, preferred)):
        if sid:
            try:
                return library.get(sid)
            except LookupError:
                continue
    return None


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
        "interference": check_interference, "lam": _lam, "light": check_clock_light})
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
        measure, selfcause.strategies.below_threshold_share), for the shown light and for all 12."""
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


# --- Probes ------------------------------------------------------------------------------------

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


def _at_least_one_step(name: str, value: float) -> float:
    if value < DT:
        raise ValueError(f"{name}: {value:g} is shorter than one step ({DT:g})")
    return value


def check_probe_duration(value) -> float:
    return _at_least_one_step("duration", number("duration", value, 0.0, PR_MAX_T, lo_open=True))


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
        "interference": check_interference, "lam": _lam})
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


def condition_of_runs(view) -> Condition:
    """The base condition (interference, λ) the page's runs used."""
    run: Trajectories = next(iter(view.runs.values()))
    return run.condition
