"""State of the Beyond page (replayed interference; neuron lesions): URL in, checked, computed, URL out.

Pure Python, like pages/_rainclouds_state.py: a frozen ``BeyondState`` (what the
controls hold; ``to_query()`` spells it as a URL), ``beyond_from_query(query)``
that refuses bad URL values one message each, and ``build_*`` functions that
check control values (one-line ValueError) and run the simulations through the
library's bounded run cache.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, replace

from selfcause.analysis.paper import (
    REACH_THRESHOLD,
    mean_reading,
    neuron_lesion_table,
    replay_table,
    robustness,
    run_summary,
)
from selfcause.library import Library, Solution, cached_simulate, default_library
from selfcause.model.psi import check as check_psi
from selfcause.model.sim import SIDES, Condition, Replay, Trajectories

from ._analysis_common import (
    DEFAULT_LAM,
    OWN,
    PAPER_SOLUTIONS,
    check_interference,
    check_lam,
    condition_for,
    get_solution,
    num_text,
    number,
    pick_solution,
)
from ._common import checked_psi, heavy, query_string
from ._protocol import parse_query

VIEWS = ("replay", "neurons", "robustness")
"""The page's views: the reafference test, a table of single-neuron lesions, λ robustness curves."""
MODES = ("own", "yoked", "delayed", "mean", "constant")
BY_MAX_T = 200.0
"""Longest run on the Beyond page (the record kernel runs every replay and clamp)."""
SAMPLES = 5000
"""Samples kept per light for the arenas."""
CLAMPS = ("mean", "0")
"""What a neuron is clamped to in the table: its mean output over the intact run, or 0."""


@dataclass(frozen=True)
class BeyondState:
    view: str = "replay"
    solution: str | None = None
    mode: str = "yoked"
    sides: tuple = SIDES
    yoked: str = "+6"
    delay: float = 0.5
    constant: float = 0.5
    """The value V of a constant replay (ψ = V for the whole trial)."""
    duration: float = 20.0
    interference: str = OWN
    lam: float = DEFAULT_LAM
    clamp: str = "mean"
    solutions: tuple = ()
    """The robustness view's solutions (one curve each)."""
    psi: str = ""
    """The expression of ψ(m) when interference is 'custom'."""

    def to_query(self) -> str:
        params = {"view": self.view, "solution": self.solution, "interference": self.interference,
                  "duration": num_text(self.duration)}
        if self.interference != OWN:
            params["lam"] = num_text(self.lam)
        if self.interference == "custom":
            params["psi"] = self.psi
        if self.view == "replay":
            params.update({"mode": self.mode, "sides": ",".join(self.sides)})
            if self.mode == "yoked":
                params["yoked"] = self.yoked
            if self.mode == "delayed":
                params["delay"] = num_text(self.delay)
            if self.mode == "constant":
                params["constant"] = num_text(self.constant)
        elif self.view == "neurons":
            params["clamp"] = self.clamp
        else:
            params["solutions"] = ",".join(self.solutions)
            params.pop("lam", None)  # λ is what the view sweeps
        return query_string(params)

    def replays(self) -> tuple:
        """The Replay objects of the chosen replay, one per chosen side."""
        how = {"own": "own", "yoked": f"yoked:{self.yoked}", "delayed": f"delayed:{self.delay:g}",
               "mean": "mean", "constant": f"constant:{self.constant:g}"}[self.mode]
        return tuple(Replay.parse(f"{side},{how}") for side in self.sides)


def replay_words(state: BeyondState) -> str:
    """'yoked +6, both sides', 'delayed 0.5, left', 'own, right'."""
    how = {"own": "own", "yoked": f"yoked {state.yoked}", "delayed": f"delayed {state.delay:g}",
           "mean": "its mean", "constant": f"constant {state.constant:g}"}[state.mode]
    return f"{how}, {'both sides' if len(state.sides) == 2 else state.sides[0]}"


def check_view(value) -> str:
    if value not in VIEWS:
        raise ValueError(f"view: expected {' or '.join(VIEWS)}, got {str(value)[:40]!r}")
    return str(value)


def check_mode(value) -> str:
    if value not in MODES:
        raise ValueError(f"mode: expected own, yoked, delayed, mean or constant, got {str(value)[:40]!r}")
    return str(value)


def check_sides(value) -> tuple:
    items = [s.strip() for s in (value.split(",") if isinstance(value, str) else list(value or ()))]
    items = [s for s in items if s]
    bad = [s for s in items if s not in SIDES]
    if bad:
        raise ValueError(f"sides: expected left and/or right, got {bad[0][:40]!r}")
    if not items:
        raise ValueError("sides: replay at least one side")
    return tuple(s for s in SIDES if s in items)


def check_yoked(value) -> str:
    """'+K' (each light takes the recording of the light K further on, 1..11) or a clock light 1..12."""
    text = str(value).strip()
    try:
        number_ = int(text.lstrip("+"))
    except ValueError:
        raise ValueError(f"yoked: expected +K (1..11) or a light 1..12, got {text[:40]!r}") from None
    if text.startswith("+"):
        if not 1 <= number_ <= 11:
            raise ValueError(f"yoked: an offset +K must be 1..11, got {text[:40]!r}")
        return f"+{number_}"
    if not 1 <= number_ <= 12:
        raise ValueError(f"yoked: a light number must be 1..12, got {text[:40]!r}")
    return str(number_)


def check_delay(value) -> float:
    return number("delay", value, 0.0, 10.0, lo_open=True)


def check_constant(value) -> float:
    return number("constant", value, 0.0, 1.0)


def check_duration(value) -> float:
    return number("duration", value, 1.0, BY_MAX_T)


def check_clamp(value) -> str:
    if str(value) not in CLAMPS:
        raise ValueError(f"clamp: expected mean or 0, got {str(value)[:40]!r}")
    return str(value)


def check_solutions(library: Library, value) -> tuple:
    items = [s.strip() for s in (value.split(",") if isinstance(value, str) else list(value or ()))]
    items = [s for s in items if s]
    if not items:
        raise ValueError("solutions: pick at least one solution")
    if len(items) > 12:
        raise ValueError(f"solutions: at most 12 curves, got {len(items)}")
    return tuple(dict.fromkeys(library.get(s).id for s in items))


def default_solutions(library: Library) -> tuple:
    ids = {s.id for s in library.solutions()}
    return tuple(s for s in PAPER_SOLUTIONS if s in ids) or tuple(sorted(ids))[:1]


def beyond_from_query(query: dict, library: Library | None = None) -> tuple[BeyondState, list[str]]:
    library = library or default_library()
    base = BeyondState(solution=pick_solution(library, "squared"), solutions=default_solutions(library))
    checks = {"view": check_view, "solution": lambda raw: library.get(raw).id, "mode": check_mode,
              "sides": check_sides, "yoked": check_yoked, "delay": check_delay,
              "constant": check_constant, "duration": check_duration,
              "interference": check_interference, "lam": check_lam, "clamp": check_clamp,
              "solutions": lambda raw: check_solutions(library, raw), "psi": checked_psi}
    return parse_query(query, base, checks)


@dataclass(frozen=True)
class ReplayView:
    state: BeyondState
    solution: Solution
    intact: Trajectories
    replayed: Trajectories
    rows: list

    @property
    def condition(self) -> Condition:
        return self.intact.condition

    @property
    def reading(self) -> str:
        """'Needs only its mean?', read from the table (:func:`selfcause.analysis.paper.mean_reading`)."""
        return mean_reading(self.rows[:-1])


def _state(view, solution, mode, sides, yoked, delay, duration, interference, lam, clamp,
           psi="", constant=0.5) -> BeyondState:
    interference = check_interference(interference)
    weight = float(lam) if interference != OWN and lam not in (None, "") else DEFAULT_LAM
    psi = check_psi(psi) if interference == "custom" else ""
    return BeyondState(check_view(view), solution, check_mode(mode), check_sides(sides), check_yoked(yoked),
                       check_delay(delay), check_constant(constant), check_duration(duration), interference,
                       weight, check_clamp(clamp), psi=psi)


def every(condition: Condition) -> int:
    return max(1, math.ceil(condition.n_steps / SAMPLES))


@heavy
def build_replay(solution, mode, sides, yoked, delay, duration, interference, lam, clamp="mean",
                 library: Library | None = None, psi: str = "", constant=0.5) -> ReplayView:
    """The solution on the 12 clock lights, intact and with the chosen replay, and the table of replays."""
    library = library or default_library()
    chosen = get_solution(library, solution)
    state = _state("replay", chosen.id, mode, sides, yoked, delay, duration, interference, lam, clamp, psi,
                   constant)
    intact = condition_for(chosen, state.interference, lam, state.duration, psi=state.psi)
    replayed = intact.with_(replays=state.replays())
    genome, thin = library.genome(chosen), every(intact)
    rows = replay_table(genome, intact, simulator=cached_simulate)  # the 7 replays: remembered, as runs are
    run = cached_simulate(genome, "clock", replayed, thin)
    chosen_row = {"replay": f"Replayed: {replay_words(state)}", **run_summary(run)}
    return ReplayView(state, chosen, cached_simulate(genome, "clock", intact, thin), run, [*rows, chosen_row])


@dataclass(frozen=True)
class NeuronView:
    state: BeyondState
    solution: Solution
    condition: Condition
    rows: list


@heavy
def build_neurons(solution, duration, interference, lam, clamp, library: Library | None = None,
                  psi: str = "") -> NeuronView:
    """Lights reached and fitness with each single neuron's output clamped (mean or 0)."""
    library = library or default_library()
    chosen = get_solution(library, solution)
    state = _state("neurons", chosen.id, "yoked", SIDES, "+6", 0.5, duration, interference, lam, clamp, psi)
    cond = condition_for(chosen, state.interference, lam, state.duration, psi=state.psi)
    value = "mean" if state.clamp == "mean" else 0.0
    rows = neuron_lesion_table(library.genome(chosen), cond, value, threshold=REACH_THRESHOLD,
                               simulator=cached_simulate)
    return NeuronView(state, chosen, cond, rows)


@dataclass(frozen=True)
class RobustnessView:
    state: BeyondState
    curves: dict
    """{solution: (lams, fitness, reached)}"""
    conditions: dict
    """{solution: the Condition it ran in (λ replaced by each of the λ values)}"""


@heavy
def build_robustness(solutions, duration, interference, lam=DEFAULT_LAM,
                     library: Library | None = None, psi: str = "") -> RobustnessView:
    """Fitness and lights reached of each solution for λ = 0, 0.05, ..., 1 (one kernel batch each)."""
    library = library or default_library()
    chosen = check_solutions(library, solutions)
    state = replace(_state("robustness", chosen[0], "yoked", SIDES, "+6", 0.5, duration, interference, lam,
                           "mean", psi), solutions=chosen)
    curves, conditions = {}, {}
    for solution_id in chosen:
        solution = library.get(solution_id)
        cond = condition_for(solution, state.interference, lam if lam not in (None, "") else DEFAULT_LAM,
                             state.duration, psi=state.psi)
        result = robustness(library.genome(solution), cond)
        curves[solution_id] = (result.lams, result.fitness[0], result.reached[0])
        conditions[solution_id] = cond
    return RobustnessView(state, curves, conditions)
