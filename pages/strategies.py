"""Strategies: what evolution found, against what the paper claimed, and why (not in the paper).

URL query parameters (all optional; the page writes them back as you change the controls; a
bad value shows a message and falls back to its default):

===========  =================================================================  ==========
parameter    meaning                                                            default
===========  =================================================================  ==========
view         ``story`` (the paper's claims against the census), ``census``      story
             (its charts and table) or ``why`` (the study of why not avoid)
census       ``shipped`` (data/census), a shipped study (``why-not-avoid``) or    shipped
             a sweep's name under $SELFCAUSE_HOME/sweeps
group        the study selector: ``main``, ``mutation``, ``ancestors``, ``all``   main / all
             (a census), or ``all``, ``cell:KEY`` (a study)
conditions   conditions shown, comma separated (ancestor, control, sigmoid, ...)  all
label        only runs earning this label (``any``: every run)                  any
side         the scatter's below-threshold share: left, right or larger          larger
seed, mutation, lam, generations   plain numbers: only runs with that value
ancestor     only runs from that ancestor; reached: at least that many lights
===========  =================================================================  ==========

A click on a point of the scatter, or on a row of a table, opens that run's best genome on Explore
in its own condition; a click on a cell of the why figure lists that cell's runs.
"""

from __future__ import annotations

from dataclasses import replace

import dash
from dash import Input, Output, State, callback, dcc, html, no_update

from selfcause.census import LABELS, condition_order, read_census
from selfcause.census.checks import shown_rows
from selfcause.figures.census import SIDES, label_share_grid, threshold_scatter
from selfcause.library import default_library
from selfcause.library.exhibits import census_tables

from . import _strategies_state as st
from . import _strategies_views as views
from ._analysis_common import label
from ._common import graph_config, message, problem_text, safe_layout
from ._protocol import Ids, UrlSync, outputs, unchanged

GRAPH_CONFIG = graph_config()
URL = UrlSync("st")

dash.register_page(__name__, path="/strategies", name="Strategies", title="selfcause: Strategies", order=6)

# Every element id of the page, for its layout and its callbacks (ID.x is "st-x").
ID = Ids("st", "go", "url_message", "census", "conditions", "label", "side", "message", "summary", "counts",
         "scatter", "table", "view", "story", "census_view", "why_view", "profiles", "why", "verdicts",
         "why_cell", "why_table", "seed", "mutation", "lam", "generations", "ancestor", "reached")
FILTER_IDS = (ID.seed, ID.mutation, ID.lam, ID.generations, ID.ancestor, ID.reached)


def _conditions(frame) -> list[str]:
    return sorted(set(frame["condition"]), key=condition_order)


def _condition_options(frame):
    return [{"label": f" {c}", "value": c} for c in _conditions(frame)]


def study_options(tables: dict) -> list[dict]:
    """The study selector: every group of every table, as 'CENSUS|GROUP'."""
    out = []
    for key, path in tables.items():
        try:
            frame = read_census(path)
        except ValueError:
            continue
        for group, words in st.groups(frame, key).items():
            prefix = "census" if key == "shipped" else key
            out.append({"label": f"{prefix}: {words}", "value": f"{key}|{group}"})
    return out


def _filter_box(component_id, value, text, placeholder):
    return label(text, dcc.Input(id=component_id, type="text", value=value, debounce=True,
                                 placeholder=placeholder, className="number-input st-filter"))


def _filters(state: st.StrategiesState):
    def shown(v):
        return "" if v in (None, "") else (f"{v:g}" if isinstance(v, float) else str(v))

    return html.Div(className="strategies-filters", children=[
        _filter_box(ID.seed, shown(state.seed), "Seed", "any"),
        _filter_box(ID.mutation, shown(state.mutation), "Mutation", "any"),
        _filter_box(ID.lam, shown(state.lam), "λ", "any"),
        _filter_box(ID.generations, shown(state.generations), "Generations", "any"),
        _filter_box(ID.ancestor, state.ancestor, "Ancestor", "any"),
        _filter_box(ID.reached, shown(state.reached), "Lights reached ≥", "0"),
    ])


def warm_up() -> None:
    """The story's claims and the study's verdicts read once at start (app.warm_pages), so that
    the first visit reads them from memory like every later one."""
    tables = census_tables(default_library().home)
    if tables:
        views.story(tables)


@safe_layout
def layout(**query):
    tables = census_tables(default_library().home)
    if not tables:
        return html.Div(className="strategies", children=[html.H2("Strategies"), message(
            "No census found: data/census/census.csv is missing and no sweep under $SELFCAUSE_HOME/sweeps "
            "has a census.csv (selfcause census DIR --out DIR/census.csv).", "warning")])
    state, problems = st.from_query(query, tables)
    frame = read_census(tables[state.census])
    return html.Div(className="strategies", children=[
        *URL.components(),
        dcc.Location(id=ID.go, refresh="callback-nav"),
        html.Div(id=ID.url_message, children=message(problems, "warning")),
        html.H2("Strategies: what evolution finds"),
        dcc.RadioItems(id=ID.view, value=state.view, inline=True, className="radio st-views", options=[
            {"label": " The paper against the census", "value": "story"},
            {"label": " The census: charts and runs", "value": "census"},
            {"label": " Why? The study", "value": "why"}]),
        html.Div(id=ID.story, hidden=state.view != "story", children=views.story(tables)),
        html.Div(id=ID.census_view, hidden=state.view != "census", children=[
            html.Div(className="strategies-controls", children=[
                label("Study", dcc.Dropdown(id=ID.census, options=study_options(tables), clearable=False,
                                            value=f"{state.census}|{state.group}")),
                label("Conditions", dcc.Checklist(
                    id=ID.conditions, options=_condition_options(frame), inline=True,
                    value=list(state.conditions) or _conditions(st.group_rows(frame, state.group)))),
                label("Label", dcc.Dropdown(id=ID.label, clearable=False, value=state.label,
                                            options=[{"label": "any run", "value": st.ANY}]
                                            + [{"label": lab, "value": lab} for lab in LABELS])),
                label("Scatter: below-threshold share of", dcc.RadioItems(
                    id=ID.side, value=state.side, inline=True, className="radio",
                    options=[{"label": f" {w}", "value": k} for k, w in SIDES.items()])),
            ]),
            _filters(state),
            html.Div(id=ID.message),
            html.Div(id=ID.summary, className="summary"),
            html.Div(className="strategies-figures", children=[
                html.Div([html.H3("Runs earning each label (k of N)"),
                          dcc.Graph(id=ID.counts, className="strategies-graph", config=GRAPH_CONFIG)]),
                html.Div([html.H3("Fitness against the time below |m| = 0.5 (click a run to explore it)"),
                          dcc.Graph(id=ID.scatter, className="strategies-graph", config=GRAPH_CONFIG)]),
            ]),
            html.H3("The runs (click a column to sort; the filters above choose the rows)"),
            views.runs_table(ID.table),
            html.H3("The ancestors: their motors' orbit profile, and their sigmoid descendants"),
            html.Div(id=ID.profiles, className="table-scroll"),
        ]),
        html.Div(id=ID.why_view, hidden=state.view != "why", children=views.why_layout(ID, GRAPH_CONFIG)),
    ])


@callback(
    Output(ID.conditions, "options"),
    Output(ID.conditions, "value"),
    Input(ID.census, "value"),
    State(ID.conditions, "value"),
    prevent_initial_call=True,
)
def switch_census(study, conditions):
    """Another table or group: its own conditions, keeping the ones ticked that it has."""
    tables = census_tables(default_library().home)
    try:
        census, group = str(study).split("|", 1)
        frame = st.group_rows(read_census(tables[census]), group)
    except (KeyError, ValueError):
        return no_update, no_update
    present = _conditions(frame)
    kept = [c for c in conditions or [] if c in present]
    return _condition_options(frame), kept or present


SHOWN = outputs(counts=(ID.counts, "figure"), scatter=(ID.scatter, "figure"), table=(ID.table, "data"),
                summary=(ID.summary, "children"), message=(ID.message, "children"), query=URL.output(),
                profiles=(ID.profiles, "children"), story_hidden=(ID.story, "hidden"),
                census_hidden=(ID.census_view, "hidden"), why_hidden=(ID.why_view, "hidden"))


@callback(output=SHOWN, inputs=[Input(ID.census, "value"), Input(ID.conditions, "value"),
                                Input(ID.label, "value"), Input(ID.side, "value"), Input(ID.view, "value"),
                                *(Input(f, "value") for f in FILTER_IDS)])
def update(study, conditions, label_, side, view="story", seed=None, mutation=None, lam=None,
           generations=None, ancestor="", reached=None):
    """Controls -> checked state -> the rows shown -> the grid, the scatter, the table and the URL."""
    hidden = {"story_hidden": view != "story", "census_hidden": view != "census", "why_hidden": view != "why"}
    try:
        tables = census_tables(default_library().home)
        census, _, group = str(study).partition("|")
        state = st.from_values(census, conditions, label_, side, tables, view, group, seed, mutation, lam,
                               generations, ancestor, reached)
        frame, left_out = shown_rows(read_census(tables[state.census]))  # a damaged row costs only itself
        rows = st.group_rows(frame, state.group)
        if set(state.conditions) >= set(_conditions(rows)):  # all ticked: the URL need not list them
            state = replace(state, conditions=())
        shown = st.selected(frame, state)
        if shown.empty:
            raise ValueError("no run matches: tick a condition, choose another label or clear a filter")
        by = st.group_by(frame, state.group)
        order = st.level_order(shown, by)
        ordered = shown.iloc[sorted(range(len(shown)), key=lambda i: order.index(shown[by].iloc[i]))]
        summary = (f"{len(shown)} of {len(rows)} runs of this group shown "
                   f"({tables[state.census].parent.name}/{tables[state.census].name}).")
        if view != "census":  # the charts and tables are drawn when their view is shown, not hidden
            return unchanged(SHOWN, summary=summary, message=message(_first_lines(left_out), "warning"),
                             query=state.to_query(), **hidden)
        return {"counts": label_share_grid(ordered, by),
                "scatter": threshold_scatter(ordered, state.side, by),
                "table": st.table_rows(state, shown), "summary": summary,
                "profiles": views.profiles_table(rows),
                "message": message(_first_lines(left_out), "warning"), "query": state.to_query(), **hidden}
    except Exception as exc:
        return unchanged(SHOWN, message=message(problem_text(exc)), **hidden)


def _first_lines(lines: list[str], shown: int = 5) -> list[str]:
    """The first few of many messages, and how many more there are."""
    more = [f"... and {len(lines) - shown} more rows left out"] if len(lines) > shown else []
    return lines[:shown] + more


@callback(
    Output(ID.go, "href"),
    Input(ID.scatter, "clickData"),
    Input(ID.table, "active_cell"),
    Input(ID.why_table, "active_cell"),
    State(ID.census, "value"),
    State(ID.table, "derived_viewport_data"),
    State(ID.why_table, "derived_viewport_data"),
    prevent_initial_call=True,
)
def open_run(click, cell, why_cell, study, viewport, why_viewport):
    """A clicked point, or a clicked table row, -> that run on Explore in its own condition."""
    try:
        tables = census_tables(default_library().home)
        if dash.ctx.triggered_id == ID.why_table:
            census, row = views.STUDY, int(why_viewport[why_cell["row"]]["row"])
        else:
            census = str(study).split("|", 1)[0]
            row = (int(click["points"][0]["customdata"]) if dash.ctx.triggered_id == ID.scatter
                   else int(viewport[cell["row"]]["row"]))
        state = st.from_values(census, (), st.ANY, "larger", tables)
        return st.explore_href(state, read_census(tables[state.census]), row)
    except (TypeError, KeyError, IndexError, ValueError):
        return no_update


views.register_why_callbacks(ID)
