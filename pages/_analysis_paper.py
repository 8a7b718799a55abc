"""The paper's Figures 1-13, each as a view of one of the interactive pages (pure Python, no layout).

Every figure is a page and its URL parameters. The live figure on the Paper
figures page is built by that page's own state code from those same
parameters, so the link under it opens exactly the view shown. Captions are
ours; where the shipped solutions (data/populations) behave differently from
the paper's, the caption says so (data/populations/README.md has the numbers).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from selfcause import figures
from selfcause.analysis.paper import motor_frame, orbit_summary, orbit_types, runs_frame
from selfcause.figures.analysis import probe_figure, raincloud_figure

from . import _explore_state as est
from . import _lesions_state as les
from . import _probes_state as prs
from . import _rainclouds_state as rcs
from ._analysis_common import lesion_words
from ._common import heavy, query_string

PAGE_PATHS = {"explore": "/explore", "rainclouds": "/rainclouds", "lesions": "/lesions", "probes": "/probes",
              "model": "/"}
PAGE_NAMES = {"explore": "Explore", "rainclouds": "Rainclouds", "lesions": "Lesions", "probes": "Probes",
              "model": "Model"}

ALL_FIVE = "ancestor,control,sigmoid,squared,sinusoidal"


def _explore(solution, interference, lam, duration, focus, t) -> dict:
    return {"solution": solution, "interference": interference, "lam": f"{lam:g}",
            "duration": f"{duration:g}", "lights": "clock", "focus": str(focus), "t": f"{t:g}"}


def _probe(solution, probe, duration) -> dict:
    """A Probes view with the light removed: intact against no left interference, in the own condition."""
    return {"solution": solution, "light": "off", "probe": probe, "a": "intact", "b": "interference-left",
            "duration": f"{duration:g}", "interference": "own"}


@dataclass(frozen=True)
class PaperFigure:
    number: int
    title: str
    page: str
    """Which interactive page reproduces it (a key of PAGE_PATHS)."""
    query: dict
    """That page's URL parameters for this figure."""
    status: str
    """reproduced, partly reproduced, not reproduced, or from the model's equations."""
    caption: str
    parts: tuple = ("main",)
    """The figures drawn for it: main, or arena and series for Explore views."""

    @property
    def href(self) -> str:
        return PAGE_PATHS[self.page] + query_string(self.query)

    @property
    def page_name(self) -> str:
        return PAGE_NAMES[self.page]


FIGURES = (
    PaperFigure(
        1, "The ancestor's trajectories to the 12 clock lights", "explore",
        _explore("ancestor", "none", 0, 50, 12, 10), "reproduced",
        "The fittest member of the ancestral population (evolved without interference, T = 10) started at "
        "the origin facing +y, once for each of the 12 lights on a circle of radius 3. Stars mark t = 10, "
        "the end of an evolution trial. As in the paper it reaches every light (within 0.37 at t = 10) and "
        "stays there long after. Its long-run orbit differs: it circles each light driving backwards all "
        "the time, where the paper's ancestor alternates forward and backward passes.",
        ("arena",)),
    PaperFigure(
        2, "The ancestor on light 12: sensors, motors and neurons", "explore",
        _explore("ancestor", "none", 0, 20, 12, 11), "partly reproduced",
        "Light 12, at (0, 3). The robot first drives forwards, towards the light; one sharp right-sensor "
        "peak near t = 2 switches it to driving backwards, and from about t = 4 on its motors are constant: "
        "it circles the light backwards at a distance of 0.3, its right sensor faintly lit. The paper's "
        "orbit, in which every right-sensor spike switches the robot from backwards to forwards (its "
        "t = 10 to 13 detail), does not occur. The dotted cursor is at t = 11.",
        ("series",)),
    PaperFigure(
        3, "The ancestor on light 6: the left sensor guides the approach", "explore",
        _explore("ancestor", "none", 0, 30, 6, 8), "reproduced",
        "Light 6, directly behind the start at (0, −3). The left sensor is lit without a break from t ≈ 2 "
        "to 11, then in brief flashes until t ≈ 19, while the robot drives forwards and turns left: the "
        "left sensor guides the approach, as in the paper (where this lasts until t ≈ 8). Once the light "
        "is on its right (t ≈ 20) a burst of right-sensor spikes follows, then the same steady backward "
        "circle as on light 12.",
        ("series",)),
    PaperFigure(
        4, "The interference functions ψ", "model", {"lam": "0.5", "s": "0"}, "from the model's equations",
        "Not a result of evolution: the sigmoid ψ(m) (a threshold at |m| = 0.5), the squared ψ(m) = m², and "
        "the sinusoidal ψ(t), whose phase runs faster when |m| is large, driven here by an example motor "
        "history. Solid lines are the mixed input s′ = λψ + (1 − λ)s at λ = 0.5 with no light (s = 0).",
        ("main",)),
    PaperFigure(
        5, "Motor activity of the five solutions, 20 ≤ t ≤ 50", "rainclouds",
        {"solutions": ALL_FIVE, "t0": "20", "t1": "50", "psi": "0", "interference": "own"},
        "partly reproduced",
        "Every sample of both motors on the 12 clock lights, each solution in its own evolution condition. "
        "The ancestor's left motor sits near −0.91 (the paper: median −0.82). The paper's sigmoid solution "
        "keeps its left motor between −0.42 and −0.32, below the interference threshold; the shipped one "
        "does not (its left motor spans −0.95 to 0.75): it lives with intermittent interference instead. "
        "The squared solution's right motor spreads widely while its left motor stays strongly negative.",
        ("main",)),
    PaperFigure(
        6, "The sigmoid solution's trajectories", "explore", _explore("sigmoid", "sigmoid", 0.5, 50, 7, 10),
        "partly reproduced",
        "The fittest solution evolved with sigmoid (avoidable) interference, in that condition. It reaches "
        "all 12 lights. The paper sees two orbit types here, Type 1 on lights 11 to 4 and Type 2 (forward "
        "circling) on lights 5 to 10; the shipped solution settles into Type 1 on every light.",
        ("arena",)),
    PaperFigure(
        7, "The sigmoid solution's sensorimotor activity", "explore",
        _explore("sigmoid", "sigmoid", 0.5, 50, 7, 30), "not reproduced",
        "Light 7, one of the paper's Type 2 lights. The shipped solution's orbit here is Type 1: forward "
        "and backward passes, with a right-sensor light spike about 1.7 times per time unit. Neither sensor "
        "is kept clear of interference (mean ψ_L 0.74, ψ_R 0.55 over the run), whereas the paper's Type 1 "
        "orbit avoids right interference almost entirely and its Type 2 orbit keeps the left sensor clear; "
        "so the two orbit types, and the bimodal right motor, are not reproduced.",
        ("series",)),
    PaperFigure(
        8, "Interference ψ = m² of the motor activity", "rainclouds",
        {"solutions": "ancestor,control,squared", "t0": "20", "t1": "50", "psi": "1", "interference": "own"},
        "partly reproduced",
        "The squared motor activity of Figure 5, i.e. the interference each solution would feel under "
        "ψ = m². As in the paper the squared solution's right-side ψ is lower than the ancestor's at the top "
        "(max 0.81 against 0.88) and spreads to low values; unlike the paper its left-side mean is only "
        "somewhat lower (0.68 against 0.82), not dramatically so.",
        ("main",)),
    PaperFigure(
        9, "The squared solution with all interference removed", "lesions",
        {"solution": "squared", "lesions": "interference-left,interference-right", "duration": "20",
         "threshold": "0.5", "interference": "own"}, "reproduced",
        "The squared solution in its own condition (λ = 0.5, T = 20) with ψ = 0 on both sensors, so each "
        "sees only (1 − λ) of the light. Intact it reaches all 12 lights; lesioned only lights 4 to 6 "
        "(the paper: 2 of 12): the approach fails when the robot no longer feels its own motors. Removing "
        "only the left interference (the paper's text) leaves 6 of 12: pick it on the Lesions page.",
        ("main",)),
    PaperFigure(
        10, "The squared solution's orbit: sensors, motors and neurons", "explore",
        _explore("squared", "squared", 0.5, 50, 12, 30), "partly reproduced",
        "Light 12. A Type 1 orbit as in the paper: a regular train of sharp right-sensor light spikes "
        "(about one per time unit), each followed by a short burst of forward driving. Unlike the paper, "
        "the right interference is lower while the right sensor is lit (mean ψ_R 0.34 against 0.51 "
        "otherwise), so it does not amplify the light; the left sensor gets strong interference in every "
        "cycle; and no forward-circling Type 2 orbit occurs on any light.",
        ("series",)),
    PaperFigure(
        11, "A probe on the squared solution's right sensor, with and without left interference", "probes",
        _probe("squared", "right,spike-and-plateau,8,0.5,1", 20), "partly reproduced",
        "Light removed; at t = 8 the right sensor gets a stimulus that jumps to 1 and relaxes to 0.5. "
        "Intact (solid) the motors respond at once and strongly; without the left interference (dashed) "
        "the response starts later and is weaker (peak m_L + m_R 1.27 against 1.41): the self-caused "
        "stimulus helps, as in the paper. Unlike the paper, only the left motor falls back from its first "
        "peak while the plateau lasts; the right motor stays high.",
        ("main",)),
    PaperFigure(
        12, "The sinusoidal solution: trajectories and sensorimotor activity", "explore",
        _explore("sinusoidal", "sinusoidal", 0.5, 50, 12, 30), "partly reproduced",
        "The solution evolved with time-dependent interference reaches every light. On light 12 (right) ψ "
        "oscillates at about the orbit's own rhythm, roughly one cycle per time unit, locked to it (ψ_R is "
        "high while the right sensor is lit: 0.65 against 0.29). In the paper the interference runs an "
        "order of magnitude faster than the light signal and the orbit is an elliptical Type 2; here the "
        "orbits are Type 1 on every light.",
        ("arena", "series")),
    PaperFigure(
        13, "A spike on the sinusoidal solution's left sensor", "probes",
        _probe("sinusoidal", "left,spike,28,1,2", 40), "reproduced",
        "Light removed; at t = 28 the left sensor gets a spike (amplitude 2, decay time 1). Intact (solid) "
        "the robot switches from driving backwards to forwards for a while; with the left interference "
        "removed (dashed) the same spike does not make it drive forwards at all, as the paper reports: the "
        "response depends on the self-caused stimulation. With amplitude 1 and decay 0.5 the intact "
        "response is too brief to reverse the robot.",
        ("main",)),
)
"""The paper's figures in order; every one comes from the model (Figure 4 from its equations alone)."""
BY_NUMBER = {f.number: f for f in FIGURES}

ARENA_HEIGHT = 440


@heavy
def build_part(number: int, part: str):
    """(plotly figure, a one-line live note) of part ``part`` of paper figure ``number``."""
    fig = BY_NUMBER[number]
    q = fig.query
    if fig.page == "model":
        return figures.interference_figure(float(q["lam"]), float(q["s"])), ""
    if fig.page == "explore":
        s, problems = est.from_query(q)
        if problems:
            raise ValueError(problems[0])
        view = est.build_view(s.solution, s.interference, s.lam, s.duration, s.mode, s.light[0], s.light[1],
                              s.focus, s.t)
        run = view.run
        note = f"Live: {orbit_summary(run.labels, orbit_types(run))} (last half of T = {s.duration:g})."
        if part == "arena":
            return figures.arena_figure(run, star_time=view.solution.evolution_duration, t=s.t), note
        label = int(run.labels[view.focus_index])
        return (figures.timeseries_figure(run, view.focus_index, genome=view.genome, t=s.t,
                                          narrow=len(fig.parts) > 1),  # beside its arena (Figure 12)
                f"Light {label}: distance at T = {run.final_distance[view.focus_index]:.2f}.")
    if fig.page == "rainclouds":
        s, problems = rcs.rainclouds_from_query(q)
        if problems:
            raise ValueError(problems[0])
        view = rcs.build_rainclouds(s.solutions, s.t0, s.t1, s.psi, s.interference, s.lam)
        return raincloud_figure(view.samples, squared=s.psi, window=view.window), ""
    if fig.page == "lesions":
        s, problems = les.lesions_from_query(q)
        if problems:
            raise ValueError(problems[0])
        view = les.build_lesions(s.solution, s.lesions, s.duration, s.threshold, s.interference, s.lam)
        c = view.comparison
        note = (f"Live: {lesion_words(s.lesions)} reaches {int(c.reached_lesioned.sum())} of 12 lights, "
                f"intact {int(c.reached_intact.sum())} of 12 (distance at T = {s.duration:g} below "
                f"{s.threshold:g}).")
        return figures.arena_figure(c.lesioned, star_time=None, t=s.duration), note
    s, problems = prs.probes_from_query(q)
    if problems:
        raise ValueError(problems[0])
    p = s.probe
    view = prs.build_probes(s.solution, "off" if s.light is None else s.light, p.side, p.kind, p.onset,
                            p.duration, p.amplitude, list(s.a), list(s.b), s.duration, s.interference, s.lam)
    peaks = ", ".join(f"{name}: {r['max_net']:.2f}" for name, r in view.responses.items())
    note = f"Live: peak m_L + m_R within {prs.RESPONSE_SPAN:g} of the onset, {peaks}."
    return probe_figure(view.runs, view.genome, light=view.light_index), note


def data_frame(number: int):
    """The data behind paper figure ``number`` (what its page's download gives), as a pandas DataFrame."""
    import pandas as pd

    fig = BY_NUMBER[number]
    q = fig.query
    if fig.page == "model":
        m = np.linspace(-1.0, 1.0, 401)
        frame = pd.DataFrame({"m": m})
        for kind in ("sigmoid", "squared"):
            frame[f"psi_{kind}"] = figures.interference_curves(kind, m)
        return frame
    if fig.page == "explore":
        s, _ = est.from_query(q)
        view = est.build_view(s.solution, s.interference, s.lam, s.duration, s.mode, s.light[0], s.light[1],
                              s.focus, s.t)
        return view.run.to_frame()
    if fig.page == "rainclouds":
        s, _ = rcs.rainclouds_from_query(q)
        view = rcs.build_rainclouds(s.solutions, s.t0, s.t1, s.psi, s.interference, s.lam)
        return motor_frame(view.runs, view.window, squared=s.psi)
    if fig.page == "lesions":
        s, _ = les.lesions_from_query(q)
        view = les.build_lesions(s.solution, s.lesions, s.duration, s.threshold, s.interference, s.lam)
        return runs_frame({"intact": view.comparison.intact, "lesioned": view.comparison.lesioned})
    s, _ = prs.probes_from_query(q)
    p = s.probe
    view = prs.build_probes(s.solution, "off" if s.light is None else s.light, p.side, p.kind, p.onset,
                            p.duration, p.amplitude, list(s.a), list(s.b), s.duration, s.interference, s.lam)
    frame = runs_frame(view.runs)
    shown = int(next(iter(view.runs.values())).labels[view.light_index])
    return frame[frame["light"] == shown].reset_index(drop=True)
