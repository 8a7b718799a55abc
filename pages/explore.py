"""Explore: run a solution on the 12 clock lights or on one light, and watch it.

URL query parameters (all optional; the page writes them back as you change
the controls, so a copied link reproduces the view; a bad value shows a message
and falls back to its default):

============  =====================================================  ==========
parameter     meaning                                                default
============  =====================================================  ==========
solution      a library id: ``ancestor``, ``squared``, an upload's   ancestor
interference  ``none``, ``sigmoid``, ``squared`` or ``sinusoidal``   none
lam           λ, the weight of interference, 0..1                    0
duration      trial duration T, 0 < T ≤ 200 (model time units)       50
lights        ``clock``: the 12 clock lights at radius 3             clock
light         ``x,y``: one light there instead (|x|, |y| ≤ 20)
focus         the light whose time series is shown (1..12, or 1)     12
t             the time of the robot marker and the cursor            10
lesions       comma separated: interference-left, interference-right, (intact)
              environment-left, environment-right (as on Lesions)
clamp_neuron  a neuron 1..10 (the paper's) whose output σ(y + β) is    none
              clamped (an older URL's ``neuron=I``, the index 0..9,
              is read)
clamp         its clamp: ``mean`` (over the intact run) or ``0``      mean
clamp_from    the time the clamp starts                              0
probe         SIDE,KIND,ONSET,DURATION,AMPLITUDE (as on Probes), a    (none)
              stimulus added to one sensor
============  =====================================================  ==========

Example: ``/explore?solution=ancestor&interference=squared&lam=0.5&duration=50&lights=clock&focus=12&t=10``.

Under the arena, each light's orbit type over the last half of the run
(selfcause.analysis.paper.classify_orbit; the rule is spelled out on the page).
"""

from __future__ import annotations

import hashlib
import re

import dash
from dash import Input, Output, Patch, State, callback, clientside_callback, dcc, html, no_update

from selfcause import figures
from selfcause.library import default_library

from . import _explore_state as st
from . import _explore_texts as texts
from . import _explore_time  # noqa: F401 (its callbacks move the time in the page)
from ._analysis_common import LOADING_OVERLAY, empty_figure, orbit_key, orbit_rule_box, solution_options
from ._common import graph_config, message, problem_text, safe_layout
from ._explore_controls import controls, focus_options
from ._explore_extras import Extras
from ._explore_ids import CONTROLS, EXTRA_CONTROLS, ID, TIME, URL
from ._protocol import first_view, frame_download, outputs, unchanged, upload_callback

dash.register_page(__name__, path="/explore", name="Explore", title="selfcause: Explore", order=1)

@safe_layout
def layout(**query):
    return first_view(_layout(**query), {**VIEW, **SHOWN}, view_outputs,
                      (*CONTROLS, ID.time, ID.psi, *EXTRA_CONTROLS, ID.view))


def _layout(**query):
    library = default_library()
    state, problems = st.from_query(query)
    return html.Div(className="explore", children=[
        dcc.Store(id=ID.view), dcc.Store(id=ID.poses), dcc.Store(id=ID.click),
        *URL.components(),
        html.Div(id=ID.url_message, children=message(problems, "warning")),
        html.Div(className="explore-grid", children=[
            controls(state, library),
            html.Section(className="arena-panel", children=[
                html.Div(id=ID.message),
                dcc.Loading(type="circle", delay_show=300, overlay_style=LOADING_OVERLAY,
                            children=dcc.Graph(id=ID.arena, className="arena-graph",
                                               config=graph_config(scrollZoom=False),
                                               figure=empty_figure())),
                html.Div(className="time-row", children=[
                    html.Button("▶ Play", id=ID.play, className="button play", n_clicks=0),
                    html.Div(className="time-slider", children=TIME.components(state.t, hi=state.duration,
                                                                               marks=None)),
                    dcc.Interval(id=ID.interval, interval=200, disabled=True),
                ]),
                html.Div(id=ID.time_message),
                html.Div(id=ID.key, className="key"),
                html.Div(id=ID.summary, className="summary"),
                html.Div(id=ID.orbits),
                html.Details(className="rule", children=[
                    html.Summary("Orbit types: what T1, T2, B mean"), orbit_key(),
                    orbit_rule_box(open_=True)]),
            ]),
            html.Section(className="series-panel", children=[
                html.H3(id=ID.series_title, className="series-title"),
                dcc.Loading(type="circle", delay_show=300, overlay_style=LOADING_OVERLAY,
                            children=dcc.Graph(id=ID.timeseries, className="series-graph",
                                               config=graph_config(), figure=empty_figure())),
            ]),
        ]),
    ])


def _evolved_condition(solution) -> dict:
    """The condition a solution was evolved under; {} if unknown (a bad id: the main callback reports it)."""
    try:
        return default_library().get(solution).condition or {}
    except Exception:
        return {}


# A click on the arena puts one light at the clicked point: assets/arena_click.js turns the click
# into the point (in arena units) and stores it in ID.click; here it becomes the one light's x and
# y, in the page (the change of the three makes one request, update_view's). Plotly's click events
# come only from a trace under the pointer, so an invisible grid trace gave them before; drawing it
# took about as long as the rest of the arena.
clientside_callback(
    f"""
    function(point) {{
        const nu = window.dash_clientside.no_update, limit = {st.ARENA_LIMIT!r};
        if (!point || !Number.isFinite(point.x) || !Number.isFinite(point.y)
                || Math.abs(point.x) > limit || Math.abs(point.y) > limit) {{
            return [nu, nu, nu];
        }}
        const round = (v) => Math.round(v * 100) / 100 + 0;
        return [round(point.x), round(point.y), 'one'];
    }}
    """,
    Output(ID.light_x, "value"),
    Output(ID.light_y, "value"),
    Output(ID.lights, "value"),
    Input(ID.click, "data"),
    prevent_initial_call=True,
)


VIEW = outputs(arena=(ID.arena, "figure"), series=(ID.timeseries, "figure"),
               message=(ID.message, "children"), focus=(ID.focus, "value"),
               time=(ID.time, "value"), view=(ID.view, "data"), query=URL.output(),
               summary=(ID.summary, "children"), interference=(ID.interference, "value"),
               lam=(ID.lam, "value"), psi=(ID.psi, "value"), poses=(ID.poses, "data"))
SHOWN = {"focus_options": (ID.focus, "options"), "time_max": (TIME.slider, "max"),
         "time_marks": (TIME.slider, "marks"), "series_title": (ID.series_title, "children"),
         "solution_info": (ID.solution_info, "children"), "key": (ID.key, "children"),
         "orbits": (ID.orbits, "children")}
"""What view_outputs also gives, which the callback sends by dash.set_props, not as outputs: Dash
marks each output of a callback as loading while its request is out, and renders each one again
when it is back, whether it changed or not (about 5 ms of every change for these seven, which only
show what the view is). Sent only when what they show changed (SHOWN_FROM)."""


def _triggered():
    """The id of the control whose change ran the callback (None on the first call, or in a test)."""
    try:
        return dash.ctx.triggered_id
    except Exception:
        return None


@callback(
    output=VIEW,
    inputs=[*(Input(c, "value") for c in CONTROLS), State(ID.time, "value"), Input(ID.psi, "value"),
            *(Input(c, "value") for c in EXTRA_CONTROLS), State(ID.view, "data")],
    prevent_initial_call=True,  # the layout has the first view (first_view)
)
def update_view(*values):
    """The page's one callback for a change: :func:`view_outputs`, the SHOWN values by set_props."""
    out = view_outputs(*values)
    for name, (component, prop) in SHOWN.items():
        value = out.pop(name, no_update)
        if value is not no_update:
            dash.set_props(component, {prop: value})
    return out


def view_outputs(solution, interference, lam, duration, mode, x, y, focus, t, psi="", *extra_values):
    """Controls -> checked view -> (cached) run -> figures, in one request per change: the VIEW
    outputs and the SHOWN values, by name.

    extra_values: the lesion and probe controls (EXTRA_CONTROLS), then the last view's data. Picking
    a solution also sets the interference, λ (and ψ) it was evolved with, when known. A change of
    the focused light alone redraws only the line widths in the arena (a Patch).
    """
    n = len(EXTRA_CONTROLS)
    extra_values, previous = extra_values[:n], (extra_values[n:] or [None])[0]
    trigger = _triggered()
    chosen = {}
    if trigger == ID.solution:
        evolved = _evolved_condition(solution)
        if evolved:
            chosen = {"interference": evolved["interference"], "lam": evolved["lam"]}
            if evolved.get("psi"):
                chosen["psi"] = evolved["psi"]
        interference, lam = chosen.get("interference", interference), chosen.get("lam", lam)
        psi = chosen.get("psi", psi)
    try:
        extras = Extras.from_controls(*extra_values)
        view = st.build_view(solution, interference, lam, duration, mode, x, y, focus, t, psi=psi,
                             extras=extras)
        s, run = view.state, view.run
        data = _view_data(view)
        # lines thinned for drawing to a fraction of a pixel (selfcause's thinning); the downloads
        # have every sample
        series = figures.timeseries_figure(run, view.focus_index, genome=view.genome, t=s.t, as_dict=True)
        if trigger == ID.focus and previous and _same_run(previous, data):
            arena = _refocus(view)
        else:
            arena = _without_template(figures.arena_figure(
                run, star_time=view.solution.evolution_duration, t=s.t, focus=view.focus_index,
                robot_shapes_=True, dragmode="zoom", as_dict=True))
    except Exception as exc:  # refused: the figures stay, and so does the URL that says what they show
        return unchanged([*VIEW, *SHOWN], message=message(problem_text(exc)), view=None, **chosen)
    out = {"arena": arena, "series": series, "message": None, "view": data, "query": s.to_query(),
           "summary": texts.summary(view),
           # a control is set only when its value changes (a focus or time clamped to the run):
           # setting the time slider runs the time cursor's callback, which would move what these
           # figures already show
           "focus": no_update if _same_number(focus, s.focus) else s.focus,
           "time": no_update if _same_number(t, s.t) else s.t,
           **unchanged(("interference", "lam", "psi"), **chosen)}
    # the rest only when what they show changed: each one the browser need not redraw is time saved
    for name, make in (("focus_options", lambda: focus_options(s.mode)),
                       ("time_max", lambda: s.duration), ("time_marks", lambda: texts.time_marks(view)),
                       ("series_title", lambda: texts.series_title(view)),
                       ("solution_info", lambda: texts.solution_info(view.solution)),
                       ("key", lambda: texts.key(view)), ("orbits", lambda: texts.orbits(view)),
                       ("poses", lambda: figures.pose_table(run))):
        out[name] = no_update if _shows_the_same(name, previous, data) else make()
    return out


SHOWN_FROM = {
    "focus_options": ("mode",), "time_max": ("duration",), "time_marks": ("duration", "solution"),
    "series_title": ("mode", "x", "y", "focus"), "solution_info": ("solution",),
    "key": ("duration", "solution"),
}
"""What each of update_view's slower outputs is made from, of the view data; orbits and poses are
made from the run (everything but the focused light)."""


def warm_up() -> None:
    """The first visit's run and figures (the default view), computed before the app serves
    (app.warm_pages)."""
    layout()


def _shows_the_same(name: str, previous, data: dict) -> bool:
    """Whether output ``name`` for view ``data`` is what the last view (``previous``) sent."""
    if not isinstance(previous, dict):
        return False
    keys = SHOWN_FROM.get(name) or [k for k in data if k != "focus"]
    return all(k in previous and previous[k] == data[k] for k in keys)


def _same_number(value, number: float) -> bool:
    """Whether a control's value (a number, a numeric string, None) is ``number``."""
    try:
        return float(value) == number
    except (TypeError, ValueError):
        return False


def _same_run(previous: dict, data: dict) -> bool:
    """Whether two views differ at most in their focused light (the arena's run is the same)."""
    def others(d):
        return {k: v for k, v in d.items() if k != "focus"}

    return others(previous) == others(data)


def _without_template(figure: dict) -> dict:
    """``figure`` (a new dict) without its empty ``layout.template``, which plotly.js draws alike.

    The library's figures carry one ({}: no template, so that plotly.py prints and saves them). But
    dcc.Graph hands plotly.js a deep copy of the layout at every draw, and plotly.js compares a
    template by identity and recomputes every trace when it changes: each copy's new {} would turn
    the focus Patch's restyle into a redraw of the arena's lines.
    """
    figure["layout"].pop("template", None)
    return figure


def _refocus(view):
    """A Patch of the arena drawn for the same run: the focused light's line thick, the others thin,
    and the robot where the time slider says (a Patch redraws the figure the page holds)."""
    arena = Patch()
    for i in range(len(view.run.labels)):  # light i's trajectory is trace i
        style = figures.trajectory_style(i, view.focus_index)
        arena["data"][i]["line"]["width"] = style["width"]
        arena["data"][i]["opacity"] = style["opacity"]
    for i, robot in enumerate(figures.robot_shapes(view.run, view.state.t)):  # shapes 0..n-1
        arena["layout"]["shapes"][i] = robot
    return arena


def _view_data(view):
    """The small JSON that says which run is shown (the focus Patch compares it with the last one)."""
    s = view.state
    return {"solution": s.solution, "interference": s.interference, "lam": s.lam, "duration": s.duration,
            "mode": s.mode, "x": s.light[0], "y": s.light[1], "focus": s.focus, "psi": s.psi,
            "extras": s.extras.query()}


def _frame(solution, interference, lam, duration, mode, x, y, focus, psi="", *extra_values):
    """The data behind the plots, every sample of every light, as CSV or Parquet."""
    view = st.build_view(solution, interference, lam, duration, mode, x, y, focus, psi=psi,
                         extras=Extras.from_controls(*extra_values))
    return view.run.to_frame(), file_name(view.state)


def file_name(s: st.ExploreState) -> str:
    """``explore-ancestor-squared-lam0.5-T50-clock`` (the 12 clock lights) or ``...-light1.5_-2`` (one
    light at (1.5, -2)), then the lesions and the probe; only letters, digits, '.', '_' and '-'."""
    interference = s.interference
    if interference == "custom":
        interference = "custom-" + hashlib.sha256(s.psi.encode()).hexdigest()[:8]
    where = "clock" if s.mode == "clock" else f"light{s.light[0]:g}_{s.light[1]:g}"
    name = f"explore-{s.solution}-{interference}-lam{s.lam:g}-T{s.duration:g}-{where}{s.extras.file_part()}"
    return re.sub(r"[^A-Za-z0-9._-]+", "_", name)


download = frame_download("ex", [*(State(c, "value") for c in CONTROLS), State(ID.psi, "value"),
                                 *(State(c, "value") for c in EXTRA_CONTROLS)], _frame)


def _stored(library, new_id, _filename):
    """A genome or population file, validated, stored in the library, and selected."""
    return solution_options(library), new_id


upload = upload_callback(ID.upload, [Output(ID.solution, "options"), Output(ID.solution, "value")],
                         ID.upload_message, _stored)
