"""What the Explore view says beside its figures: the run, the arena's key, the solution, the orbits."""

from __future__ import annotations

from dash import html

from selfcause import figures
from selfcause.analysis.paper import orbit_types
from selfcause.core.memo import derived

from ._analysis_common import orbit_chips


def orbits(view):
    """Each light's orbit type over the last half of the run (selfcause.analysis.paper.classify_orbit)."""
    run = view.run
    title = f"Orbit type (t ≥ {view.state.duration / 2:g}):"
    # remembered with the (cached) run: drawing it again (λ set back) recomputes none of it
    return derived(run, ("orbit chips", title), lambda: orbit_chips(run.labels, orbit_types(run), title))


def key(view):
    """The arena's key: the facing triangles' spacing, the ★ of the evolution trial's end, the marks."""
    star = view.solution.evolution_duration
    where = (f"★ at t = {star:g}, the end of the evolution trial" if star <= view.state.duration
             else f"(no ★: T is shorter than the evolution trial, {star:g})")
    return ["▲ facing every ", f"{view.state.duration / 40:g}", " time units · ", where,
            " · ● light, in its trajectory's colour · large ▲ the robot at the slider's time"]


def _lights_words(n: int, mode: str) -> str:
    if mode == "clock":
        return f"{n} clock lights"
    return "1 light" if n == 1 else f"{n} lights"


def solution_info(solution):
    """Where the solution comes from and its evolution condition; its recorded F with what it was
    measured on (the project's files record F on the 12 clock lights at the evolution T)."""
    text = f"{solution.source}; evolved under {solution.condition_text()}"
    if solution.fitness is None:
        return text
    on = f"12 clock lights, T = {solution.evolution_duration:g}" if solution.condition else "12 clock lights"
    return f"{text}; evolved: F = {solution.fitness:.3f} ({on})"


def time_marks(view):
    """The time slider's marks: 0, T and the ★ of the evolution trial's end (when it is inside the run)."""
    end, star = view.state.duration, view.solution.evolution_duration
    marks = {0: "0", end: f"{end:g}"}
    if 0 < star < end:
        marks[star] = f"★ {star:g}"
    return marks


def series_title(view):
    """The time series' title: the focused light, in its colour, and where it is."""
    h = int(view.run.labels[view.focus_index])
    lx, ly = (round(float(v), 2) + 0.0 for v in view.run.lights[view.focus_index])
    return [html.Span("●", style={"color": figures.light_colour(h)}, className="swatch"),
            f" Light {h} at ({lx:g}, {ly:g}): sensors, motors and neurons"]


def summary(view):
    """This run's mean F, T and the focused light's F and final distance, with any extras in words."""
    run, i, s = view.run, view.focus_index, view.state
    h = int(run.labels[i])
    extras = "" if not s.extras.any else f" With {s.extras.words()}."
    return (f"This run: mean F = {run.mean_fitness:.3f} over {_lights_words(len(run.labels), s.mode)}, "
            f"T = {s.duration:g} (F: lower is better); light {h}: F = {run.fitness[i]:.3f}, "
            f"distance at T = {run.final_distance[i]:.2f}.{extras}")

