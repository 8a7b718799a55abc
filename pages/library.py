"""Library: every solution the app knows (shipped, evolved, uploaded), one genome viewed in detail.

URL query parameter: ``solution`` (a library id) picks the genome shown.
Uploaded files are validated (a bad one gets a message naming the problem and
nothing is stored) and kept on disk under ``$SELFCAUSE_HOME/library``
(default ``var/library``), so they survive restarts.
"""

from __future__ import annotations

from urllib.parse import urlencode

import dash
from dash import Input, Output, State, callback, dcc, html, no_update

from selfcause import figures
from selfcause.library import default_library

from ._common import first, graph_config, message, problem_text, query_string, safe_layout
from ._protocol import Ids, UrlSync, download_callback, outputs, upload_callback

dash.register_page(__name__, path="/library", name="Library", title="selfcause: Library", order=9)

# Every element id of the page, for its layout and its callbacks (ID.x is "lib-x").
ID = Ids("lib", "table_inner", "problems", "table", "upload", "upload_message", "solution",
         "download_button", "download", "explore_link", "message", "details", "genome")

URL = UrlSync("lib")


def _explore_href(solution) -> str:
    params = {"solution": solution.id}
    if solution.condition:
        params.update(interference=solution.condition["interference"], lam=f"{solution.condition['lam']:g}")
    return "/explore?" + urlencode(params)


def solutions_table(library) -> html.Table:
    """The library as a table: name, source, condition, fitness, provenance and links."""
    head = html.Thead(html.Tr([html.Th(h) for h in
                               ("name", "id", "source", "evolved under", "fitness F", "provenance", "")]))
    rows = []
    for s in library.solutions():
        rows.append(html.Tr(className=f"source-{s.source}", children=[
            html.Td(dcc.Link(s.name, href=f"/library?solution={s.id}", className="solution-link nowrap")),
            html.Td(s.id, className="mono nowrap"),
            html.Td(s.source),
            html.Td(s.condition_text(), className="nowrap"),
            html.Td("—" if s.fitness is None else f"{s.fitness:.3f}", className="num nowrap"),
            html.Td(s.provenance, className="provenance"),
            html.Td(dcc.Link("explore ›", href=_explore_href(s), className="explore-link nowrap")),
        ]))
    if not rows:
        rows = [html.Tr(html.Td("No solutions yet: upload a genome or population file.", colSpan=7))]
    return html.Table([head, html.Tbody(rows)], className="table", id=ID.table_inner)


def _options(solutions):
    return [{"label": s.name if s.name == s.id else f"{s.name} ({s.id})", "value": s.id} for s in solutions]


def _problems(library):
    return message([f"Skipped a shipped file: {p}" for p in library.problems], "warning")


@safe_layout
def layout(**query):
    library = default_library()
    solutions = library.solutions()
    ids = [s.id for s in solutions]
    wanted = first(query, "solution")
    note = None
    if wanted is not None and wanted not in ids:
        note = message(f"URL solution={str(wanted)[:40]}: no such solution in the library.", "warning")
        wanted = None
    chosen = wanted or ("ancestor" if "ancestor" in ids else (ids[0] if ids else None))
    return html.Div(className="library", children=[
        *URL.components(),
        note,
        html.H2("Solutions"),
        html.Div(id=ID.problems, children=_problems(library)),
        html.Div(id=ID.table, className="table-box", children=solutions_table(library)),
        html.Div(className="upload-row", children=[
            # max_size -1: the server checks size and name, and says what is wrong
            dcc.Upload(id=ID.upload, className="upload", max_size=-1,
                       children=html.Div(["Drop a genome or population file (.json) here, or ",
                                          html.U("choose one")])),
            html.Div(id=ID.upload_message),
        ]),
        html.H2("Genome"),
        html.Div(className="viewer-controls", children=[
            dcc.Dropdown(id=ID.solution, options=_options(solutions),
                         value=chosen, clearable=False, className="viewer-dropdown"),
            html.Button("Download JSON", id=ID.download_button, className="button"),
            dcc.Download(id=ID.download),
            dcc.Link("Open in Explore ›", id=ID.explore_link, href="/explore",
                     className="button link-button"),
        ]),
        html.Div(id=ID.message),
        html.Div(className="viewer", children=[
            html.Div(id=ID.details, className="details"),
            dcc.Graph(id=ID.genome, className="genome-graph", config=graph_config(),
                      figure={"layout": {"xaxis": {"visible": False}, "yaxis": {"visible": False}}}),
        ]),
    ])


SHOWN = outputs(figure=(ID.genome, "figure"), details=(ID.details, "children"),
                explore_href=(ID.explore_link, "href"), message=(ID.message, "children"),
                query=URL.output())


@callback(output=SHOWN, inputs=[Input(ID.solution, "value")])
def show_genome(solution_id):
    """A solution -> its weights heatmap, τ and β, and its details."""
    try:
        library = default_library()
        solution = library.get(solution_id)
        genome = library.genome(solution)
        details = html.Dl([
            html.Dt("name"), html.Dd(solution.name),
            html.Dt("source"), html.Dd(solution.source),
            html.Dt("evolved under"), html.Dd(solution.condition_text()),
            html.Dt("fitness F"),
            html.Dd("unknown" if solution.fitness is None else f"{solution.fitness:.4f}"),
            html.Dt("provenance"), html.Dd(solution.provenance or "—"),
        ])
        return {"figure": figures.genome_figure(genome), "details": details,
                "explore_href": _explore_href(solution), "message": None,
                "query": query_string({"solution": solution.id})}
    except Exception as exc:
        return {"figure": no_update, "details": None, "explore_href": no_update,
                "message": message(problem_text(exc)), "query": no_update}


def _genome_file(_n, solution_id):
    """The chosen genome as a genome file (selfcause.genome/1 JSON)."""
    text = default_library().genome_json(solution_id)
    return dcc.send_string(text, f"{solution_id}.json", type="application/json")


download_genome = download_callback(ID.download, ID.message, [Input(ID.download_button, "n_clicks")],
                                    [State(ID.solution, "value")], _genome_file)


def _stored(library, new_id, _filename):
    """An upload stored: the table and the picker show it, and it is picked."""
    return solutions_table(library), _options(library.solutions()), new_id


upload = upload_callback(ID.upload, [Output(ID.table, "children"), Output(ID.solution, "options"),
                                     Output(ID.solution, "value")], ID.upload_message, _stored,
                         refused="Not stored: ")
