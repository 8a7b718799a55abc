"""Strategies: what evolution found, by the census rules, over many runs (not in the paper).

URL query parameters (all optional; the page writes them back as you change the controls; a
bad value shows a message and falls back to its default):

==========  ==================================================================  ==========
parameter   meaning                                                             default
==========  ==================================================================  ==========
census      ``shipped`` (data/census) or a sweep's name under $SELFCAUSE_HOME    shipped
conditions  conditions shown, comma separated (ancestor, control, sigmoid, ...)  all
label       only runs earning this label (``any``: every run)                   any
side        the scatter's below-threshold share: left, right or larger           larger
==========  ==================================================================  ==========

A click on a point of the scatter, or on a row of the table, opens that run's best genome
on Explore in its own condition.
"""

from __future__ import annotations

from dataclasses import replace

import dash
from dash import Input, Output, State, callback, dash_table, dcc, html, no_update

from selfcause.census import LABELS, condition_order, read_census
from selfcause.census_checks import shown_rows
from selfcause.census_exhibits import census_tables
from selfcause.figures_census import SIDES, label_counts_figure, threshold_scatter
from selfcause.library import default_library

from ._analysis_common import label
from ._common import graph_config, message, problem_text, safe_layout
from ._protocol import Ids, UrlSync, outputs, unchanged
from ._strategies_state import ANY, TABLE_COLUMNS, explore_href, from_query, from_values, selected, table_rows

GRAPH_CONFIG = graph_config()
URL = UrlSync("st")

dash.register_page(__name__, path="/strategies", name="Strategies", title="selfcause: Strategies", order=6)

# Every element id of the page, for its layout and its callbacks (ID.x is "st-x").
ID = Ids("st", "go", "url_message", "census", "conditions", "label", "side", "message", "summary", "counts",
         "scatter", "table")

def _conditions(frame) -> list[str]:
    return sorted(set(frame["condition"]), key=condition_order)


def _condition_options(frame):
    return [{"label": f" {c}", "value": c} for c in _conditions(frame)]


@safe_layout
def layout(**query):
    tables = census_tables(default_library().home)
    if not tables:
        return html.Div(
            className="strategies",
            children=[
                html.H2("Strategies"),
                message(
                    "No census found: data/census/census.csv is missing and no sweep under "
                    "$SELFCAUSE_HOME/sweeps has a census.csv (selfcause census DIR --out DIR/census.csv).",
                    "warning",
                ),
            ],
        )
    state, problems = from_query(query, tables)
    frame = read_census(tables[state.census])
    return html.Div(
        className="strategies",
        children=[
            *URL.components(),
            dcc.Location(id=ID.go, refresh="callback-nav"),
            html.Div(id=ID.url_message, children=message(problems, "warning")),
            html.H2("Strategies: what evolution finds"),
            html.P(
                className="lead",
                children=(
                    "Each row is one GA run's best genome, classified in its own condition by fixed "
                    "rules: avoids-SIDE (|m| < 0.5 in at least 99% of samples, 20 ≤ t ≤ 50), "
                    "needs-interference-SIDE (reaches ≥ 10 of 12 lights intact, ≤ 6 without that side's "
                    "ψ), raised-input-biases (β₀ and β₁ each ≥ 1 above the ancestor's), two-orbit-types "
                    "(≥ 2 lights in each of two orbit classes)."
                ),
            ),
            html.Div(
                className="strategies-controls",
                children=[
                    label(
                        "Census",
                        dcc.Dropdown(id=ID.census, options=[{"label": k, "value": k} for k in tables],
                                     value=state.census, clearable=False),
                    ),
                    label(
                        "Conditions",
                        dcc.Checklist(id=ID.conditions, options=_condition_options(frame), inline=True,
                                      value=list(state.conditions) or _conditions(frame)),
                    ),
                    label(
                        "Label",
                        dcc.Dropdown(id=ID.label, options=[{"label": "any run", "value": ANY}]
                                     + [{"label": lab, "value": lab} for lab in LABELS],
                                     value=state.label, clearable=False),
                    ),
                    label(
                        "Scatter: below-threshold share of",
                        dcc.RadioItems(id=ID.side, value=state.side, inline=True, className="radio",
                                       options=[{"label": f" {w}", "value": k} for k, w in SIDES.items()]),
                    ),
                ],
            ),
            html.Div(id=ID.message),
            html.Div(id=ID.summary, className="summary"),
            html.Div(
                className="strategies-figures",
                children=[
                    html.Div([
                        html.H3("Runs earning each label, per condition (k of N)"),
                        dcc.Graph(id=ID.counts, className="strategies-graph", config=GRAPH_CONFIG),
                    ]),
                    html.Div([
                        html.H3("Fitness against the time spent below |m| = 0.5 (click a run to explore it)"),
                        dcc.Graph(id=ID.scatter, className="strategies-graph", config=GRAPH_CONFIG),
                    ]),
                ],
            ),
            html.H3("The census table (click a column to sort; type in the second row to filter)"),
            dash_table.DataTable(
                id=ID.table,
                columns=[
                    {"id": key, "name": name, **({"presentation": "markdown"} if key == "open" else {})}
                    for key, name in TABLE_COLUMNS
                ],
                sort_action="native",
                filter_action="native",
                page_size=25,
                markdown_options={"link_target": "_self"},
                style_table={"overflowX": "auto"},
                style_cell={"fontFamily": "Arial, sans-serif", "fontSize": 15, "padding": "3px 6px"},
                style_header={"fontWeight": "bold", "whiteSpace": "normal"},
                style_cell_conditional=[
                    {"if": {"column_id": c}, "textAlign": "left"} for c in ("condition", "ancestor", "labels")
                ]
                + [{"if": {"column_id": "open"}, "minWidth": "5.5rem"}],
                style_data={"whiteSpace": "normal", "height": "auto"},
            ),
        ],
    )


@callback(
    Output(ID.conditions, "options"),
    Output(ID.conditions, "value"),
    Input(ID.census, "value"),
    State(ID.conditions, "value"),
    prevent_initial_call=True,
)
def switch_census(census, conditions):
    """Another census: its own conditions, keeping the ones ticked that it has."""
    tables = census_tables(default_library().home)
    try:
        frame = read_census(tables[census])
    except (KeyError, ValueError):
        return no_update, no_update
    present = _conditions(frame)
    kept = [c for c in conditions or [] if c in present]
    return _condition_options(frame), kept or present


SHOWN = outputs(counts=(ID.counts, "figure"), scatter=(ID.scatter, "figure"), table=(ID.table, "data"),
                summary=(ID.summary, "children"), message=(ID.message, "children"), query=URL.output())


@callback(output=SHOWN, inputs=[Input(ID.census, "value"), Input(ID.conditions, "value"),
                                Input(ID.label, "value"), Input(ID.side, "value")])
def update(census, conditions, label, side):
    """Controls -> checked state -> the census rows shown -> bars, scatter and table."""
    try:
        tables = census_tables(default_library().home)
        state = from_values(census, conditions, label, side, tables)
        frame, left_out = shown_rows(read_census(tables[state.census]))  # a damaged row costs only itself
        present = _conditions(frame)
        if set(state.conditions) >= set(present):  # all ticked: the URL need not list them
            state = replace(state, conditions=())
        shown = selected(frame, state)
        if shown.empty:
            raise ValueError("no run matches: tick a condition, or choose another label")
        counts = label_counts_figure(frame[frame["condition"].isin(state.conditions or present)])
        summary = (
            f"{len(shown)} of {len(frame)} runs shown, from {tables[state.census].name} ({state.census})."
        )
        return {"counts": counts, "scatter": threshold_scatter(shown, state.side),
                "table": table_rows(state, shown), "summary": summary,
                "message": message(_first_lines(left_out), "warning"), "query": state.to_query()}
    except Exception as exc:
        return unchanged(SHOWN, message=message(problem_text(exc)))


def _first_lines(lines: list[str], shown: int = 5) -> list[str]:
    """The first few of many messages, and how many more there are."""
    more = [f"... and {len(lines) - shown} more rows left out"] if len(lines) > shown else []
    return lines[:shown] + more


@callback(
    Output(ID.go, "href"),
    Input(ID.scatter, "clickData"),
    Input(ID.table, "active_cell"),
    State(ID.census, "value"),
    State(ID.table, "derived_viewport_data"),
    prevent_initial_call=True,
)
def open_run(click, cell, census, viewport):
    """A clicked point, or a clicked table row, -> that run on Explore in its own condition."""
    try:
        if dash.ctx.triggered_id == ID.scatter:
            row = int(click["points"][0]["customdata"])
        else:
            row = int(viewport[cell["row"]]["row"])
        tables = census_tables(default_library().home)
        state = from_values(census, (), ANY, "larger", tables)
        return explore_href(state, read_census(tables[state.census]), row)
    except (TypeError, KeyError, IndexError, ValueError):
        return no_update
