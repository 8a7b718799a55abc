"""Evolve: submit GA runs to the background queue and watch them, live.

The queue is the one `selfcause jobs` and `selfcause worker` use
($SELFCAUSE_HOME/jobs, default var/jobs); `python app.py` starts one worker
for it. Everything shown is read from that store every second, so closing
the tab loses nothing: open the page again and the run and its curve are
there, with the current best genome's trajectories on the 12 clock lights.
A run starts at random or from any library population (shipped, uploaded or
evolved), and a finished run can be continued for more generations (exactly
the run that asked for them from the start). URL query parameter: ``job``
(a job id) selects the job shown.
"""

from __future__ import annotations

import hashlib
import json
import threading

import dash
from dash import Input, Output, State, callback, dcc, html, no_update

from selfcause.core.params import INTERFERENCE_KINDS
from selfcause.core.paths import home_dir as default_home
from selfcause.queue.jobs import JobStore

from ._common import (
    ServerBusy,
    first,
    graph_config,
    heavy_slot_if,
    message,
    problem_text,
    query_string,
    safe_layout,
)
from ._evolve_form import (
    MAX_DURATION,
    MAX_GENERATIONS,
    MAX_POPULATION,
    FormProblems,
    spec_and_start,
    start_options,
)
from ._evolve_views import (
    EMPTY_BEST_TEXT,
    EMPTY_CURVE_TEXT,
    best_view,
    curve_figure,
    deleted_results,
    empty_figure,
    explore_href,
    jobs_table,
    result_id,
)
from ._protocol import Ids, UrlSync, outputs, unchanged, whole

dash.register_page(__name__, path="/evolve", name="Evolve", title="selfcause: Evolve", order=8)

# Every element id of the page, for its layout and its callbacks (ID.x is "evo-x").
ID = Ids("evo", "table_inner", "selected", "shown", "poll", "interference", "psi", "lam", "duration",
         "generations", "seed", "start", "size", "submit", "submit_message", "table", "job_title", "cancel",
         "explore", "job_message", "curve", "job_details", "continue_box", "more", "extend", "best",
         "best_caption", "retry", "optimizer")

URL = UrlSync("evo")
POLL_MS = 1000
_STORES: dict[str, JobStore] = {}
_STORES_LOCK = threading.Lock()


def store() -> JobStore:
    """This process's handle on the queue (one diskcache connection per process and home)."""
    home = str(default_home())
    with _STORES_LOCK:
        if home not in _STORES:
            _STORES[home] = JobStore(home)
        return _STORES[home]


def _field(label, control, hint=None):
    return html.Div(className="control", children=[html.Label(label, className="control-label"), control,
                                                   html.Div(hint, className="hint") if hint else None])


def _number(id_, value):
    """A number box without min, max or step: the browser would hand Dash None for a value outside
    them, and the message could not say what was typed."""
    return dcc.Input(id=id_, type="number", value=value, className="number-input", debounce=True, step="any")


@safe_layout
def layout(**query):
    wanted = first(query, "job")
    return html.Div(className="evolve", children=[
        *URL.components(),
        dcc.Store(id=ID.selected, data=wanted),
        dcc.Store(id=ID.shown),
        dcc.Interval(id=ID.poll, interval=POLL_MS),
        html.Div(className="evolve-grid", children=[
            html.Div(className="controls", children=[
                html.H2("New GA run"),
                _field("interference ψ", dcc.Dropdown(id=ID.interference, value="sigmoid",
                                                      options=[*INTERFERENCE_KINDS, "custom"],
                                                      clearable=False)),
                _field("your ψ(m) (for custom)", dcc.Input(
                    id=ID.psi, type="text", value="", className="text-input", debounce=True,
                    placeholder="e.g. 0.5*(1 + tanh(20*(abs(m) - 0.3)))")),
                _field("λ (0..1)", _number(ID.lam, 0.5)),
                _field("trial duration T", _number(ID.duration, 10), f"0 < T ≤ {MAX_DURATION:g}"),
                _field("generations", _number(ID.generations, 200), f"1 to {MAX_GENERATIONS:,}"),
                _field("seed", _number(ID.seed, 1), "a whole number ≥ 0; one seed fixes the whole run"),
                _field("start from", dcc.Dropdown(id=ID.start, options=start_options(), value="random",
                                                  clearable=False),
                       "any library population: shipped (the paper's ancestral-population protocol), "
                       "uploaded or evolved"),
                _field("population size", _number(ID.size, 50),
                       f"even, 2 to {MAX_POPULATION:,}; ignored when starting from a population"),
                _field("optimizer", dcc.Dropdown(id=ID.optimizer, value="microbial", clearable=False,
                                                 options=[{"label": "microbial GA (the paper's)",
                                                           "value": "microbial"},
                                                          {"label": "CMA-ES", "value": "cmaes"}]),
                       "CMA-ES: same scoring, from the start's best genome; see the README"),
                html.Button("Submit", id=ID.submit, className="cta"),
                html.Div(id=ID.submit_message),
            ]),
            html.Div(className="evolve-main", children=[
                html.H2("Queue"),
                html.Div(id=ID.table, className="table-box"),
                html.Div(className="job-head", children=[
                    html.H2(id=ID.job_title, children="Fitness"),
                    html.Button("Cancel this job", id=ID.cancel, className="button", disabled=True,
                                hidden=True),
                    html.Button("Retry this job", id=ID.retry, className="button", hidden=True),
                    dcc.Link("Open the result on Explore ›", id=ID.explore, href="/explore",
                             className="cta", style={"display": "none"}),
                ]),
                html.Div(id=ID.job_message),
                html.Div(id=ID.continue_box, className="evo-continue", hidden=True, children=[
                    html.Label("Continue this run for", htmlFor=ID.more),
                    _number(ID.more, 200),
                    html.Span("more generations"),
                    html.Button("Continue", id=ID.extend, className="button"),
                ]),
                html.Div(className="evo-watch", children=[
                    dcc.Graph(id=ID.curve, className="curve-graph", config=graph_config(),
                              figure=empty_figure(EMPTY_CURVE_TEXT)),
                    html.Div(className="evo-best", children=[
                        dcc.Graph(id=ID.best, className="evo-best-graph", config=graph_config(),
                                  figure=empty_figure(EMPTY_BEST_TEXT, 420)),
                        html.Div(id=ID.best_caption, className="caption"),
                    ]),
                ]),
                html.Div(id=ID.job_details, className="summary"),
            ]),
        ]),
    ])


@callback(
    Output(ID.submit_message, "children"),
    Output(ID.selected, "data", allow_duplicate=True),
    Input(ID.submit, "n_clicks"),
    State(ID.interference, "value"), State(ID.lam, "value"), State(ID.duration, "value"),
    State(ID.generations, "value"), State(ID.seed, "value"), State(ID.start, "value"),
    State(ID.size, "value"), State(ID.psi, "value"), State(ID.optimizer, "value"),
    prevent_initial_call=True,
)
def submit(_n, interference, lam, duration, generations, seed, start, size, psi="", optimizer="microbial"):
    """Check the form and queue the run; a bad value is refused with a message, nothing queued."""
    try:
        with heavy_slot_if(interference == "custom"):  # checking a new ψ tabulates it
            spec, start_name = spec_and_start(interference, lam, duration, generations, seed, start, size,
                                               psi, optimizer)
            job_id = store().submit(spec, start_name)
    except FormProblems as exc:  # every bad field at once, each its own line
        return message([f"Not queued: {line}" for line in exc.lines]), no_update
    except Exception as exc:
        return message(f"Not queued: {problem_text(exc)}"), no_update
    return message(f"Queued {job_id}.", "info"), job_id


REFRESHED = outputs(table=(ID.table, "children"), curve=(ID.curve, "figure"),
                    title=(ID.job_title, "children"), details=(ID.job_details, "children"),
                    cancel_disabled=(ID.cancel, "disabled"), cancel_hidden=(ID.cancel, "hidden"),
                    explore_href=(ID.explore, "href"),
                    explore_style=(ID.explore, "style"), message=(ID.job_message, "children"),
                    query=URL.output(), shown=(ID.shown, "data"), best=(ID.best, "figure"),
                    best_caption=(ID.best_caption, "children"), continue_hidden=(ID.continue_box, "hidden"),
                    retry_hidden=(ID.retry, "hidden"))


@callback(
    output=REFRESHED,
    inputs=[Input(ID.poll, "n_intervals"), Input(ID.selected, "data")],
    state=[State(ID.shown, "data")],
)
def refresh(_tick, selected, shown=None):
    """Every second: the queue table, and the selected job's curve, state and result link.

    The curve is the store's thinned one (at most a few thousand points, whatever the run's
    length), and when nothing shown has changed since the last tick nothing is sent at all.
    """
    try:
        records = store().list()
        ids = [r["id"] for r in records]
        unknown = selected if selected and selected not in ids else None
        if selected not in ids:
            selected = None if unknown else (ids[-1] if ids else None)
        deleted = deleted_results(records)
        seen = _signature(records, selected, unknown, deleted)
        if seen == shown:
            return unchanged(REFRESHED)
        table = jobs_table(records, ID.table_inner, selected, deleted)
        if selected is None:
            note = message(f"No job {unknown!r} in the queue; pick one from the table.") if unknown else None
            query = query_string({"job": unknown}) if unknown else ""
            return {"table": table, "curve": empty_figure(EMPTY_CURVE_TEXT), "title": "Fitness",
                    "details": None,
                    "cancel_disabled": True, "cancel_hidden": True, "explore_href": "/explore",
                    "explore_style": {"display": "none"},
                    "message": note, "query": query, "shown": seen, "best": empty_figure(EMPTY_BEST_TEXT),
                    "best_caption": None, "continue_hidden": True, "retry_hidden": True}
        record = store().get(selected)
        spec = record["spec"]
        figure = curve_figure(store().curve(selected), spec)
        try:
            best, caption = best_view(record, store().best_genome(selected))
        except ServerBusy as exc:  # the rest is shown; `shown` stays, so a later tick draws it
            best, seen = no_update, no_update
            caption = f"{exc} The best genome's runs are drawn when a slot is free."
        details = (f"{record['state']}: generation {record['generation']} of {spec['generations']}; "
                   f"{spec['interference']}, λ = {spec['lam']:g}, T = {spec['duration']:g}, "
                   f"seed {spec['seed']}, population {spec['population_size']} from "
                   f"{spec.get('start_name') or spec['start']}"
                   + (", CMA-ES" if spec.get("optimizer") == "cmaes" else "")
                   + (f"; resumed {record['resumed']}×" if record["resumed"] else "")
                   + (f"; continued {record['extended']}×" if record.get("extended") else ""))
        error = message(f"Failed: {record['error']}") if record["state"] == "failed" else None
        if result_id(record) in deleted:
            error = message(f"Its result, {result_id(record)}, was deleted from the library.", "warning")
        link = explore_href(record, deleted)
        style = {} if link else {"display": "none"}
        link = link or "/explore"
        can_cancel = record["state"] in ("queued", "running") and not record["cancel"]
        return {"table": table, "curve": figure, "title": f"Fitness of {selected}", "details": details,
                # a finished job (done, failed, cancelled) offers no Cancel; one being cancelled shows it off
                "cancel_disabled": not can_cancel,
                "cancel_hidden": record["state"] not in ("queued", "running"), "explore_href": link,
                "explore_style": style,
                "message": error, "query": query_string({"job": selected}), "shown": seen,
                "best": best, "best_caption": caption, "continue_hidden": record["state"] != "done",
                "retry_hidden": record["state"] not in ("failed", "cancelled")}
    except Exception as exc:
        return unchanged(REFRESHED, message=message(problem_text(exc)))


def _signature(records, selected, unknown, deleted=frozenset()) -> str:
    """A digest of everything the page shows (heartbeats aside), to send nothing when it has not changed."""
    visible = [{k: v for k, v in r.items() if k not in ("heartbeat", "worker")} for r in records]
    posted = store().best_genome(selected) if selected else None
    best = posted and posted.get("generation")
    text = json.dumps([visible, selected, unknown, best, sorted(deleted)], sort_keys=True, default=str)
    return hashlib.sha1(text.encode()).hexdigest()


JOB_MESSAGE = Output(ID.job_message, "children", allow_duplicate=True)
SHOWN_JOB = (State(ID.selected, "data"), State(URL.store, "data"))
"""What names the job shown, for its buttons: the selection, else the URL's ``?job=``."""


def _on_shown_job(selected, query, verb: str, act, refused: str = ""):
    """``act(job id)`` on the job shown, its words as the message; or ``refused`` and what went wrong."""
    job_id = selected or (query or "").removeprefix("?job=") or None
    try:
        if not job_id:
            raise ValueError(f"{verb}: no job selected")
        return message(act(job_id), "info")
    except Exception as exc:
        return message(refused + problem_text(exc))


@callback(JOB_MESSAGE, Input(ID.cancel, "n_clicks"), *SHOWN_JOB, prevent_initial_call=True)
def cancel(_n, selected, query):
    """Cancel the job shown (the worker stops it within a generation)."""
    def act(job_id):
        record = store().cancel(job_id)
        return f"{job_id}: {'cancelling' if record['state'] == 'running' else record['state']}."

    return _on_shown_job(selected, query, "cancel", act)


@callback(JOB_MESSAGE, Input(ID.extend, "n_clicks"), *SHOWN_JOB, State(ID.more, "value"),
          prevent_initial_call=True)
def extend(_n, selected, query, more):
    """Continue the finished job shown for ``more`` generations (queued again; the same run goes on)."""
    def act(job_id):
        record = store().extend(job_id, whole("more generations", more, 1, MAX_GENERATIONS))
        return f"{job_id} continues to {record['spec']['generations']:,} generations."

    return _on_shown_job(selected, query, "continue", act, refused="Not continued: ")


@callback(JOB_MESSAGE, Input(ID.retry, "n_clicks"), *SHOWN_JOB, prevent_initial_call=True)
def retry(_n, selected, query):
    """Queue the failed or cancelled job shown again (a worker resumes it from its last checkpoint)."""
    def act(job_id):
        store().retry(job_id)
        return f"{job_id} is queued again; it resumes from its last checkpoint."

    return _on_shown_job(selected, query, "retry", act, refused="Not retried: ")
