"""The Strategies page's story and why views, and its ancestors' table (helpers of pages/strategies.py).

The story: the paper's four claims against the main census, from the same
:func:`selfcause.census.report.claim_verdicts` the README's findings come from. The why view: the
shipped study's figure (each label's share per cell with its 95 % interval), its hypotheses and their
verdicts (:mod:`selfcause.census.findings`), and a cell's runs on a click.
"""

from __future__ import annotations

import functools
from pathlib import Path

from dash import Input, Output, State, callback, dash_table, dcc, html, no_update

from selfcause.census import read_census
from selfcause.census.findings import mean_parts, verdicts, wilson
from selfcause.census.report import claim_verdicts, main_rows

from . import _strategies_state as st
from ._common import message, problem_text

STUDY = "why-not-avoid"
"""The shipped study the why view shows."""
VERDICT_CLASS = {"holds": "ok", "fails": "no", "undecided": "partly", "mixed": "partly"}


def _ci(k: int, n: int) -> str:
    low, high = wilson(k, n)
    return f"{100 * low:.0f}-{100 * high:.0f} %"


def story(tables: dict):
    """The paper's claims against the main census (and, when shipped, the study's verdicts)."""
    if "shipped" not in tables:
        return message("The shipped census (data/census/census.csv) is missing.", "warning")
    claims, mean_rows = _claims_of(_version(tables["shipped"]))
    rows = []
    for c in claims:
        verdict = "reproduced" if c["k"] else "not reproduced"
        rows.append(html.Tr([
            html.Td(c["words"]), html.Td(f"{c['k']} of {c['n']}"),
            html.Td(_ci(c["k"], c["n"]) if c["n"] else ""),
            html.Td(html.Span(verdict, className=f"status status-{'ok' if c['k'] else 'no'}")),
            html.Td(c["closest"] or "")]))
    children = [
        html.P(className="lead", children=(
            "Garner & Egbert (2022) show the fittest of five populations per interference function. The "
            "census asks the same questions of many replicates, each run's best genome labelled by fixed "
            "rules (README, 'What evolution finds'). The main census: 20 runs per condition from the shipped "
            "ancestor, λ 0.5, 4000 generations.")),
        html.Div(className="table-scroll", children=html.Table(className="table st-claims", children=[
            html.Thead(html.Tr([html.Th(h) for h in ("the paper's claim", "main census", "95 % interval",
                                                       "", "closest run, where none earns it")])),
            html.Tbody(rows)])),
        html.P(["Needs only the mean? Of the runs that need their interference, these still reach 10 or more "
                "of 12 lights with that side's ψ replaced by its mean (needs-only-mean): "
                + "; ".join(mean_rows) + ". ",
                dcc.Link("The census's charts and runs ›", href="/strategies?view=census", className="cta")]),
    ]
    if STUDY in tables:
        children.append(html.P(["Why not avoid? The study tests five hypotheses: ", *_verdict_spans(tables),
                                " ", dcc.Link("The study ›", href=f"/strategies?view=why&census={STUDY}",
                                              className="cta")]))
    return children


@functools.lru_cache(maxsize=8)
def _claims_of(census: tuple[str, int, int]) -> tuple[list[dict], list[str]]:
    """The paper's claims against the main census, and each condition's needs-only-mean count, from
    (path, mtime, size) of the census: computed once per version of the file. Shared: read only."""
    main = main_rows(read_census(Path(census[0])))
    mean_rows = []
    for condition in ("sigmoid", "squared", "sinusoidal"):
        a, _, _ = mean_parts(main[main["condition"] == condition].to_dict("records"))
        mean_rows.append(f"{condition}: {a['k']} of {a['n']}")
    return claim_verdicts(main), mean_rows


def _verdict_spans(tables: dict) -> list:
    out = []
    for v in _verdicts(tables):
        out += [html.Strong(f"{v['key']} "), html.Span(v["verdict"], className=f"status status-"
                                                                               f"{VERDICT_CLASS[v['verdict']]}"),
                " "]
    return out


def _verdicts(tables: dict) -> list[dict]:
    shipped = tables.get("shipped")
    return _verdicts_of(_version(tables[STUDY].parent / "study.toml"), _version(tables[STUDY]),
                        _version(shipped) if shipped is not None else None)


def _version(path) -> tuple[str, int, int]:
    """(path, mtime, size): a cache key that changes when the file is written anew."""
    stat = Path(path).stat()
    return str(path), stat.st_mtime_ns, stat.st_size


@functools.lru_cache(maxsize=8)
def _verdicts_of(design: tuple, study: tuple, shipped: tuple | None) -> list[dict]:
    """The study's verdicts from (path, mtime, size) of its design, its table and the shipped census:
    computed once per version of those files (0.2-0.4 s of every Strategies load, else). Shared:
    read only."""
    from selfcause.study.design import load_design

    return verdicts(load_design(Path(design[0])), read_census(Path(study[0])),
                    read_census(Path(shipped[0])) if shipped else None)


def profiles_table(rows):
    """The ancestors of these rows: orbit profile and sigmoid descendants (st.ancestor_profiles)."""
    found = st.ancestor_profiles(rows)
    if not found:
        return html.P("These runs started from random: no ancestor to profile.", className="hint")
    head = ("ancestor", "|m_L| < 0.5", "|m_R| < 0.5", "crossings of 0.5 per time unit, left", "right",
            "sigmoid runs", "avoid", "need their ψ")
    body = [html.Tr([html.Td(r["ancestor"]), html.Td(f"{r['below_left']:.1%}"),
                     html.Td(f"{r['below_right']:.1%}"),
                     html.Td(f"{r['crossings_left']:.2f}"), html.Td(f"{r['crossings_right']:.2f}"),
                     html.Td(r["sigmoid_runs"]), html.Td(r["avoid"]), html.Td(r["needs"])])
            for r in found if r["below_left"] is not None]
    return html.Table(className="table st-profiles",
                      children=[html.Thead(html.Tr([html.Th(h) for h in head])), html.Tbody(body)])


# --- the why view ----------------------------------------------------------------------------


def why_layout(ID, config):
    return [
        html.P(className="lead", children=(
            "Why does evolution here use its interference instead of avoiding it? The study evolves more "
            "runs in cells that each change one thing, and tests five hypotheses by rules fixed before its "
            "runs finished. Each point is a share of runs with its 95 % Wilson interval; click a point to "
            "list that cell's runs.")),
        html.Div(id=ID.verdicts),
        dcc.Loading(type="circle", delay_show=200, children=dcc.Graph(id=ID.why, className="strategies-why",
                                                                      config=config)),
        html.Div(className="strategies-controls", children=[
            html.Label("Cell", htmlFor=ID.why_cell, className="control-label"),
            dcc.Dropdown(id=ID.why_cell, clearable=True, placeholder="click a point, or pick a cell"),
        ]),
        runs_table(ID.why_table, left_aligned=()),
    ]


def runs_table(component_id: str, left_aligned=("condition", "cell", "ancestor", "labels")):
    """A sortable table of runs (st.TABLE_COLUMNS), 20 a page, each with its 'open' link (a click on a
    row opens that run on Explore); the ``left_aligned`` columns' text to the left."""
    return dash_table.DataTable(
        id=component_id,
        columns=[{"id": key, "name": name, **({"presentation": "markdown"} if key == "open" else {})}
                 for key, name in st.TABLE_COLUMNS],
        sort_action="native", page_size=20, markdown_options={"link_target": "_self"},
        style_table={"overflowX": "auto"},
        style_cell={"fontFamily": "Arial, sans-serif", "fontSize": 16, "padding": "4px 6px"},
        style_header={"fontWeight": "bold", "whiteSpace": "normal"},
        style_cell_conditional=[{"if": {"column_id": c}, "textAlign": "left"} for c in left_aligned]
        + [{"if": {"column_id": "open"}, "minWidth": "7rem", "width": "7rem"}],
        style_data={"whiteSpace": "normal", "height": "auto"},
    )


def register_why_callbacks(ID) -> None:
    """The why view's callbacks: the figure and verdicts when it is shown; a cell's runs on a click."""
    from selfcause.library import default_library
    from selfcause.library.exhibits import census_tables

    @callback(Output(ID.why, "figure"), Output(ID.verdicts, "children"), Output(ID.why_cell, "options"),
              Input(ID.view, "value"))
    def draw_why(view):
        if view != "why":
            return no_update, no_update, no_update
        try:
            from selfcause.figures.study import study_figure
            from selfcause.study.design import load_design

            tables = census_tables(default_library().home)
            if STUDY not in tables:
                missing = ("The study's table (data/studies/why-not-avoid/study.csv) is not in this copy: "
                           "run selfcause study on its study.toml.")
                return no_update, message(missing, "warning"), []
            frame = read_census(tables[STUDY])
            census = read_census(tables["shipped"]) if "shipped" in tables else None
            design = load_design(tables[STUDY].parent / "study.toml")
            figure = study_figure(design, frame, census, width=None)
            figure.update_layout(width=None, autosize=True)
            items = [html.Li([html.Strong(f"{v['key']}: "),
                              html.Span(v["verdict"],
                                        className=f"status status-{VERDICT_CLASS[v['verdict']]}"),
                              " ", v["claim"]]) for v in _verdicts(tables)]
            cells = [{"label": f"{part['cell'].iloc[0]} ({part['condition'].iloc[0]})", "value": key}
                     for key, part in frame.groupby("cell_key", sort=False)]
            return figure, html.Ul(items, className="st-verdicts"), cells
        except Exception as exc:
            return no_update, message(problem_text(exc)), []

    @callback(Output(ID.why_cell, "value"), Input(ID.why, "clickData"), State(ID.why_cell, "options"),
              prevent_initial_call=True)
    def pick_cell(click, options):
        try:
            x = str(click["points"][0]["x"])
            return next(o["value"] for o in options or [] if o["label"].startswith(x + " "))
        except (TypeError, KeyError, IndexError, StopIteration):
            return no_update

    @callback(Output(ID.why_table, "data"), Input(ID.why_cell, "value"), prevent_initial_call=True)
    def cell_runs(cell):
        if not cell:
            return []
        tables = census_tables(default_library().home)
        frame = read_census(tables[STUDY])
        state = st.StrategiesState(STUDY, group=f"cell:{cell}")
        return st.table_rows(state, st.selected(frame, state))
