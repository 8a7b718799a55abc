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
(selfcause.analysis.classify_orbit; the rule is spelled out on the page).
"""

from __future__ import annotations

import contextlib
import hashlib
import re

import dash
from dash import Input, Output, Patch, State, callback, clientside_callback, dcc, html, no_update

from selfcause import figures
from selfcause.analysis import orbit_types
from selfcause.library import default_library
from selfcause.memo import derived
from selfcause.params import INTERFERENCE_KINDS
from selfcause.sim import LESIONS, PROBE_KINDS

from . import _explore_state as st
from ._analysis_common import (
    LESION_NAMES,
    label,
    neuron_clamp_control,
    orbit_chips,
    orbit_key,
    orbit_rule_box,
)
from ._common import graph_config, message, problem_text, safe_layout
from ._protocol import Ids, UrlSync, frame_download, outputs, unchanged, upload_callback
from ._slider import SliderBox

dash.register_page(__name__, path="/explore", name="Explore", title="selfcause: Explore", order=1)

# Every element id of the page, for its layout and its callbacks (ID.x is "ex-x").
ID = Ids("ex", "solution", "interference", "lam", "duration", "lights", "light_x", "light_y", "focus",
         "view", "url_message", "solution_info", "upload", "upload_message", "psi", "download_csv",
         "download_parquet", "download", "message", "arena", "play", "time", "interval", "key", "summary",
         "orbits", "series_title", "timeseries", "extras", "lesions", "neuron", "clamp", "clamp_from",
         "probe_kind", "probe_side", "probe_onset", "probe_duration", "probe_amplitude", "poses",
         "click", "replay_mode", "replay_sides", "replay_value", "time_message")

LOADING_OVERLAY = {"visibility": "visible", "opacity": 0.6}
"""While a recompute runs (longer than 300 ms), the old figure stays visible, dimmed, under a spinner."""
URL = UrlSync("ex")
LAM = SliderBox(ID.lam, lo=0, hi=1, step=0.01, marks={0: "0", 0.5: "0.5", 1: "1"})
"""λ: the number box is ID.lam (what the callbacks read), its slider ID.lam + '-slider'."""
TIME = SliderBox(ID.time, lo=0, hi=st.APP_MAX_DURATION, step=0.05, updatemode="drag")
"""The time of the robot and the cursor: the box is ID.time, its slider (max: the run's T) TIME.slider."""
CONTROLS = (ID.solution, ID.interference, ID.lam, ID.duration, ID.lights, ID.light_x,
            ID.light_y, ID.focus)
EXTRA_CONTROLS = (ID.lesions, ID.neuron, ID.clamp, ID.clamp_from, ID.probe_kind, ID.probe_side,
                  ID.probe_onset, ID.probe_duration, ID.probe_amplitude, ID.replay_mode, ID.replay_sides,
                  ID.replay_value)
"""The lesion, probe and replay controls, in the order of st.Extras.from_controls."""
REPLAY_OPTIONS = [{"label": "none: ψ from the motors", "value": st.NO_REPLAY},
                  {"label": "own recording (a check)", "value": "own"},
                  {"label": "the opposite light's (yoked +6)", "value": "yoked"},
                  {"label": "its own, δ late (delayed)", "value": "delayed"},
                  {"label": "its mean over the trial", "value": "mean"},
                  {"label": "a constant V", "value": "constant"}]
PROBE_OPTIONS = [{"label": "none", "value": st.NO_PROBE}] + [{"label": k, "value": k} for k in PROBE_KINDS]


def _solution_options(library, current: str | None = None):
    """Every listed solution; plus ``current`` when it is a census run (those are opened, not listed)."""
    options = [{"label": s.name if s.source == "shipped" else f"{s.name} ({s.source})", "value": s.id}
               for s in library.solutions()]
    if current and current not in {o["value"] for o in options}:
        with contextlib.suppress(LookupError):
            options.append({"label": library.get(current).name, "value": current})
    return options


def _focus_options(mode):
    labels = range(1, 13) if mode == "clock" else range(1, 2)
    return [{"label": f"light {h}", "value": h} for h in labels]


@safe_layout
def layout(**query):
    library = default_library()
    state, problems = st.from_query(query)
    return html.Div(className="explore", children=[
        dcc.Store(id=ID.view), dcc.Store(id=ID.poses), dcc.Store(id=ID.click),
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
                label("λ (weight of interference)", LAM.components(state.lam), hint="0 ≤ λ ≤ 1"),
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
                _extras_box(state.extras),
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
                                               config=graph_config(),
                                               figure={"layout": {"xaxis": {"visible": False},
                                                                  "yaxis": {"visible": False}}})),
            ]),
        ]),
    ])


def _number_box(component_id, value, text):
    return html.Div(className="probe-number", children=[
        html.Label(text, htmlFor=component_id, className="hint"),
        dcc.Input(id=component_id, type="number", value=value, step="any", debounce=True,
                  className="number-input")])


def _extras_box(extras: st.Extras):
    """Lesions, a clamped neuron and a probe stimulus: folded away until used (open when the URL has some)."""
    probe = extras.probe or st.DEFAULT_PROBE
    return html.Details(id=ID.extras, className="explore-extras", open=extras.any, children=[
        html.Summary("Lesions, probes and replays"),
        label("Lesions", dcc.Checklist(
            id=ID.lesions, className="checklist", value=[x for x in LESIONS if x in extras.lesions],
            options=[{"label": f" {LESION_NAMES[x]}", "value": x} for x in LESIONS]),
            hint="no X interference: ψ = 0 on that sensor; blind: s = 0 there"),
        neuron_clamp_control(ID, extras.neuron, extras.clamp, extras.clamp_from,
                             hint="its mean over the intact run of each light"),
        html.Fieldset(className="probe-box", children=[
            html.Legend("Probe stimulus p(t)"),
            dcc.Dropdown(id=ID.probe_kind, options=PROBE_OPTIONS, clearable=False, searchable=False,
                         value=extras.probe.kind if extras.probe else st.NO_PROBE),
            dcc.RadioItems(id=ID.probe_side, value=probe.side, className="radio inline", options=[
                {"label": " left sensor", "value": "left"},
                {"label": " right sensor", "value": "right"}]),
            html.Div(className="probe-numbers", children=[
                _number_box(ID.probe_onset, probe.onset, "onset"),
                _number_box(ID.probe_duration, probe.duration, "duration d"),
                _number_box(ID.probe_amplitude, probe.amplitude, "amplitude A"),
            ]),
            html.Div("added to that sensor's environmental stimulation s; spike A·e^(−u/d); plateau: "
                     "a ramp over d to A; spike-and-plateau jumps to A and relaxes to A/2; square: A "
                     "for d (u = t − onset)", className="hint"),
        ]),
        html.Fieldset(className="probe-box", children=[
            html.Legend("Replay ψ(t)"),
            dcc.Dropdown(id=ID.replay_mode, options=REPLAY_OPTIONS, clearable=False, searchable=False,
                         value=extras.replay),
            dcc.Checklist(id=ID.replay_sides, value=list(extras.replay_sides), className="checklist inline",
                          options=[{"label": " left", "value": "left"},
                                   {"label": " right", "value": "right"}]),
            html.Div(className="probe-numbers", children=[
                _number_box(ID.replay_value, extras.replay_value, "δ or V")]),
            html.Div("ψ taken from a recording of the run without replays instead of from the motor; "
                     "mean: each light's own mean ψ, held constant (does it need only the mean?)",
                     className="hint"),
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
        extras = st.Extras.from_controls(*extra_values)
        view = st.build_view(solution, interference, lam, duration, mode, x, y, focus, t, psi=psi,
                             extras=extras)
        s, run = view.state, view.run
        data = _view_data(view)
        # lines thinned for drawing to a fraction of a pixel (selfcause.thinning); the downloads
        # have every sample
        series = figures.timeseries_figure(run, view.focus_index, genome=view.genome, t=s.t, as_dict=True)
        if trigger == ID.focus and previous and _same_run(previous, data):
            arena = _refocus(view)
        else:
            arena = figures.arena_figure(run, star_time=view.solution.evolution_duration, t=s.t,
                                         focus=view.focus_index, robot_shapes_=True, dragmode="zoom",
                                         as_dict=True)
    except Exception as exc:  # refused: the figures stay, and so does the URL that says what they show
        return unchanged([*VIEW, *SHOWN], message=message(problem_text(exc)), view=None, **chosen)
    out = {"arena": arena, "series": series, "message": None, "view": data, "query": s.to_query(),
           "summary": _summary(view),
           # a control is set only when its value changes (a focus or time clamped to the run):
           # setting the time slider runs the time cursor's callback, which would move what these
           # figures already show
           "focus": no_update if _same_number(focus, s.focus) else s.focus,
           "time": no_update if _same_number(t, s.t) else s.t,
           **unchanged(("interference", "lam", "psi"), **chosen)}
    # the rest only when what they show changed: each one the browser need not redraw is time saved
    for name, make in (("focus_options", lambda: _focus_options(s.mode)),
                       ("time_max", lambda: s.duration), ("time_marks", lambda: _time_marks(view)),
                       ("series_title", lambda: _series_title(view)),
                       ("solution_info", lambda: _solution_info(view.solution)), ("key", lambda: _key(view)),
                       ("orbits", lambda: _orbits(view)), ("poses", lambda: figures.pose_table(run))):
        out[name] = no_update if _shows_the_same(name, previous, data) else make()
    return out


SHOWN_FROM = {
    "focus_options": ("mode",), "time_max": ("duration",), "time_marks": ("duration", "solution"),
    "series_title": ("mode", "x", "y", "focus"), "solution_info": ("solution",),
    "key": ("duration", "solution"),
}
"""What each of update_view's slower outputs is made from, of the view data; orbits and poses are
made from the run (everything but the focused light)."""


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


def _orbits(view):
    """Each light's orbit type over the last half of the run (selfcause.analysis.classify_orbit)."""
    run = view.run
    title = f"Orbit type (t ≥ {view.state.duration / 2:g}):"
    # remembered with the (cached) run: drawing it again (λ set back) recomputes none of it
    return derived(run, ("orbit chips", title), lambda: orbit_chips(run.labels, orbit_types(run), title))


def _key(view):
    star = view.solution.evolution_duration
    where = (f"★ at t = {star:g}, the end of the evolution trial" if star <= view.state.duration
             else f"(no ★: T is shorter than the evolution trial, {star:g})")
    return ["▲ facing every ", f"{view.state.duration / 40:g}", " time units · ", where,
            " · ● light, in its trajectory's colour · large ▲ the robot at the slider's time"]


def _lights_words(n: int, mode: str) -> str:
    if mode == "clock":
        return f"{n} clock lights"
    return "1 light" if n == 1 else f"{n} lights"


def _solution_info(solution):
    """Where the solution comes from and its evolution condition; its recorded F with what it was
    measured on (the project's files record F on the 12 clock lights at the evolution T)."""
    text = f"{solution.source}; evolved under {solution.condition_text()}"
    if solution.fitness is None:
        return text
    on = f"12 clock lights, T = {solution.evolution_duration:g}" if solution.condition else "12 clock lights"
    return f"{text}; evolved: F = {solution.fitness:.3f} ({on})"


def _view_data(view):
    """The small JSON that says which run is shown (the focus Patch compares it with the last one)."""
    s = view.state
    return {"solution": s.solution, "interference": s.interference, "lam": s.lam, "duration": s.duration,
            "mode": s.mode, "x": s.light[0], "y": s.light[1], "focus": s.focus, "psi": s.psi,
            "extras": s.extras.query()}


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
    run, i, s = view.run, view.focus_index, view.state
    h = int(run.labels[i])
    extras = "" if not s.extras.any else f" With {s.extras.words()}."
    return (f"This run: mean F = {run.mean_fitness:.3f} over {_lights_words(len(run.labels), s.mode)}, "
            f"T = {s.duration:g} (F: lower is better); light {h}: F = {run.fitness[i]:.3f}, "
            f"distance at T = {run.final_distance[i]:.2f}.{extras}")


# The time slider moves the robot along its path and the cursor along the time series in the page,
# from the poses the last view sent: no request, no figure resent, no trace redrawn. Plotly has no
# call that moves a shape without recomputing every trace (a relayout or a new figure for dcc.Graph,
# even a Patch of one shape, took 60-100 ms per graph), so moveShape (assets/shapes.js) sets the
# drawn shape's SVG path and the shape in the figure the graph holds; a later redraw then draws it
# where it is. Without that script's hooks, Plotly.relayout does it, slowly. The URL's t follows.
clientside_callback(
    """
    function(typed, poses, search, end) {
        const nu = window.dash_clientside.no_update;
        const t = (typed === null || typed === undefined || typed === '') ? NaN : Number(typed);
        if (!poses || !(poses.n > 0)) { return [nu, nu]; }
        if (!Number.isFinite(t) || t < 0 || t > end + 1e-9) {  // refused: the robot, cursor and URL stay
            const text = Number.isFinite(t) ? `t: must be between 0 and ${end}, got ${t}`
                                            : `t: enter a number between 0 and ${end}`;
            return [nu, {namespace: 'dash_html_components', type: 'Div',
                         props: {className: 'message message-error', role: 'alert', children: text}}];
        }
        const k = Math.max(0, Math.min(poses.n - 1, Math.round(t / poses.dt)));
        if (!poses.columns) {
            const decode = (b64, unit) => {  // little-endian int16 in units of `unit`
                const bytes = Uint8Array.from(atob(b64), (c) => c.charCodeAt(0));
                return Float64Array.from(new Int16Array(bytes.buffer), (v) => v * unit);
            };
            poses.columns = {x: decode(poses.x, poses.xy_step), y: decode(poses.y, poses.xy_step),
                             alpha: decode(poses.alpha, poses.alpha_step)};
        }
        const c = poses.columns, shapes = window.selfcauseShapes;
        if (shapes && c.x.length === poses.lights * poses.n) {
            const robots = {};
            for (let i = 0; i < poses.lights; i++) {
                const j = i * poses.n + k, x = c.x[j], y = c.y[j], co = Math.cos(c.alpha[j]),
                      si = Math.sin(c.alpha[j]);
                robots[i] = {path: 'M' + poses.triangle.map(
                    ([u, v]) => (x + co * u - si * v).toFixed(4) + ',' + (y + si * u + co * v).toFixed(4))
                    .join('L') + 'Z'};
            }
            shapes.move('ex-arena', robots);
            const at = k * poses.dt;
            shapes.move('ex-timeseries', {0: {x0: at, x1: at}});
        }
        if (typeof search !== 'string') { return [nu, null]; }
        const text = String(Math.round(t * 1e6) / 1e6);
        return [/[?&]t=/.test(search) ? search.replace(/([?&])t=[^&]*/, '$1t=' + text)
                                      : search + (search ? '&' : '?') + 't=' + text, null];
    }
    """,
    Output(URL.store, "data", allow_duplicate=True),
    Output(ID.time_message, "children"),
    Input(ID.time, "value"),
    State(ID.poses, "data"),
    State(URL.store, "data"),
    State(TIME.slider, "max"),
    prevent_initial_call=True,
)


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
    State(TIME.slider, "value"),
    State(TIME.slider, "max"),
    prevent_initial_call=True,
)


def _frame(solution, interference, lam, duration, mode, x, y, focus, psi="", *extra_values):
    """The data behind the plots, every sample of every light, as CSV or Parquet."""
    view = st.build_view(solution, interference, lam, duration, mode, x, y, focus, psi=psi,
                         extras=st.Extras.from_controls(*extra_values))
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
    return _solution_options(library), new_id


upload = upload_callback(ID.upload, [Output(ID.solution, "options"), Output(ID.solution, "value")],
                         ID.upload_message, _stored)
