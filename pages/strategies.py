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

from dataclasses import dataclass, replace
from urllib.parse import urlencode

import dash
from dash import Input, Output, State, callback, clientside_callback, dash_table, dcc, html, no_update

from selfcause.census import LABELS, census_tables, read_census
from selfcause.figures_census import SIDES, label_counts_figure, threshold_scatter
from selfcause.library import default_library

from ._common import REPLACE_QUERY_JS, first, message, problem_text, query_string, safe_layout

dash.register_page(__name__, path="/strategies", name="Strategies", title="selfcause: Strategies", order=7)

ANY = "any"
TABLE_COLUMNS = (
    ("condition", "condition"),
    ("seed", "seed"),
    ("mutation", "mutation"),
    ("ancestor", "ancestor"),
    ("fitness", "F (clock, own T)"),
    ("reached", "reached"),
    ("reached_without_left", "reached, no ψ left"),
    ("reached_without_right", "reached, no ψ right"),
    ("below_threshold_left", "|m_L| < 0.5"),
    ("below_threshold_right", "|m_R| < 0.5"),
    ("psi_left", "mean ψ_L"),
    ("psi_right", "mean ψ_R"),
    ("bias_0", "β₀"),
    ("bias_1", "β₁"),
    ("labels", "labels"),
    ("orbits", "orbits (none/1/2/back)"),
    ("open", ""),
)
"""The table's columns: (field, heading)."""


@dataclass(frozen=True)
class StrategiesState:
    """What the page shows; Dash-free, so tests build it from a URL or from the controls."""

    census: str = "shipped"
    conditions: tuple[str, ...] = ()
    """Empty: every condition in the table."""
    label: str = ANY
    side: str = "larger"

    def to_query(self) -> str:
        return query_string(
            {
                "census": self.census,
                "conditions": ",".join(self.conditions) or None,
                "label": None if self.label == ANY else self.label,
                "side": None if self.side == "larger" else self.side,
            }
        )


def from_values(census, conditions, label, side, tables: dict) -> StrategiesState:
    """A checked state from control or URL values; one-line ValueError naming a bad one."""
    if census not in tables:
        raise ValueError(
            f"census: no census called {str(census)[:40]!r}; there is {', '.join(tables) or 'none'}"
        )
    if isinstance(conditions, str):
        conditions = [c for c in conditions.split(",") if c]
    if label not in (ANY, *LABELS):
        raise ValueError(f"label: expected {ANY} or one of {', '.join(LABELS)}, got {str(label)[:40]!r}")
    if side not in SIDES:
        raise ValueError(f"side: expected one of {', '.join(SIDES)}, got {str(side)[:40]!r}")
    return StrategiesState(census, tuple(conditions or ()), label, side)


def from_query(query: dict, tables: dict) -> tuple[StrategiesState, list[str]]:
    """The state a URL asks for, and one message per refused value (which keeps its default)."""
    state = StrategiesState(census=next(iter(tables), "shipped"))
    problems = []
    for key in ("census", "conditions", "label", "side"):
        raw = first(query, key)
        if raw is None:
            continue
        try:
            state = from_values(**{**state.__dict__, key: raw}, tables=tables)
        except ValueError as exc:
            problems.append(f"URL {key}={str(raw)[:40]}: {exc}; using the default.")
    return state, problems


def selected(frame, state: StrategiesState):
    """The rows the state shows (conditions and label filters), their original row numbers kept."""
    keep = frame["condition"].isin(state.conditions) if state.conditions else frame["condition"].notna()
    if state.label != ANY:
        keep &= frame["labels"].map(lambda text: state.label in str(text).split(";"))
    return frame[keep]


def explore_href(state: StrategiesState, frame, row: int) -> str:
    """Explore on census run ``row`` in its own condition (ψ, λ and its evolution T)."""
    r = frame.loc[row]
    return "/explore?" + urlencode(
        {
            "solution": f"census.{state.census}.{row}",
            "interference": r["interference"],
            "lam": f"{float(r['lam']):g}",
            "duration": f"{float(r['duration']):g}",
        }
    )


def table_rows(state: StrategiesState, frame) -> list[dict]:
    rows = []
    for row, r in frame.iterrows():
        rows.append(
            {
                "row": int(row),
                "condition": r["condition"],
                "seed": int(r["seed"]),
                "mutation": float(r["mutation"]),
                "ancestor": r["ancestor"],
                "fitness": round(float(r["fitness"]), 4),
                "reached": int(r["reached"]),
                "reached_without_left": int(r["reached_without_left"]),
                "reached_without_right": int(r["reached_without_right"]),
                "below_threshold_left": round(float(r["below_threshold_left"]), 4),
                "below_threshold_right": round(float(r["below_threshold_right"]), 4),
                "psi_left": round(float(r["psi_left"]), 3),
                "psi_right": round(float(r["psi_right"]), 3),
                "bias_0": round(float(r["bias_0"]), 3),
                "bias_1": round(float(r["bias_1"]), 3),
                "labels": str(r["labels"]).replace(";", " "),
                "orbits": f"{r['orbit_none']}/{r['orbit_type1']}/{r['orbit_type2']}/{r['orbit_backwards']}",
                "open": f"[explore ›]({explore_href(state, frame, int(row))})",
            }
        )
    return rows


def _condition_options(frame):
    return [{"label": f" {c}", "value": c} for c in dict.fromkeys(frame["condition"])]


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
            dcc.Store(id="st-query"),
            html.Div(id="st-query-sink", hidden=True),
            dcc.Location(id="st-go", refresh="callback-nav"),
            html.Div(id="st-url-message", children=message(problems, "warning")),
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
                    html.Div(
                        className="control",
                        children=[
                            html.Label("Census", className="control-label", htmlFor="st-census"),
                            dcc.Dropdown(
                                id="st-census",
                                options=[{"label": k, "value": k} for k in tables],
                                value=state.census,
                                clearable=False,
                            ),
                        ],
                    ),
                    html.Div(
                        className="control",
                        children=[
                            html.Label("Conditions", className="control-label"),
                            dcc.Checklist(
                                id="st-conditions",
                                options=_condition_options(frame),
                                inline=True,
                                value=list(state.conditions) or list(dict.fromkeys(frame["condition"])),
                            ),
                        ],
                    ),
                    html.Div(
                        className="control",
                        children=[
                            html.Label("Label", className="control-label", htmlFor="st-label"),
                            dcc.Dropdown(
                                id="st-label",
                                options=[{"label": "any run", "value": ANY}]
                                + [{"label": lab, "value": lab} for lab in LABELS],
                                value=state.label,
                                clearable=False,
                            ),
                        ],
                    ),
                    html.Div(
                        className="control",
                        children=[
                            html.Label("Scatter: below-threshold share of", className="control-label"),
                            dcc.RadioItems(
                                id="st-side",
                                value=state.side,
                                inline=True,
                                className="radio",
                                options=[
                                    {"label": f" {words}", "value": key} for key, words in SIDES.items()
                                ],
                            ),
                        ],
                    ),
                ],
            ),
            html.Div(id="st-message"),
            html.Div(id="st-summary", className="summary"),
            html.Div(
                className="strategies-figures",
                children=[
                    dcc.Graph(id="st-counts", className="strategies-graph", config={"displaylogo": False}),
                    dcc.Graph(id="st-scatter", className="strategies-graph", config={"displaylogo": False}),
                ],
            ),
            html.H3("The census table (click a column to sort; type in the second row to filter)"),
            dash_table.DataTable(
                id="st-table",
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
            ),
        ],
    )


@callback(
    Output("st-conditions", "options"),
    Output("st-conditions", "value"),
    Input("st-census", "value"),
    State("st-conditions", "value"),
    prevent_initial_call=True,
)
def switch_census(census, conditions):
    """Another census: its own conditions, keeping the ones ticked that it has."""
    tables = census_tables(default_library().home)
    try:
        frame = read_census(tables[census])
    except (KeyError, ValueError):
        return no_update, no_update
    present = list(dict.fromkeys(frame["condition"]))
    kept = [c for c in conditions or [] if c in present]
    return _condition_options(frame), kept or present


@callback(
    Output("st-counts", "figure"),
    Output("st-scatter", "figure"),
    Output("st-table", "data"),
    Output("st-summary", "children"),
    Output("st-message", "children"),
    Output("st-query", "data"),
    Input("st-census", "value"),
    Input("st-conditions", "value"),
    Input("st-label", "value"),
    Input("st-side", "value"),
)
def update(census, conditions, label, side):
    """Controls -> checked state -> the census rows shown -> bars, scatter and table."""
    try:
        tables = census_tables(default_library().home)
        state = from_values(census, conditions, label, side, tables)
        frame = read_census(tables[state.census])
        present = list(dict.fromkeys(frame["condition"]))
        if set(state.conditions) >= set(present):  # all ticked: the URL need not list them
            state = replace(state, conditions=())
        shown = selected(frame, state)
        if shown.empty:
            raise ValueError("no run matches: tick a condition, or choose another label")
        counts = label_counts_figure(frame[frame["condition"].isin(state.conditions or present)])
        summary = (
            f"{len(shown)} of {len(frame)} runs shown, from {tables[state.census].name} ({state.census})."
        )
        return (
            counts,
            threshold_scatter(shown, state.side),
            table_rows(state, shown),
            summary,
            None,
            state.to_query(),
        )
    except Exception as exc:
        return no_update, no_update, no_update, no_update, message(problem_text(exc)), no_update


clientside_callback(REPLACE_QUERY_JS, Output("st-query-sink", "children"), Input("st-query", "data"))


@callback(
    Output("st-go", "href"),
    Input("st-scatter", "clickData"),
    Input("st-table", "active_cell"),
    State("st-census", "value"),
    State("st-table", "derived_viewport_data"),
    prevent_initial_call=True,
)
def open_run(click, cell, census, viewport):
    """A clicked point, or a clicked table row, -> that run on Explore in its own condition."""
    try:
        if dash.ctx.triggered_id == "st-scatter":
            row = int(click["points"][0]["customdata"])
        else:
            row = int(viewport[cell["row"]]["row"])
        tables = census_tables(default_library().home)
        state = from_values(census, (), ANY, "larger", tables)
        return explore_href(state, read_census(tables[state.census]), row)
    except (TypeError, KeyError, IndexError, ValueError):
        return no_update
