"""Probes: an artificial stimulus on one sensor, and the response under two conditions (Figures 11, 13).

URL query parameters (all optional; the page writes them back as you change
the controls; a bad value shows a message and falls back to its default):

============  ==============================================================  ==============================
parameter     meaning                                                         default
============  ==============================================================  ==============================
solution      a library id                                                    squared
light         ``off`` (the light removed: the probe is seen alone) or a       off
              clock light 1..12
probe         SIDE,KIND,ONSET,DURATION,AMPLITUDE; KIND is spike, plateau,     right,spike-and-plateau,8,0.5,1
              spike-and-plateau or square (README, "Probes")
a, b          the two conditions overlaid (A solid, B dashed): ``intact``,    a=intact,
              or comma separated lesions, optionally with ``no-probe``        b=interference-left
duration      trial duration T, 0 < T ≤ 200, after the probe's onset          the solution's evolution T
interference  ``own`` (the solution's evolution condition) or a function      own
lam           λ of that function (ignored with ``own``)                       0.5
============  ==============================================================  ==============================

Picking another solution sets T to its evolution T; a ``duration`` in the URL wins when the page opens.

Example: ``/probes?solution=squared&light=off&probe=right,spike-and-plateau,8,0.5,1&a=intact&b=interference-left&duration=20``.
"""  # noqa: E501 (the example URL is one line)

from __future__ import annotations

import dash
from dash import Input, Output, State, callback, dcc, html, no_update

from selfcause.analysis.paper import runs_frame
from selfcause.figures.analysis import probe_figure
from selfcause.library import default_library
from selfcause.model.sim import LESIONS, PROBE_KINDS

from . import _analysis_common as ui
from . import _probes_state as st
from ._common import message, problem_text, safe_layout
from ._protocol import Ids, UrlSync, first_view, frame_download, outputs, unchanged

dash.register_page(__name__, path="/probes", name="Probes", title="selfcause: Probes", order=4)

# Every element id of the page, for its layout and its callbacks (ID.x is "pr-x").
ID = Ids("pr", "solution", "light", "side", "kind", "onset", "probe_duration", "amplitude", "a", "b",
         "duration", "interference", "lam", "url_message", "message", "condition", "graph", "table_title",
         "table", "response")

URL = UrlSync("pr")
LAM = ui.lam_slider("pr")
"""λ of a chosen function: the box ID.lam, its slider LAM.slider."""
CONTROLS = (ID.solution, ID.light, ID.side, ID.kind, ID.onset, ID.probe_duration, ID.amplitude,
            ID.a, ID.b, ID.duration, ID.interference, ID.lam)
CONDITION_OPTIONS = ([{"label": f" {ui.LESION_NAMES[x]}", "value": x} for x in LESIONS]
                     + [{"label": " no probe (baseline)", "value": st.NO_PROBE}])
LIGHT_OPTIONS = ([{"label": "removed (the probe alone)", "value": "off"}]
                 + [{"label": f"clock light {h}", "value": str(h)} for h in range(1, 13)])


@safe_layout
def layout(**query):
    return first_view(_layout(**query), SHOWN, update, CONTROLS)


def _layout(**query):
    library = default_library()
    state, problems = st.probes_from_query(query, library)
    p = state.probe
    return ui.runs_page(URL, ID, problems, state, controls=[
        ui.solution_control(ID.solution, library, state.solution),
        ui.label("Light", dcc.Dropdown(id=ID.light, options=LIGHT_OPTIONS, clearable=False,
                                       value="off" if state.light is None else str(state.light))),
        html.Fieldset(className="probe-box", children=[
            html.Legend("Probe stimulus p(t)"),
            dcc.RadioItems(id=ID.side, value=p.side, className="radio inline", options=[
                {"label": " left sensor", "value": "left"},
                {"label": " right sensor", "value": "right"}]),
            dcc.Dropdown(id=ID.kind, options=list(PROBE_KINDS), value=p.kind, clearable=False,
                         searchable=False),
            html.Div(className="probe-numbers", children=[
                ui.number_box(ID.onset, p.onset, "onset"),
                ui.number_box(ID.probe_duration, p.duration, "duration d"),
                ui.number_box(ID.amplitude, p.amplitude, "amplitude A"),
            ]),
            html.Div("spike A·e^(−u/d); plateau: a ramp over d to A; spike-and-plateau jumps to A "
                     "and relaxes to A/2; square: A for d (u = t − onset)", className="hint"),
        ]),
        ui.label("Condition A (solid lines)", dcc.Checklist(
            id=ID.a, className="checklist", options=CONDITION_OPTIONS,
            value=[o["value"] for o in CONDITION_OPTIONS if o["value"] in state.a]),
            hint="nothing ticked: intact"),
        ui.label("Condition B (dashed lines)", dcc.Checklist(
            id=ID.b, className="checklist", options=CONDITION_OPTIONS,
            value=[o["value"] for o in CONDITION_OPTIONS if o["value"] in state.b])),
        ui.label("Duration T (time units)", dcc.Input(
            id=ID.duration, type="number", value=state.duration, step="any", debounce=True,
            className="number-input"), hint=f"0 < T ≤ {st.PR_MAX_T:g}; starts at the solution's evolution T"),
    ], main=[
        ui.graph(ID.graph, 760),
        html.H3(id=ID.table_title, children="Response to the probe"),
        html.Div(id=ID.table, className="table-scroll"),
    ], summary_id=ID.condition)


def _response_table(view):
    rows = []
    for name, r in view.responses.items():
        rows.append([name, r["max_left"], r["max_right"], r["max_net"], r["forward_time"],
                     r.get("mean_psi_left", float("nan")), r.get("mean_psi_right", float("nan"))])
    return ui.table(["condition", "max m_L", "max m_R", "max m_L + m_R", "time forwards", "mean ψ_L",
                     "mean ψ_R"], rows, id=ID.response)


def _note(view):
    s, run = view.state, next(iter(view.runs.values()))
    where = "the light removed" if s.light is None else f"clock light {s.light}"
    own = " (its evolution condition)" if s.interference == ui.OWN else " (chosen)"
    return (f"{s.solution} in {ui.condition_words(run.condition)}{own}, {where}, T = {s.duration:g}; "
            f"probe: {s.probe.kind} on the {s.probe.side} sensor at t = {s.probe.onset:g} "
            f"(d = {s.probe.duration:g}, A = {s.probe.amplitude:g}).")


SHOWN = outputs(figure=(ID.graph, "figure"), table=(ID.table, "children"),
                table_title=(ID.table_title, "children"), condition=(ID.condition, "children"),
                message=(ID.message, "children"), query=URL.output(), lam_disabled=(ID.lam, "disabled"))


@callback(output=SHOWN, inputs=[Input(c, "value") for c in CONTROLS], prevent_initial_call=True)
def update(solution, light, side, kind, onset, probe_duration, amplitude, a, b, duration, interference, lam):
    """Controls -> checked state -> (cached) runs of conditions A and B -> overlaid time series."""
    disabled = interference == ui.OWN
    try:
        view = st.build_probes(solution, light, side, kind, onset, probe_duration, amplitude, a, b, duration,
                               interference, lam)
        s = view.state
        fig = probe_figure(view.runs, view.genome, light=view.light_index)
        title = (f"Response to the probe, {s.probe.onset:g} ≤ t ≤ {s.probe.onset + st.RESPONSE_SPAN:g}"
                 " (m: motor activity; time in model units)")
        return {"figure": fig, "table": _response_table(view), "table_title": title, "condition": _note(view),
                "message": None, "query": s.to_query(), "lam_disabled": disabled}
    except Exception as exc:  # refused: the figure stays, and so does the URL that says what it shows
        return unchanged(SHOWN, message=message(problem_text(exc)), lam_disabled=disabled)


def warm_up() -> None:
    """The first visit's runs (the default probe, conditions A and B), simulated before the app serves
    (app.warm_pages): its first visit took 89 ms on the server, later ones 22-34 ms."""
    layout()


@callback(Output(ID.duration, "value"), Input(ID.solution, "value"), prevent_initial_call=True)
def own_duration(solution):
    """Picking a solution sets T to its own evolution T (the URL's duration holds when the page opens)."""
    try:
        return ui.own_duration(default_library().get(solution), 0.0, st.PR_MAX_T)
    except (LookupError, ValueError):
        return no_update


def _frame(*values):
    """Every recorded variable of the shown light under both conditions (a column ``run``: A or B)."""
    view = st.build_probes(*values)
    frame = runs_frame(view.runs)
    label_shown = int(next(iter(view.runs.values())).labels[view.light_index])
    frame = frame[frame["light"] == label_shown].reset_index(drop=True)
    s = view.state
    return frame, f"selfcause-probes-{s.solution}-{s.probe.side}-{s.probe.kind}-T{s.duration:g}"


download = frame_download("pr", [State(c, "value") for c in CONTROLS], _frame)
