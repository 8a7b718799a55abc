"""Lesions: a solution intact and lesioned, side by side on the 12 clock lights (Figure 9).

URL query parameters (all optional; the page writes them back as you change
the controls; a bad value shows a message and falls back to its default):

============  ===========================================================  ==================
parameter     meaning                                                      default
============  ===========================================================  ==================
solution      a library id                                                 squared
lesions       comma separated: interference-left, interference-right,      interference-left
              environment-left, environment-right
duration      trial duration T, 10 ≤ T ≤ 1000 (runs use the trace kernel)  the solution's evolution T
threshold     a light is reached if the distance at T is below this        0.5
interference  ``own`` (the solution's evolution condition) or a function   own
lam           λ of that function (ignored with ``own``)                    0.5
clamp_neuron  a neuron 1..10 (the paper's numbering) whose output σ(y + β)  none
              is clamped (beyond the paper; runs use the record kernel
              then); an older URL's ``neuron=I`` (the index 0..9) is read
clamp         its clamp: ``mean`` (its mean over the intact run) or ``0``  mean
clamp_from    the time the clamp starts                                    0
light         the clock light 1..12 whose intact and lesioned time series  1
              are shown under the arenas
============  ===========================================================  ==================

Picking another solution sets T to its evolution T (the lights reached are those of the trial it was
evolved for); a ``duration`` in the URL wins when the page opens.

Example: ``/lesions?solution=squared&lesions=interference-left&duration=200&threshold=0.5&light=3``.
"""

from __future__ import annotations

import dash
from dash import Input, Output, State, callback, dcc, html, no_update

from selfcause import figures
from selfcause.analysis.paper import orbit_summary, runs_frame
from selfcause.library import default_library
from selfcause.model.sim import LESIONS

from . import _analysis_common as ui
from . import _lesions_state as st
from ._common import message, problem_text, safe_layout
from ._neurons import neuron_words
from ._protocol import Ids, UrlSync, first_view, frame_download, outputs, unchanged
from ._slider import SliderBox

dash.register_page(__name__, path="/lesions", name="Lesions", title="selfcause: Lesions", order=3)

# Every element id of the page, for its layout and its callbacks (ID.x is "le-x").
ID = Ids("le", "solution", "lesions", "duration", "threshold", "interference", "lam", "neuron", "clamp",
         "clamp_from", "url_message", "message", "condition", "intact_title", "intact", "lesioned_title",
         "lesioned", "key", "table", "lights_table", "psi", "light", "series_title", "series_intact",
         "series_lesioned", "series_intact_title", "series_lesioned_title", "shares")

URL = UrlSync("le")
LAM = ui.lam_slider("le")
"""λ of a chosen function: the box ID.lam, its slider LAM.slider."""
SERIES_LESIONED = ui.LazyGraph(ID.series_lesioned, 600)
"""The lesioned time series, drawn as the reader scrolls toward it: on a 1280x800 screen it starts 1.8
screens down, under the arenas and the intact series (a first load draws three figures, not four)."""
CONTROLS = (ID.solution, ID.lesions, ID.duration, ID.threshold, ID.interference, ID.lam,
            ID.neuron, ID.clamp, ID.clamp_from)
LIGHT_OPTIONS = [{"label": f"clock light {h}", "value": h} for h in range(1, 13)]
DURATION_MARKS = {10: "10", 200: "200", 500: "500", 1000: "1000"}
DURATION = SliderBox(ID.duration, lo=st.LE_MIN_SLIDER, hi=st.LE_MAX_T, step=1, marks=DURATION_MARKS)
"""T: the box ID.duration (what the callback reads), its slider DURATION.slider."""


def _intact_and_lesioned(class_name, heading, intact, lesioned, height):
    """Two figures side by side, intact then lesioned, each under its title: (title id, graph id) each."""
    return html.Div(className=class_name, children=[
        html.Div(children=[heading(id=title, children=words), ui.graph(graph, height)])
        for (title, graph), words in ((intact, "Intact"), (lesioned, "Lesioned"))])


@safe_layout
def layout(**query):
    return first_view(_layout(**query), SHOWN, update, (*CONTROLS, ID.psi, ID.light))


def _layout(**query):
    library = default_library()
    state, problems = st.lesions_from_query(query, library)
    return ui.runs_page(URL, ID, problems, state, controls=[
        ui.solution_control(ID.solution, library, state.solution),
        ui.label("Lesions (one or several)", dcc.Checklist(
            id=ID.lesions, className="checklist", value=[x for x in LESIONS if x in state.lesions],
            options=[{"label": f" {ui.LESION_NAMES[x]}", "value": x} for x in LESIONS]),
            hint="no X interference: ψ = 0 on that sensor; blind: s = 0 there"),
        ui.neuron_clamp_control(
            ID, state.neuron, state.clamp, state.clamp_from,
            hint="its mean over the intact run of each light; combines with the lesions above"),
        ui.label("Duration T (time units)", DURATION.components(state.duration),
            hint=f"{st.LE_MIN_SLIDER:g} ≤ T ≤ {st.LE_MAX_T:g}; starts at the solution's evolution T; "
                 "long runs show the orbit that each trajectory settles into"),
        ui.label("Time series of", dcc.Dropdown(
            id=ID.light, options=LIGHT_OPTIONS, value=state.light, clearable=False, searchable=False),
            hint="its sensors, motors and neurons, intact and lesioned, under the arenas"),
        ui.label("Reached: distance at T below", dcc.Input(
            id=ID.threshold, type="number", value=state.threshold, step="any", debounce=True,
            className="number-input")),
    ], main=[
        _intact_and_lesioned("pair", html.H3, (ID.intact_title, ID.intact), (ID.lesioned_title, ID.lesioned),
                             470),
        html.Div(id=ID.key, className="key"),
        html.H3(id=ID.series_title, children="Time series"),
        html.Div(id=ID.shares, className="summary threshold-shares"),
        html.Div(className="series-pair", children=[
            html.Div([html.H4("Intact", id=ID.series_intact_title), ui.graph(ID.series_intact, 600)]),
            html.Div([html.H4("Lesioned", id=ID.series_lesioned_title), SERIES_LESIONED.components()]),
        ]),
        html.Div(className="key", children=(
            "Rows: each sensor's light s (solid), interference ψ (dotted) and mixed input s′; the motors "
            "m_L, m_R and their sum; the neurons' outputs σ(y + β). The dotted vertical line is t = T; "
            "under the sigmoid interference dashed lines mark |m| = p, below which ψ is near 0.")),
        html.Div(id=ID.table, className="table-scroll"),
        ui.orbit_key(),
        ui.orbit_rule_box(),
    ], summary_id=ID.condition, psi=state.psi)


def _words(state) -> str:
    """The lesions in words, a clamped neuron included."""
    parts = [] if not state.lesions else [ui.lesion_words(state.lesions)]
    if state.neuron is not None:
        to = "its mean" if state.clamp == "mean" else "0"
        parts.append(f"{neuron_words(state.neuron)} clamped to {to}"
                     + (f" from t = {state.clamp_from:g}" if state.clamp_from else ""))
    return " + ".join(parts) or "intact"


def _title(run_name, reached, n):
    return f"{run_name}: {int(reached.sum())} of {n} lights reached"


LIGHTS_PER_TABLE = 6
"""The per-light table comes in halves (lights 1-6, 7-12), which sit side by side on a wide screen and
one under the other on a narrow one: all twelve fit 768 px without a sideways scroll."""


def _table(view):
    """Per light: the distance at T (✓ reached) and the orbit type, intact and lesioned."""
    c = view.comparison
    runs = (("intact", c.intact, c.reached_intact, view.intact_types),
            ("lesioned", c.lesioned, c.reached_lesioned, view.lesioned_types))
    halves = []
    for first in range(0, len(c.intact.labels), LIGHTS_PER_TABLE):
        part = slice(first, first + LIGHTS_PER_TABLE)
        rows = []
        for name, run, reached, types in runs:
            rows.append(html.Tr([html.Th(f"{name}: distance")] + [
                html.Td(f"{d:.2f}{' ✓' if r else ''}", className="num" + (" reached" if r else ""))
                for d, r in zip(run.final_distance[part], reached[part], strict=True)]))
            rows.append(html.Tr([html.Th(f"{name}: orbit")]
                                + [html.Td(ui.orbit_cell(t)) for t in types[part]]))
        labels = ui.light_header(c.intact.labels[part])
        head = html.Thead(html.Tr([html.Th("light")] + [html.Th(h) for h in labels]))
        halves.append(html.Table([head, html.Tbody(rows)], className="table lights-table"))
    return html.Div(halves, className="lights-tables", id=ID.lights_table)


def _key(view):
    c = view.comparison
    labels = c.intact.labels
    star = view.solution.evolution_duration
    return [f"✓ reached (distance at T < {c.threshold:g}). Orbit types are read from the last half of the "
            f"run (t ≥ {view.state.duration / 2:g}): intact, {orbit_summary(labels, view.intact_types)}; "
            f"lesioned, {orbit_summary(labels, view.lesioned_types)}. ",
            f"★ at t = {star:g} (the evolution trial); ● light; large ▲ the robot at T."
            if star <= view.state.duration else "● light; large ▲ the robot at T."]


def _share_words(shares: dict, p: float, window: str) -> str:
    return (f"|m_L| < {p:g} for {100 * shares['left']:.0f} % and |m_R| < {p:g} for "
            f"{100 * shares['right']:.0f} % of {window}")


def _shares(view) -> list:
    """Under the sigmoid: per run and side, the share of 0 ≤ t ≤ T with |m| below its threshold p."""
    condition = view.comparison.intact.condition
    if condition.interference != "sigmoid":
        return []
    p, s = condition.params.sigmoid_p, view.state
    window = f"0 ≤ t ≤ {s.duration:g}"
    lines = []
    for name, shares in view.shares().items():
        lines.append(html.Div(f"{name.capitalize()}: light {s.light}, "
                              f"{_share_words(shares['light'], p, window)}; all 12 lights, "
                              f"{_share_words(shares['all'], p, window)}."))
    return [*lines, html.Div(f"p = {p:g} is the sigmoid's threshold: ψ ≈ 0 below it (the census's "
                             "below-threshold measure, here over this run).", className="hint")]


SHOWN = outputs(intact=(ID.intact, "figure"), lesioned=(ID.lesioned, "figure"),
                intact_title=(ID.intact_title, "children"),
                lesioned_title=(ID.lesioned_title, "children"),
                table=(ID.table, "children"), key=(ID.key, "children"),
                condition=(ID.condition, "children"), message=(ID.message, "children"),
                query=URL.output(), lam_disabled=(ID.lam, "disabled"),
                series_intact=(ID.series_intact, "figure"), series_lesioned=SERIES_LESIONED.output(),
                series_title=(ID.series_title, "children"),
                series_intact_title=(ID.series_intact_title, "children"),
                series_lesioned_title=(ID.series_lesioned_title, "children"), shares=(ID.shares, "children"))


def _series(view) -> dict:
    """The chosen light's time series, intact and lesioned, with their titles."""
    s, genome = view.state, view.genome
    figs = {name: figures.timeseries_figure(run, 0, genome=genome, t=s.duration, narrow=True)  # side by side
            for name, run in view.series.items()}
    return {"series_intact": figs["intact"], "series_lesioned": figs["lesioned"],
            "series_title": f"Time series of clock light {s.light}, 0 ≤ t ≤ {s.duration:g}",
            "series_intact_title": f"Intact: light {s.light}",
            "series_lesioned_title": f"{_words(s).capitalize()}: light {s.light}",
            "shares": _shares(view)}


@callback(output=SHOWN, inputs=[*(Input(c, "value") for c in CONTROLS), Input(ID.psi, "value"),
                                Input(ID.light, "value")], prevent_initial_call=True)
def update(solution, lesions, duration, threshold, interference, lam, neuron="none", clamp="mean",
           clamp_from=0.0, psi="", light=st.DEFAULT_SERIES_LIGHT):
    """Controls -> checked state -> (cached) intact and lesioned runs -> two arenas, a table, one light's
    time series intact and lesioned."""
    disabled = interference == ui.OWN
    try:
        view = st.build_lesions(solution, lesions, duration, threshold, interference, lam, neuron, clamp,
                                clamp_from, psi=psi, light=light)
        c, s = view.comparison, view.state
        star = view.solution.evolution_duration
        arenas = [figures.arena_figure(run, star_time=star, t=s.duration) for run in (c.intact, c.lesioned)]
        n = len(c.intact.labels)
        titles = [_title("Intact", c.reached_intact, n),
                  _title(_words(s).capitalize(), c.reached_lesioned, n)]
        own = " (its evolution condition)" if s.interference == ui.OWN else " (chosen)"
        note = (f"{s.solution} in {ui.condition_words(c.intact.condition)}{own}, T = {s.duration:g}; "
                f"lesioned: {_words(s)}. A light is reached if the distance at T is below "
                f"{c.threshold:g}.")
        return {"intact": arenas[0], "lesioned": arenas[1], "intact_title": titles[0],
                "lesioned_title": titles[1], "table": _table(view), "key": _key(view), "condition": note,
                "message": None, "query": s.to_query(), "lam_disabled": disabled, **_series(view)}
    except Exception as exc:  # refused: the figures stay, and so does the URL that says what they show
        return unchanged(SHOWN, message=message(problem_text(exc)), lam_disabled=disabled)


@callback(Output(ID.duration, "value"), Input(ID.solution, "value"), prevent_initial_call=True)
def own_duration(solution):
    """Picking a solution sets T to its own evolution T (the URL's duration holds when the page opens)."""
    try:
        return ui.own_duration(default_library().get(solution), st.LE_MIN_SLIDER, st.LE_MAX_T)
    except (LookupError, ValueError):
        return no_update


def warm_up() -> None:
    """The first visit's runs and figures (the default view), computed before the app serves
    (app.warm_pages)."""
    layout()


def _frame(solution, lesions, duration, threshold, interference, lam, neuron="none", clamp="mean",
           clamp_from=0.0, psi="", light=st.DEFAULT_SERIES_LIGHT):
    """Both runs (a column ``run``: intact or lesioned): light, t, x, y, α, m_L, m_R, decimated as shown."""
    view = st.build_lesions(solution, lesions, duration, threshold, interference, lam, neuron, clamp,
                            clamp_from, psi=psi)
    frame = runs_frame({"intact": view.comparison.intact, "lesioned": view.comparison.lesioned})
    s = view.state
    parts = sorted(s.lesions)
    if s.neuron is not None:  # the paper's number, as the page names it: neuron4-mean-from5
        parts.append(f"neuron{s.neuron + 1}-{s.clamp}" + (f"-from{s.clamp_from:g}" if s.clamp_from else ""))
    lesioned = "+".join(parts)
    return frame, f"selfcause-lesions-{s.solution}-{lesioned}-T{s.duration:g}"


download = frame_download("le", [*(State(c, "value") for c in CONTROLS), State(ID.psi, "value"),
                                 State(ID.light, "value")], _frame)
