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
============  =====================================================  ==========

Example: ``/explore?solution=ancestor&interference=squared&lam=0.5&duration=50&lights=clock&focus=12&t=10``.

Under the arena, each light's orbit type over the last half of the run
(selfcause.analysis.classify_orbit; the rule is spelled out on the page).
"""

from __future__ import annotations

import dash
from dash import Input, Output, Patch, State, callback, clientside_callback, dcc, html, no_update

from selfcause import figures
from selfcause.analysis import orbit_types
from selfcause.library import default_library
from selfcause.params import INTERFERENCE_KINDS

from . import _explore_state as st
from ._analysis_common import label, orbit_chips, orbit_key, orbit_rule_box
from ._common import graph_config, message, problem_text, safe_layout
from ._protocol import Ids, UrlSync, frame_download, outputs, unchanged, upload_callback

dash.register_page(__name__, path="/explore", name="Explore", title="selfcause: Explore", order=1)

# Every element id of the page, for its layout and its callbacks (ID.x is "ex-x").
ID = Ids("ex", "solution", "interference", "lam", "duration", "lights", "light_x", "light_y", "focus",
         "view", "url_message", "solution_info", "upload", "upload_message", "psi", "download_csv",
         "download_parquet", "download", "message", "arena", "play", "time", "interval", "key", "summary",
         "orbits", "series_title", "timeseries")

LOADING_OVERLAY = {"visibility": "visible", "opacity": 0.6}
"""While a recompute runs (longer than 300 ms), the old figure stays visible, dimmed, under a spinner."""
URL = UrlSync("ex")
CONTROLS = (ID.solution, ID.interference, ID.lam, ID.duration, ID.lights, ID.light_x,
            ID.light_y, ID.focus)


def _solution_options(library, current: str | None = None):
    """Every listed solution; plus ``current`` when it is a census run (those are opened, not listed)."""
    options = [{"label": s.name if s.source == "shipped" else f"{s.name} ({s.source})", "value": s.id}
               for s in library.solutions()]
    if current and current not in {o["value"] for o in options}:
        try:
            options.append({"label": library.get(current).name, "value": current})
        except LookupError:
            pass
    return options


def _focus_options(mode):
    labels = range(1, 13) if mode == "clock" else range(1, 2)
    return [{"label": f"light {h}", "value": h} for h in labels]


@safe_layout
def layout(**query):
    library = default_library()
    state, problems = st.from_query(query)
    return html.Div(className="explore", children=[
        dcc.Store(id=ID.view),
        *URL.components(),
        html.Div(id=ID.url_message, children=message(problems, "warning")),
        html.Div(className="explore-grid", children=[
            html.Aside(className="controls", children=[
                label("Solution", dcc.Dropdown(
                    id=ID.solution, options=_solution_options(library, state.solution),
                    value=state.solution,
                    clearable=False, searchable=True), html.Div(id=ID.solution_info, className="hint")),
                # max_size -1: the server checks size and name, and says what is wrong
                dcc.Upload(id=ID.upload, className="upload upload-small", max_size=-1,
                           children=html.Div(["or load a genome / population file (", html.U("choose"),
                                              ")"])),
                html.Div(id=ID.upload_message),
                label("Interference ψ(m)", dcc.Dropdown(
                    id=ID.interference, clearable=False, searchable=False, value=state.interference,
                    options=[{"label": figures.INTERFERENCE_NAMES[k], "value": k}
                             for k in (*INTERFERENCE_KINDS, "custom")])),
                label("Your ψ(m) (for custom)", dcc.Input(
                    id=ID.psi, type="text", value=state.psi, debounce=True, className="text-input",
                    placeholder="e.g. 0.5*(1 + tanh(20*(abs(m) - 0.3)))")),
                label("λ (weight of interference)", dcc.Slider(
                    id=ID.lam, min=0, max=1, step=0.01, value=state.lam,
                    marks={0: "0", 0.5: "0.5", 1: "1"}, updatemode="mouseup")),
                label("Duration T (time units)", dcc.Input(
                    id=ID.duration, type="number", value=state.duration, step="any", debounce=True,
                    className="number-input"),
                    hint=f"0 < T ≤ {st.APP_MAX_DURATION:g}; evolution used T = 10 or 20"),
                label("Lights", dcc.RadioItems(
                    id=ID.lights, value=state.mode, className="radio",
                    options=[{"label": " the 12 clock lights", "value": "clock"},
                             {"label": " one light at (x, y)", "value": "one"}])),
                html.Div(className="xy", children=[
                    html.Label("x", htmlFor=ID.light_x),
                    dcc.Input(id=ID.light_x, type="number", value=state.light[0], step="any",
                              debounce=True, className="number-input"),
                    html.Label("y", htmlFor=ID.light_y),
                    dcc.Input(id=ID.light_y, type="number", value=state.light[1], step="any",
                              debounce=True, className="number-input"),
                ]),
                html.Div("Tip: click the arena to put one light there.", className="hint"),
                label("Time series of", dcc.Dropdown(
                    id=ID.focus, options=_focus_options(state.mode), value=state.focus, clearable=False,
                    searchable=False)),
                html.Div(className="downloads", children=[
                    html.Span("Data:", className="control-label"),
                    html.Button("CSV", id=ID.download_csv, className="button"),
                    html.Button("Parquet", id=ID.download_parquet, className="button"),
                    dcc.Download(id=ID.download),
                ]),
            ]),
            html.Section(className="arena-panel", children=[
                html.Div(id=ID.message),
                dcc.Loading(type="circle", delay_show=300, overlay_style=LOADING_OVERLAY,
                            children=dcc.Graph(id=ID.arena, className="arena-graph",
                                               config=graph_config(scrollZoom=False),
                                               figure={"layout": {"xaxis": {"visible": False},
                                                                  "yaxis": {"visible": False}}})),
                html.Div(className="time-row", children=[
                    html.Button("▶ Play", id=ID.play, className="button play", n_clicks=0),
                    html.Div(className="time-slider", children=dcc.Slider(
                        id=ID.time, min=0, max=state.duration, step=0.05, value=state.t,
                        marks=None, updatemode="drag")),
                    dcc.Interval(id=ID.interval, interval=200, disabled=True),
                ]),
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
                                               config=graph_config(),
                                               figure={"layout": {"xaxis": {"visible": False},
                                                                  "yaxis": {"visible": False}}})),
            ]),
        ]),
    ])


@callback(
    Output(ID.interference, "value"),
    Output(ID.lam, "value"),
    Input(ID.solution, "value"),
    prevent_initial_call=True,
)
def use_solution_condition(solution):
    """Picking a solution sets the interference and λ it was evolved with (when known)."""
    condition = _evolved_condition(solution)
    if not condition:
        return no_update, no_update
    return condition["interference"], condition["lam"]


@callback(
    Output(ID.psi, "value"),
    Input(ID.solution, "value"),
    prevent_initial_call=True,
)
def use_solution_psi(solution):
    """A solution evolved with a custom ψ brings its expression along."""
    return _evolved_condition(solution).get("psi") or no_update


def _evolved_condition(solution) -> dict:
    """The condition a solution was evolved under; {} if unknown (a bad id: the main callback reports it)."""
    try:
        return default_library().get(solution).condition or {}
    except Exception:
        return {}


@callback(
    Output(ID.light_x, "value"),
    Output(ID.light_y, "value"),
    Output(ID.lights, "value"),
    Input(ID.arena, "clickData"),
    prevent_initial_call=True,
)
def place_light(click):
    """A click on the arena puts one light at the clicked point."""
    try:
        point = click["points"][0]
        x, y = st.check_light(point["x"], point["y"])
    except Exception:
        return no_update, no_update, no_update
    return round(x, 2), round(y, 2), "one"


VIEW = outputs(arena=(ID.arena, "figure"), series=(ID.timeseries, "figure"),
               message=(ID.message, "children"), focus_options=(ID.focus, "options"),
               focus=(ID.focus, "value"), time_max=(ID.time, "max"), time_marks=(ID.time, "marks"),
               time=(ID.time, "value"), view=(ID.view, "data"), query=URL.output(),
               series_title=(ID.series_title, "children"), summary=(ID.summary, "children"),
               solution_info=(ID.solution_info, "children"), key=(ID.key, "children"),
               orbits=(ID.orbits, "children"))


@callback(
    output=VIEW,
    inputs=[*(Input(c, "value") for c in CONTROLS), State(ID.time, "value"), Input(ID.psi, "value")],
)
def update_view(solution, interference, lam, duration, mode, x, y, focus, t, psi=""):
    """Controls -> checked view -> (cached) run -> figures."""
    query = st.raw_query(solution, interference, lam, duration, mode, x, y, focus, t, psi)
    try:
        view = st.build_view(solution, interference, lam, duration, mode, x, y, focus, t, psi=psi)
        s, run = view.state, view.run
        arena = figures.arena_figure(run, star_time=view.solution.evolution_duration, t=s.t,
                                     focus=view.focus_index, clickable=True)
        series = figures.timeseries_figure(run, view.focus_index, genome=view.genome, t=s.t)
    except Exception as exc:
        return unchanged(VIEW, message=message(problem_text(exc)), view=None, query=query)
    return {"arena": arena, "series": series, "message": None, "focus_options": _focus_options(s.mode),
            "focus": s.focus, "time_max": s.duration, "time_marks": _time_marks(view), "time": s.t,
            "view": _view_data(view, len(arena.data)), "query": s.to_query(),
            "series_title": _series_title(view), "summary": _summary(view),
            "solution_info": _solution_info(view.solution), "key": _key(view),
            "orbits": _orbits(view)}


def _orbits(view):
    """Each light's orbit type over the last half of the run (selfcause.analysis.classify_orbit)."""
    run = view.run
    return orbit_chips(run.labels, orbit_types(run), f"Orbit type (t ≥ {view.state.duration / 2:g}):")


def _key(view):
    star = view.solution.evolution_duration
    where = (f"★ at t = {star:g}, the end of the evolution trial" if star <= view.state.duration
             else f"(no ★: T is shorter than the evolution trial, {star:g})")
    return ["▲ facing every ", f"{view.state.duration / 40:g}", " time units · ", where,
            " · ● light, in its trajectory's colour · large ▲ the robot at the slider's time"]


def _solution_info(solution):
    fitness = "" if solution.fitness is None else f"; F = {solution.fitness:.3f}"
    return f"{solution.source}; evolved under {solution.condition_text()}{fitness}"


def _view_data(view, n_traces):
    """The small JSON the cursor callback needs to find the run again (it is cached on the server)."""
    s = view.state
    return {"solution": s.solution, "interference": s.interference, "lam": s.lam, "duration": s.duration,
            "mode": s.mode, "x": s.light[0], "y": s.light[1], "focus": s.focus,
            "n_traces": n_traces, "psi": s.psi}


def _time_marks(view):
    end, star = view.state.duration, view.solution.evolution_duration
    marks = {0: "0", end: f"{end:g}"}
    if 0 < star < end:
        marks[star] = f"★ {star:g}"
    return marks


def _series_title(view):
    h = int(view.run.labels[view.focus_index])
    lx, ly = (round(float(v), 2) + 0.0 for v in view.run.lights[view.focus_index])
    return [html.Span("●", style={"color": figures.light_colour(h)}, className="swatch"),
            f" Light {h} at ({lx:g}, {ly:g}): sensors, motors and neurons"]


def _summary(view):
    run, i = view.run, view.focus_index
    h = int(run.labels[i])
    return (f"Fitness F (lower is better): mean {run.mean_fitness:.3f} over {len(run.labels)} "
            f"light{'s' if len(run.labels) > 1 else ''}; light {h}: F = {run.fitness[i]:.3f}, "
            f"distance at T = {run.final_distance[i]:.2f}.")


@callback(
    Output(ID.arena, "figure", allow_duplicate=True),
    Output(ID.timeseries, "figure", allow_duplicate=True),
    Output(URL.store, "data", allow_duplicate=True),
    Input(ID.time, "value"),
    State(ID.view, "data"),
    prevent_initial_call=True,
)
def move_cursor(t, view_data):
    """The time slider moves the robot along its path and the cursor along the time series."""
    if not view_data or t is None:
        return no_update, no_update, no_update
    try:
        d = view_data
        view = st.build_view(d["solution"], d["interference"], d["lam"], d["duration"], d["mode"], d["x"],
                             d["y"], d["focus"], t, psi=d.get("psi", ""))
        pose = figures.robot_pose(view.run, view.state.t)
    except Exception as exc:
        problem_text(exc)  # logged; the view stays as it was
        return no_update, no_update, no_update
    arena, series = Patch(), Patch()
    robot = arena["data"][d["n_traces"] - 1]
    robot["x"], robot["y"] = pose["x"], pose["y"]
    robot["marker"]["angle"] = pose["angle"]
    series["layout"]["shapes"][0]["x0"] = pose["t"]
    series["layout"]["shapes"][0]["x1"] = pose["t"]
    return arena, series, view.state.to_query()


clientside_callback(
    """
    function(n, disabled) {
        if (!n) { return [true, '▶ Play']; }
        const playing = disabled;  // it was stopped: start it
        return [!playing, playing ? '❚❚ Pause' : '▶ Play'];
    }
    """,
    Output(ID.interval, "disabled"),
    Output(ID.play, "children"),
    Input(ID.play, "n_clicks"),
    State(ID.interval, "disabled"),
)

clientside_callback(
    """
    function(n, value, max) {
        const step = max / 100;
        let next = (value || 0) + step;
        if (next > max + 1e-9) { next = 0; }
        return Math.round(next * 100) / 100;
    }
    """,
    Output(ID.time, "value", allow_duplicate=True),
    Input(ID.interval, "n_intervals"),
    State(ID.time, "value"),
    State(ID.time, "max"),
    prevent_initial_call=True,
)


def _frame(solution, interference, lam, duration, mode, x, y, focus, psi=""):
    """The data behind the plots, every sample of every light, as CSV or Parquet."""
    view = st.build_view(solution, interference, lam, duration, mode, x, y, focus, psi=psi)
    s = view.state
    return view.run.to_frame(), f"selfcause-{s.solution}-{s.interference}-lam{s.lam:g}-T{s.duration:g}"


download = frame_download("ex", [*(State(c, "value") for c in CONTROLS), State(ID.psi, "value")], _frame)


def _stored(library, new_id, _filename):
    """A genome or population file, validated, stored in the library, and selected."""
    return _solution_options(library), new_id


upload = upload_callback(ID.upload, [Output(ID.solution, "options"), Output(ID.solution, "value")],
                         ID.upload_message, _stored)
