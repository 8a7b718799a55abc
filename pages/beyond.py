"""Beyond the paper: replayed interference (the reafference test) and single-neuron lesions.

URL query parameters (all optional; the page writes them back as you change the
controls; a bad value shows a message and falls back to its default):

============  ==============================================================  ==========
parameter     meaning                                                         default
============  ==============================================================  ==========
view          ``replay`` (intact against replayed), ``neurons`` (a table)    replay
              or ``robustness`` (curves of fitness and lights against λ)
solution      a library id                                                    squared
interference  ``own`` (the solution's evolution condition) or a function      own
lam           λ of that function (ignored with ``own``)                       0.5
duration      trial duration T, 1 ≤ T ≤ 200                                   20
mode          replay: ``own``, ``yoked``, ``delayed``, ``mean`` or ``constant``   yoked
sides         replayed sides: ``left,right``, ``left`` or ``right``           left,right
yoked         ``+K`` (the light K further on, 1..11) or a light 1..12         +6
delay         the delay δ of a delayed replay (time units, 0 < δ ≤ 10)        0.5
constant      the value V of a constant replay (ψ = V, 0 ≤ V ≤ 1)             0.5
clamp         neurons view: clamp each neuron to its ``mean`` output or ``0``  mean
solutions     robustness view: comma-separated library ids, one curve each  the paper's five
============  ==============================================================  ==========

Example: ``/beyond?view=replay&solution=squared&mode=delayed&delay=1``.
"""

from __future__ import annotations

import dash
from dash import Input, callback, dcc, html

from selfcause import figures
from selfcause.figures.analysis import robustness_figure
from selfcause.library import default_library

from . import _analysis_common as ui
from . import _beyond_state as st
from ._common import message, problem_text, safe_layout
from ._neurons import NEURON_OPTIONS
from ._protocol import Ids, UrlSync, first_view, outputs, unchanged

dash.register_page(__name__, path="/beyond", name="Beyond", title="selfcause: beyond the paper", order=7)

# Every element id of the page, for its layout and its callbacks (ID.x is "by-x").
ID = Ids("by", "view", "solution", "interference", "lam", "duration", "mode", "sides", "yoked", "delay",
         "clamp", "solutions", "url_message", "solution_control", "solutions_control", "replay_controls",
         "neuron_controls", "message", "condition", "arenas", "intact_title", "intact", "replayed_title",
         "replayed", "robustness", "robustness_graph", "table", "explain", "counts", "psi", "constant",
         "reading")

URL = UrlSync("by")
LAM = ui.lam_slider("by")
"""λ of a chosen function: the box ID.lam, its slider LAM.slider."""
CONTROLS = (ID.view, ID.solution, ID.interference, ID.lam, ID.duration, ID.mode, ID.sides,
            ID.yoked, ID.delay, ID.clamp, ID.solutions)
YOKED_OPTIONS = ([{"label": "the opposite light (+6)", "value": "+6"},
                  {"label": "the next light (+1)", "value": "+1"}]
                 + [{"label": f"light {h}'s recording", "value": str(h)} for h in range(1, 13)])


@safe_layout
def layout(**query):
    return first_view(_layout(**query), SHOWN, update, (*CONTROLS, ID.psi, ID.constant))


def _layout(**query):
    library = default_library()
    state, problems = st.beyond_from_query(query, library)
    return ui.analysis_layout(URL, ID.url_message, problems, controls=[
        ui.label("View", dcc.RadioItems(
            id=ID.view, value=state.view, className="radio",
            options=[{"label": " Replayed interference", "value": "replay"},
                     {"label": " Neuron lesions (table)", "value": "neurons"},
                     {"label": " λ robustness (curves)", "value": "robustness"}])),
        ui.solution_control(ID.solution, library, state.solution, id=ID.solution_control,
                            hidden=state.view == "robustness"),
        ui.label("Solutions (one curve each)", dcc.Dropdown(
            id=ID.solutions, options=ui.solution_options(library), value=list(state.solutions),
            multi=True, clearable=False), id=ID.solutions_control,
            hidden=state.view != "robustness"),
        *ui.condition_controls("by", state.interference, state.lam, psi=state.psi),
        ui.label("Duration T (time units)", dcc.Input(
            id=ID.duration, type="number", value=state.duration, step="any", debounce=True,
            className="number-input"), hint=f"1 ≤ T ≤ {st.BY_MAX_T:g}"),
        html.Div(id=ID.replay_controls, hidden=state.view != "replay", children=[
            ui.label("Replay ψ(t) from a recording", dcc.RadioItems(
                id=ID.mode, value=state.mode, className="radio",
                options=[{"label": " own (the same light's: a check)", "value": "own"},
                         {"label": " yoked (another light's)", "value": "yoked"},
                         {"label": " delayed (its own, δ late)", "value": "delayed"},
                         {"label": " mean (its own mean ψ, held constant)", "value": "mean"},
                         {"label": " constant (ψ = V)", "value": "constant"}])),
            ui.label("Sides", dcc.Checklist(
                id=ID.sides, value=list(state.sides), className="checklist",
                options=[{"label": " left", "value": "left"},
                         {"label": " right", "value": "right"}])),
            ui.label("Yoked to", dcc.Dropdown(id=ID.yoked, options=YOKED_OPTIONS, value=state.yoked,
                                              clearable=False, searchable=False)),
            ui.label("Delay δ", dcc.Input(id=ID.delay, type="number", value=state.delay, step="any",
                                          debounce=True, className="number-input"), hint="0 < δ ≤ 10"),
            ui.label("Constant V", dcc.Input(id=ID.constant, type="number", value=state.constant, step="any",
                                             debounce=True, className="number-input"), hint="0 ≤ V ≤ 1"),
        ]),
        html.Div(id=ID.neuron_controls, hidden=state.view != "neurons", children=[
            ui.label("Clamp each neuron's output σ(y + β) to", dcc.RadioItems(
                id=ID.clamp, value=state.clamp, className="radio",
                options=[{"label": " its mean over the intact run", "value": "mean"},
                         {"label": " 0", "value": "0"}])),
        ]),
    ], main=[
        html.Div(id=ID.message),
        html.Div(id=ID.condition, className="summary"),
        html.Div(id=ID.arenas, className="pair", children=[
            html.Div(children=[html.H3(id=ID.intact_title, children="Intact"),
                               ui.graph(ID.intact, 440)]),
            html.Div(children=[html.H3(id=ID.replayed_title, children="Replayed"),
                               ui.graph(ID.replayed, 440)]),
        ]),
        html.Div(id=ID.robustness, hidden=state.view != "robustness",
                 children=ui.graph(ID.robustness_graph, 460)),
        html.Div(id=ID.table, className="table-scroll"),
        html.P(id=ID.reading, className="reading"),
        html.Div(id=ID.explain, className="key"),
    ])


REPLAY_TEXT = ("Replays feed each sensor ψ(t) from a recording of the same solution's run instead of from "
               "its own motor: s' = λψ_recorded(t) + (1 − λ)s. Own replays the same light's recording and "
               "must reproduce the intact run exactly. Yoked gives every light the recording of the light "
               "six places on (the opposite clock light): the same kind of stimulation, no longer caused "
               "by this robot's movement. Delayed gives its own recording δ time units late. Mean gives "
               "each light a constant, the mean of its own recording over the trial, and removed gives "
               "ψ = 0. A controller that needs its interference to be its own fails yoked and delayed "
               "replays; one that avoids or ignores it does not care; one that passes the mean replay "
               "needs only how much interference there is on average, not how it changes.")
NEURON_TEXT = ("Each row clamps one neuron's output σ(y + β), the signal it sends to the others, to a "
               "constant for the whole run (neurons 1 and 2 are the inputs, 9 and 10 the motors: a motor's "
               "own command o(y) still follows its state). Lights whose neuron clamp keeps them reached do"
               " not need that neuron's variation; a drop shows which interneurons carry the light "
               "seeking.")


NEURON_NAMES = {int(o["value"]): o["label"] for o in NEURON_OPTIONS if o["value"] != "none"}
"""The neuron table's rows, as the picker names them: '2 (right input)', '5 (interneuron)'."""


ROBUSTNESS_TEXT = ("Each curve is one solution run on the 12 clock lights at λ = 0, 0.05, ..., 1 (all 21 "
                   "in one batch of the scoring kernel). A solution tuned to its own λ has a narrow valley"
                   " there; one that copes by avoiding or ignoring its interference keeps its lights over "
                   "a wide range of λ.")


def _at_most(lams, reached) -> str:
    """The λ values where the most lights are reached, as ranges: '0.45-0.5', '0-0.35, 0.5'."""
    best = [i for i, n in enumerate(reached) if n == max(reached)]
    parts, start = [], best[0]
    for a, b in zip(best, [*best[1:], None], strict=True):
        if b != a + 1:
            parts.append(f"{lams[start]:g}" if start == a else f"{lams[start]:g}-{lams[a]:g}")
            start = b
    return ", ".join(parts)


def _rows_table(rows, first):
    return ui.table([first, "lights reached", "mean fitness (lower is better)"],
                    [[str(r[first]), f"{r['reached']} of {r['lights']}", float(r["fitness"])] for r in rows],
                    class_name="table", id=ID.counts)


SHOWN = outputs(
    intact=(ID.intact, "figure"), replayed=(ID.replayed, "figure"),
    intact_title=(ID.intact_title, "children"), replayed_title=(ID.replayed_title, "children"),
    table=(ID.table, "children"), explain=(ID.explain, "children"), reading=(ID.reading, "children"),
    condition=(ID.condition, "children"), message=(ID.message, "children"),
    query=URL.output(), lam_disabled=(ID.lam, "disabled"),
    arenas_style=(ID.arenas, "style"), replay_hidden=(ID.replay_controls, "hidden"),
    neuron_hidden=(ID.neuron_controls, "hidden"), robustness_hidden=(ID.robustness, "hidden"),
    robustness=(ID.robustness_graph, "figure"), solution_hidden=(ID.solution_control, "hidden"),
    solutions_hidden=(ID.solutions_control, "hidden"))


@callback(output=SHOWN, inputs=[*(Input(c, "value") for c in CONTROLS), Input(ID.psi, "value"),
                                Input(ID.constant, "value")], prevent_initial_call=True)
def update(view, solution, interference, lam, duration, mode, sides, yoked, delay, clamp, solutions=(),
           psi="", constant=0.5):
    """Controls -> checked state -> runs (cached) -> two arenas and a counts table, or the neuron table."""
    disabled = interference == st.OWN
    # the pair's grid (a class) would override a hidden attribute, so a style hides it
    shown = {"arenas_style": {} if view == "replay" else {"display": "none"},
             "replay_hidden": view != "replay", "neuron_hidden": view != "neurons",
             "robustness_hidden": view != "robustness", "solution_hidden": view == "robustness",
             "solutions_hidden": view != "robustness"}
    try:
        if view == "robustness":
            v = st.build_robustness(solutions, duration, interference, lam, psi=psi)
            kinds = sorted({c.interference for c in v.conditions.values()})
            where = "its own interference function" if v.state.interference == st.OWN else "one function"
            note = (f"{', '.join(v.curves)}: each in {where} ({', '.join(kinds)}), T = {v.state.duration:g}, "
                    "λ = 0, 0.05, ..., 1 on the 12 clock lights.")
            rows = [[name, f"{lams[int(fit.argmin())]:g}", float(fit.min()), int(reached.max()),
                     _at_most(lams, reached)] for name, (lams, fit, reached) in v.curves.items()]
            tab = ui.table(["solution", "best λ", "its fitness", "most lights reached", "at λ"], rows,
                           id=ID.counts)
            return unchanged(SHOWN, **shown, table=tab, explain=ROBUSTNESS_TEXT, condition=note, message=None,
                             reading=None,
                             query=v.state.to_query(), lam_disabled=True,
                             robustness=robustness_figure(v.curves))
        if view == "neurons":
            v = st.build_neurons(solution, duration, interference, lam, clamp, psi=psi)
            rows = [{**r, "neuron": r["neuron"] if r["neuron"] == "intact"
                     else f"{NEURON_NAMES[r['neuron']]} clamped"} for r in v.rows]
            note = (f"{v.solution.id} in {ui.condition_words(v.condition)}, T = {v.state.duration:g}, each "
                    f"neuron clamped to {'its mean output' if v.state.clamp == 'mean' else '0'}.")
            return unchanged(SHOWN, **shown, table=_rows_table(rows, "neuron"), explain=NEURON_TEXT,
                             condition=note, message=None, query=v.state.to_query(), lam_disabled=disabled,
                             reading=None)
        v = st.build_replay(solution, mode, sides, yoked, delay, duration, interference, lam, clamp, psi=psi,
                            constant=0.5 if constant in (None, "") else constant)
        star = v.solution.evolution_duration
        intact, replayed = (figures.arena_figure(run, star_time=star, t=v.state.duration)
                            for run in (v.intact, v.replayed))
        chosen = v.rows[-1]
        note = (f"{v.solution.id} in {ui.condition_words(v.condition)}, T = {v.state.duration:g}. A light is "
                f"reached if the distance at T is below 0.5. The table: both sides replayed.")
        return unchanged(
            SHOWN, **shown, intact=intact, replayed=replayed,
            intact_title=f"Intact: {v.rows[0]['reached']} of {v.rows[0]['lights']} lights reached",
            replayed_title=f"{chosen['replay']}: {chosen['reached']} of {chosen['lights']} reached",
            table=_rows_table(v.rows, "replay"), explain=REPLAY_TEXT, condition=note, message=None,
            query=v.state.to_query(), lam_disabled=disabled, reading=v.reading)
    except Exception as exc:  # refused: the view shown stays (its figures, table and controls), and so
        # does the URL that says what it is
        return unchanged(SHOWN, message=message(problem_text(exc)), lam_disabled=disabled)


def warm_up() -> None:
    """The first visit's runs (the default view: the replay and its table of seven replays), simulated
    before the app serves (app.warm_pages)."""
    layout()
