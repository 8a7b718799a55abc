"""The Explore page's state: parsed from the URL, checked, turned into a run and back into a URL.

Pure Python (no Dash components), so the page's callbacks stay a dozen lines
and the tests can call these directly.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field, replace

from selfcause.core.params import DT
from selfcause.library import Library, Solution, cached_simulate, default_library
from selfcause.model.sim import Condition, Probe, Trajectories

from ._analysis_common import parse_lesions
from ._common import checked_psi, first, heavy, query_string
from ._explore_extras import NO_PROBE, Extras, check_replay, replay_from_url
from ._lesions_state import check_clamp, check_clamp_from
from ._neurons import NEURON_KEY, OLD_NEURON_KEY, check_neuron, check_paper_neuron
from ._protocol import finite, num_text, safe_float

APP_MAX_DURATION = 200.0
"""Longest trial the Explore page runs (20 000 steps; the paper analyses T = 50)."""
ARENA_LIMIT = 20.0
"""A placed light must lie within |x|, |y| ≤ this."""
LIGHT_MODES = ("clock", "one")
DEFAULT_SOLUTION = "ancestor"


@dataclass(frozen=True)
class ExploreState:
    """What the page shows, as the controls hold it (and the URL spells it)."""

    solution: str | None = None
    interference: str = "none"
    lam: float = 0.0
    duration: float = 50.0
    mode: str = "clock"
    light: tuple[float, float] = (1.5, 1.5)
    focus: int = 12
    t: float = 10.0
    psi: str = ""
    """The expression of ψ(m) when interference is 'custom'."""
    extras: Extras = field(default_factory=Extras)
    """Lesions, a clamped neuron and a probe (URL keys lesions, neuron, clamp, clamp_from, probe)."""

    def to_query(self) -> str:
        """The URL query string of this state (``?solution=...&...``)."""
        params = {"solution": self.solution, "interference": self.interference, "lam": num_text(self.lam),
                  "duration": num_text(self.duration)}
        if self.mode == "one":
            params["light"] = f"{num_text(self.light[0])},{num_text(self.light[1])}"
        else:
            params["lights"] = "clock"
        params["focus"] = self.focus
        params["t"] = num_text(self.t)
        if self.interference == "custom":
            params["psi"] = self.psi
        params.update(self.extras.query())
        return query_string(params)


def check_duration(value) -> float:
    """T in (0, APP_MAX_DURATION]: the page's own limit (the library allows longer runs)."""
    if value is None or value == "":
        raise ValueError(f"duration: enter a number between 0 and {APP_MAX_DURATION:g}")
    duration = finite("duration", value)
    if not 0 < duration <= APP_MAX_DURATION:
        raise ValueError(f"duration: must be > 0 and <= {APP_MAX_DURATION:g}, got {duration:g}")
    if duration < DT:
        raise ValueError(f"duration: {duration:g} is shorter than one step ({DT:g})")
    return duration


def check_light(x, y) -> tuple[float, float]:
    """A light position (x, y), each finite and within ±ARENA_LIMIT."""
    if x is None or y is None or x == "" or y == "":
        raise ValueError("light: enter both x and y (or click the arena)")
    point = (finite("light x", x), finite("light y", y))
    for name, v in zip(("light x", "light y"), point, strict=True):
        if abs(v) > ARENA_LIMIT:
            raise ValueError(f"{name}: must be between -{ARENA_LIMIT:g} and {ARENA_LIMIT:g}, got {v:g}")
    return point


def default_solution(library: Library) -> str | None:
    """``ancestor`` if the library has it, else its first solution, else None."""
    ids = [s.id for s in library.solutions()]
    if DEFAULT_SOLUTION in ids:
        return DEFAULT_SOLUTION
    return ids[0] if ids else None


def from_query(query: dict, library: Library | None = None) -> tuple[ExploreState, list[str]]:
    """The state a URL asks for, and one message per value refused (which keeps its default)."""
    library = library or default_library()
    state = ExploreState(solution=default_solution(library))
    problems: list[str] = []

    def take(key, parse):
        nonlocal state
        raw = first(query, key)
        if raw is None:
            return
        try:
            state = replace(state, **parse(raw))
        except (ValueError, LookupError) as exc:
            problems.append(f"URL {key}={str(raw)[:40]}: {exc}; using the default.")

    def solution(raw):
        library.get(raw)
        return {"solution": raw}

    def interference(raw):
        if raw != "custom":  # custom is checked with its psi below
            Condition(interference=raw)
        return {"interference": raw}

    def psi(raw):
        return {"psi": checked_psi(raw)}

    def lam(raw):
        return {"lam": Condition(lam=finite("lam", raw)).lam}

    def duration(raw):
        return {"duration": check_duration(raw)}

    def lights(raw):
        if raw != "clock":
            raise ValueError("lights: expected clock (or give light=x,y)")
        return {"mode": "clock"}

    def light(raw):
        parts = str(raw).split(",")
        if len(parts) != 2:
            raise ValueError("light: expected x,y")
        return {"mode": "one", "light": check_light(*parts)}

    def focus(raw):
        return {"focus": int(finite("focus", raw))}

    def time(raw):
        return {"t": finite("t", raw)}

    def extra(**change):
        return {"extras": replace(state.extras, **change)}

    def probe(raw):
        return extra(probe=None if raw == NO_PROBE else Probe.parse(raw))

    for key, parse in (("solution", solution), ("interference", interference), ("lam", lam),
                       ("duration", duration), ("lights", lights), ("light", light), ("focus", focus),
                       ("t", time), ("psi", psi),
                       ("lesions", lambda raw: extra(lesions=parse_lesions(raw))),
                       (OLD_NEURON_KEY, lambda raw: extra(neuron=check_neuron(raw))),
                       (NEURON_KEY, lambda raw: extra(neuron=check_paper_neuron(raw))),  # wins: read later
                       ("clamp", lambda raw: extra(clamp=check_clamp(raw))),
                       ("clamp_from", lambda raw: extra(clamp_from=check_clamp_from(raw))),
                       ("probe", probe),
                       ("replay", lambda raw: extra(**replay_from_url(raw))),
                       ("replay_sides", lambda raw: extra(replay_sides=check_replay(
                           state.extras.replay, raw, state.extras.replay_value)[1]))):
        take(key, parse)
    if state.extras.neuron is None and state.extras.clamp_from:
        state = replace(state, extras=replace(state.extras, clamp_from=0.0))
    probe_on = state.extras.probe
    if probe_on is not None and probe_on.onset >= state.duration:
        problems.append(f"URL probe: onset {probe_on.onset:g} is not before the end of the run "
                        f"(T = {state.duration:g}); no probe.")
        state = replace(state, extras=replace(state.extras, probe=None))
    if state.interference == "custom" and not state.psi:
        problems.append("URL interference=custom: needs a valid psi=EXPR; using none.")
        state = replace(state, interference="none")
    labels = range(1, 13) if state.mode == "clock" else range(1, 2)
    if state.focus not in labels:
        if first(query, "focus") is not None:
            problems.append(f"URL focus={state.focus}: no such light; using light {labels[-1]}.")
        state = replace(state, focus=labels[-1])
    if not 0 <= state.t <= state.duration:
        fallback = min(ExploreState.t, state.duration)
        problems.append(f"URL t={state.t:g}: outside 0..{state.duration:g}; using {fallback:g}.")
        state = replace(state, t=fallback)
    return state, problems


@dataclass(frozen=True)
class View:
    """A checked state and everything computed from it."""

    state: ExploreState
    solution: Solution
    condition: Condition
    run: Trajectories
    focus_index: int
    library: Library

    @property
    def genome(self):
        return self.library.genome(self.solution)


@heavy
def build_view(solution, interference, lam, duration, mode, x, y, focus, t=0.0,
               library: Library | None = None, psi: str = "", extras: Extras | None = None) -> View:
    """Check the controls' values, then run (or fetch from the cache) the simulation.

    extras (lesions, a clamped neuron, a probe; :meth:`Extras.from_controls`) change the run.
    Raises ValueError / LookupError with a one-line message naming the bad value.
    """
    extras = extras or Extras()
    library = library or default_library()
    if not solution:
        raise ValueError("solution: pick one (the library is empty: upload a genome file)")
    chosen = library.get(solution)
    if lam is None:
        raise ValueError("lam: enter a number between 0 and 1")
    condition = Condition(interference=interference, lam=lam, duration=check_duration(duration),
                          psi=(psi or "") if interference == "custom" else "",
                          lesions=extras.condition_lesions(),
                          probes=(extras.probe,) if extras.probe is not None else (),
                          replays=extras.replays())
    if extras.probe is not None and extras.probe.onset >= condition.duration:
        raise ValueError(f"probe onset: {extras.probe.onset:g} is not before the end of the run "
                         f"(T = {condition.duration:g})")
    if mode not in LIGHT_MODES:
        raise ValueError(f"lights: expected one of {', '.join(LIGHT_MODES)}, got {mode!r}")
    light = check_light(x, y) if mode == "one" else (1.5, 1.5)
    lights = "clock" if mode == "clock" else [light]
    run = cached_simulate(library.genome(chosen), lights, condition)
    labels = [int(h) for h in run.labels]
    focus = int(focus) if focus in labels else labels[-1]
    t = float(t) if t is not None and math.isfinite(float(t)) else 0.0
    state = ExploreState(solution=chosen.id, interference=condition.interference, lam=condition.lam,
                         duration=condition.duration, mode=mode,
                         light=light if mode == "one" else (safe_float(x, 1.5), safe_float(y, 1.5)),
                         focus=focus, t=min(max(t, 0.0), condition.duration), psi=condition.psi,
                         extras=extras)
    return View(state, chosen, condition, run, labels.index(focus), library)
