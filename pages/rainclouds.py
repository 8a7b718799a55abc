"""Rainclouds: the distribution of motor activity (or of ψ = m²) over the 12 clock lights (Figures 5, 8).

URL query parameters (all optional; the page writes them back as you change
the controls; a bad value shows a message and falls back to its default):

============  ===========================================================  ===============================
parameter     meaning                                                      default
============  ===========================================================  ===============================
solutions     library ids, comma separated                                 ancestor,control,sigmoid,
                                                                           squared,sinusoidal
t0, t1        the time window t0 ≤ t ≤ t1 (0 ≤ t0 < t1 ≤ 200)             20, 50
psi           0: motor activity m (Figure 5); 1: ψ = m² of it for every    0
              solution (Figure 8); own: the interference ψ each solution
              made under its own function (a custom ψ included)
interference  ``own``: each solution in its own evolution condition, or    own
              one function for all: none, sigmoid, squared, sinusoidal
lam           λ of that function (ignored with ``own``)                    0.5
============  ===========================================================  ===============================

Example: ``/rainclouds?solutions=ancestor,sigmoid&t0=20&t1=50&psi=own&interference=own``.

The window does not follow the solutions' evolution T: the paper reads motor activity over
20 ≤ t ≤ 50 for every solution. Under the sigmoid interference the motor view marks |m| = p (the
sigmoid's threshold, selfcause.core.params) and the page says, per side, the share of the window below it.
"""

from __future__ import annotations

import dash
from dash import Input, State, callback, dcc, html

from selfcause.analysis.paper import motor_frame, raincloud_rows
from selfcause.figures.analysis import POINTS_PER_CLOUD, raincloud_figure
from selfcause.library import default_library

from . import _analysis_common as ui
from . import _rainclouds_state as st
from ._common import heavy_slot, message, problem_text, safe_layout
from ._protocol import Ids, UrlSync, first_view, frame_download, outputs, unchanged

dash.register_page(__name__, path="/rainclouds", name="Rainclouds", title="selfcause: Rainclouds", order=2)

# Every element id of the page, for its layout and its callbacks (ID.x is "rc-x").
ID = Ids("rc", "solutions", "t0", "t1", "psi", "interference", "lam", "url_message", "message",
         "conditions", "graph", "table", "stats", "shares")

URL = UrlSync("rc")
LAM = ui.lam_slider("rc")
"""λ of a chosen function: the box ID.lam, its slider LAM.slider."""
CONTROLS = (ID.solutions, ID.t0, ID.t1, ID.psi, ID.interference, ID.lam)
MOTOR_NAMES = {"motor_left": "left m_L", "motor_right": "right m_R"}


@safe_layout
def layout(**query):
    return first_view(_layout(**query), SHOWN, update, CONTROLS)


def _layout(**query):
    library = default_library()
    state, problems = st.rainclouds_from_query(query, library)
    return ui.runs_page(URL, ID, problems, state, controls=[
        ui.label("Solutions", dcc.Dropdown(id=ID.solutions, options=ui.solution_options(library),
                                           value=list(state.solutions), multi=True, clearable=False)),
        ui.label("Time window (model time units)", html.Div(className="xy", children=[
            html.Label("from", htmlFor=ID.t0),
            dcc.Input(id=ID.t0, type="number", value=state.t0, step="any", debounce=True,
                      className="number-input"),
            html.Label("to", htmlFor=ID.t1),
            dcc.Input(id=ID.t1, type="number", value=state.t1, step="any", debounce=True,
                      className="number-input"),
        ]), hint=f"0 ≤ from < to ≤ {st.RC_MAX_T:g}; the paper uses 20 to 50"),
        ui.label("Show", dcc.RadioItems(id=ID.psi, value=_radio_value(state.psi), className="radio",
                                        options=[
            {"label": " motor activity m (Figure 5)", "value": 0},
            {"label": " ψ = m² of it, for every solution (Figure 8)", "value": 1},
            {"label": " each solution's own interference ψ", "value": st.OWN_PSI}]),
            hint="Figure 8 squares every solution's motors, as if each ran under ψ = m²; the last view "
                 "shows the ψ each one's own function made"),
    ], main=[
        ui.graph(ID.graph, 540),
        html.Div(id=ID.shares, className="summary"),
        html.Div(className="key", children=(
            "Each solution's cloud pools every sample (Δt = 0.01) of both motors on all 12 clock "
            "lights within the window. Box: quartiles with the median as a line; × the mean; "
            "whiskers reach the furthest sample within 1.5 IQR of the box. Right of the box: a "
            f"half-violin (kernel density); left: {POINTS_PER_CLOUD} of the samples (a fixed-seed "
            "draw), jittered sideways.")),
        html.H3("Statistics"),
        html.Div(id=ID.table, className="table-scroll"),
    ], summary_id=ID.conditions)


def _radio_value(psi):
    return psi if psi == st.OWN_PSI else int(bool(psi))


def _shares(view) -> list:
    """Per sigmoid solution and side: the share of the window with |m| below the threshold p."""
    s, lines = view.state, []
    for sid, shares in view.shares().items():
        p = view.thresholds()[sid]
        lines.append(html.Div(
            f"{sid} (sigmoid): |m_L| < {p:g} for {100 * shares['left']:.0f} % and |m_R| < {p:g} for "
            f"{100 * shares['right']:.0f} % of {s.t0:g} ≤ t ≤ {s.t1:g} (all 12 lights)."))
    if lines:
        lines.append(html.Div(
            "Dashed lines in the motor view: |m| = p, the sigmoid's threshold (ψ ≈ 0 below it). The shares "
            "are the census's below-threshold measure.", className="hint"))
    return lines


def _conditions_note(view):
    own = view.state.interference == ui.OWN
    head = "Each solution runs in its own evolution condition: " if own else "All solutions run in "
    if not own:
        return head + ui.condition_words(next(iter(view.conditions.values()))) + " (chosen above)."
    return head + "; ".join(f"{sid} in {ui.condition_words(c)}" for sid, c in view.conditions.items()) + "."


def _stats_table(view):
    unit = "ψ" if view.state.own_psi else "ψ = m²" if view.state.psi else "m"
    rows = [[r["solution"], MOTOR_NAMES[r["motor"]], r["n"], r["min"], r["q1"], r["median"], r["mean"],
             r["q3"], r["max"]] for r in raincloud_rows(view.samples)]
    return ui.table(["solution", f"motor ({unit})", "samples", "min", "Q1", "median", "mean", "Q3", "max"],
                    rows, id=ID.stats)


SHOWN = outputs(figure=(ID.graph, "figure"), table=(ID.table, "children"),
                conditions=(ID.conditions, "children"), message=(ID.message, "children"),
                query=URL.output(), lam_disabled=(ID.lam, "disabled"), shares=(ID.shares, "children"))


@callback(output=SHOWN, inputs=[Input(c, "value") for c in CONTROLS], prevent_initial_call=True)
def update(solutions, t0, t1, psi, interference, lam):
    """Controls -> checked state -> (cached) runs -> raincloud figure and table."""
    disabled = interference == ui.OWN
    try:
        with heavy_slot():  # the figure of eight solutions' samples is heavy too: build it in the slot
            view = st.build_rainclouds(solutions, t0, t1, psi, interference, lam)
            fig = raincloud_figure(view.samples, squared=view.state.psi is True, window=view.window,
                                   psi_names=view.psi_names(), thresholds=view.thresholds())
            return {"figure": fig, "table": _stats_table(view), "conditions": _conditions_note(view),
                    "message": None, "query": view.state.to_query(), "lam_disabled": disabled,
                    "shares": _shares(view)}
    except Exception as exc:  # refused: the figure stays, and so does the URL that says what it shows
        return unchanged(SHOWN, message=message(problem_text(exc)), lam_disabled=disabled)


def warm_up() -> None:
    """The first visit's runs (the default view), simulated before the app serves (app.warm_pages)."""
    layout()


def _frame(solutions, t0, t1, psi, interference, lam):
    """The samples behind the clouds: solution, light, t, m_L, m_R (and ψ with a ψ view)."""
    view = st.build_rainclouds(solutions, t0, t1, psi, interference, lam)
    s = view.state
    kind = "own-psi" if s.own_psi else "psi" if s.psi else "motor"
    return (motor_frame(view.runs, view.window, squared=s.psi is True, recorded_psi=s.own_psi),
            f"selfcause-rainclouds-{kind}-t{s.t0:g}-{s.t1:g}")


download = frame_download("rc", [State(c, "value") for c in CONTROLS], _frame)
