"""Library: every solution the app knows (shipped, evolved, uploaded), one solution viewed in detail.

URL query parameter: ``solution`` (a library id) picks the solution shown.
Uploaded files are validated (a bad one gets a message naming the problem and
nothing is stored) and kept whole on disk under ``$SELFCAUSE_HOME/library``
(default ``var/library``), so they survive restarts: a population keeps every member,
their names and the file's metadata, and downloads back as the same file. A file whose
genomes are in the library already is not stored twice (the message names the entry).
Uploaded and evolved entries can be renamed and deleted; shipped ones cannot.
"""

from __future__ import annotations

from urllib.parse import urlencode

import dash
from dash import Input, Output, State, callback, clientside_callback, dcc, html, no_update

from selfcause import figures
from selfcause.core.params import INTERFERENCE_KINDS
from selfcause.library import default_library
from selfcause.library.solutions import DEFAULT_EVOLUTION_DURATION

from ._common import (
    first,
    graph_config,
    message,
    problem_text,
    query_string,
    safe_layout,
    store_upload,
)
from ._protocol import Ids, UrlSync, download_callback, first_view, number, outputs, upload_note

dash.register_page(__name__, path="/library", name="Library", title="selfcause: Library", order=9)

# Every element id of the page, for its layout and its callbacks (ID.x is "lib-x").
ID = Ids("lib", "table_inner", "problems", "table", "upload", "upload_message", "solution",
         "download_button", "download", "explore_link", "message", "details", "genome",
         "rename_name", "rename", "delete", "confirm_delete", "edit", "scrolled", "notice",
         "cond_interference", "cond_lam", "cond_duration", "set_condition")

URL = UrlSync("lib")

F_LIGHTS = "the 12 clock lights"
"""Which lights a library fitness F is the mean over (the clock fitness every run records)."""


def _explore_href(solution) -> str:
    params = {"solution": solution.id}
    if solution.condition:
        params.update(interference=solution.condition["interference"], lam=f"{solution.condition['lam']:g}")
        if solution.condition.get("psi"):
            params["psi"] = solution.condition["psi"]
    return "/explore?" + urlencode(params)


def fitness_text(solution, digits: int = 3) -> str:
    """``1.234 at T = 20``: the table's column names the lights (the 12 clock lights), each cell its T."""
    if solution.fitness is None:
        return "—"
    return f"{solution.fitness:.{digits}f} at T = {solution.evolution_duration:g}"


def solutions_table(library, selected: str | None = None) -> html.Table:
    """The library as a table: name, source, size, condition, fitness, provenance and links; the
    ``selected`` solution's row is marked (and scrolled into view)."""
    head = html.Thead(html.Tr([html.Th(h, className=c) for h, c in
                               (("name and id", None), ("source", None), ("genomes", "num"),
                                ("evolved under", None), ("fitness F on the 12 clock lights", "num"),
                                ("provenance", "provenance"), ("", None))]))
    rows = []
    for s in library.solutions():
        rows.append(html.Tr(className=f"source-{s.source}" + (" selected" if s.id == selected else ""),
                            **{"data-solution": s.id}, children=[
            html.Td([dcc.Link(s.name, href=f"/library?solution={s.id}", className="solution-link"),
                     html.Div(s.id, className="mono lib-id")]),
            html.Td(s.source),
            html.Td(str(s.members), className="num"),
            html.Td(s.condition_text(), className="cond"),
            html.Td(fitness_text(s), className="num"),
            html.Td(s.provenance, className="provenance"),
            html.Td(dcc.Link("explore ›" if s.condition else "explore (condition unknown) ›",
                             href=_explore_href(s), className="explore-link nowrap")),
        ]))
    if not rows:
        rows = [html.Tr(html.Td("No solutions yet: upload a genome or population file.", colSpan=8))]
    return html.Table([head, html.Tbody(rows)], className="table", id=ID.table_inner)


def _options(solutions):
    return [{"label": s.name if s.name == s.id else f"{s.name} ({s.id})", "value": s.id} for s in solutions]


def _problems(library):
    return message([f"Skipped a shipped file: {p}" for p in library.problems], "warning")


@safe_layout
def layout(**query):
    # the table is the layout's own, with the same solution marked: not built a second time
    return first_view(_layout(**query), {k: v for k, v in SHOWN.items() if k != "table"}, show_genome,
                      (ID.solution, ID.notice))


def _layout(**query):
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
        html.Div(id=ID.scrolled, hidden=True),
        dcc.Store(id=ID.notice),
        note,
        html.H2("Solutions"),
        html.Div(id=ID.problems, children=_problems(library)),
        html.Div(id=ID.table, className="table-box", children=solutions_table(library, chosen)),
        html.Div(className="upload-row", children=[
            # max_size -1: the server checks size and name, and says what is wrong
            dcc.Upload(id=ID.upload, className="upload", max_size=-1,
                       children=html.Div(["Drop a genome or population file (.json) here, or ",
                                          html.U("choose one")])),
            html.Div(id=ID.upload_message),
        ]),
        html.H2("Solution"),
        html.Div(className="viewer-controls", children=[
            dcc.Dropdown(id=ID.solution, options=_options(solutions),
                         value=chosen, clearable=False, className="viewer-dropdown"),
            html.Button("Download JSON", id=ID.download_button, className="button"),
            dcc.Download(id=ID.download),
            dcc.Link("Open in Explore ›", id=ID.explore_link, href="/explore",
                     className="button link-button"),
        ]),
        html.Div(id=ID.edit, className="lib-edit", hidden=True, children=[
            dcc.Input(id=ID.rename_name, type="text", value="", className="text-input lib-name-input",
                      maxLength=80, placeholder="a new name", debounce=False),
            html.Button("Rename", id=ID.rename, className="button"),
            # the browser asks first: a deletion removes the entry's file and cannot be undone
            dcc.ConfirmDialogProvider(
                id=ID.confirm_delete, message="Delete this solution from the library?",
                children=html.Button("Delete from the library", id=ID.delete, className="button lib-delete")),
            # a genome that came without its evolution condition gets one here (or a wrong one mended)
            html.Div(className="lib-condition", children=[
                html.Span("Evolved under", className="control-label"),
                dcc.Dropdown(id=ID.cond_interference, clearable=False, searchable=False, value="none",
                             className="lib-cond-kind", options=[{"label": k, "value": k}
                                                                 for k in INTERFERENCE_KINDS]),
                html.Label("λ", htmlFor=ID.cond_lam),
                dcc.Input(id=ID.cond_lam, type="number", value=0, step="any", className="number-input"),
                html.Label("T", htmlFor=ID.cond_duration),
                dcc.Input(id=ID.cond_duration, type="number", value=10, step="any", className="number-input"),
                html.Button("Set the condition", id=ID.set_condition, className="button"),
            ]),
        ]),
        html.Div(id=ID.message),
        html.Div(className="viewer", children=[
            html.Div(id=ID.details, className="details"),
            dcc.Graph(id=ID.genome, className="genome-graph", config=graph_config(),
                      figure={"layout": {"xaxis": {"visible": False}, "yaxis": {"visible": False}}}),
        ]),
    ])


def solution_details(solution) -> html.Dl:
    """What the page says about a solution (its condition or that none is recorded, its F named)."""
    if solution.condition:
        condition = solution.condition_text()
    else:
        condition = ("not recorded: Explore opens it with no interference and λ = 0; set the condition it "
                     "was evolved under there")
    fitness = ("unknown" if solution.fitness is None else
               f"{solution.fitness:.4f}, the mean on {F_LIGHTS} at T = {solution.evolution_duration:g}")
    size = "1 genome" if solution.members == 1 else f"a population of {solution.members} (member 0 shown)"
    return html.Dl([
        html.Dt("name"), html.Dd(solution.name),
        html.Dt("source"), html.Dd(solution.source),
        html.Dt("holds"), html.Dd(size),
        html.Dt("evolved under"), html.Dd(condition, className="" if solution.condition else "unknown"),
        html.Dt("fitness F"), html.Dd(fitness),
        html.Dt("provenance"), html.Dd(solution.provenance or "—"),
    ])


def _download_label(solution) -> str:
    if solution.kind == "population":
        return f"Download the population ({solution.members} genomes)"
    return "Download the genome"


SHOWN = outputs(figure=(ID.genome, "figure"), details=(ID.details, "children"),
                explore_href=(ID.explore_link, "href"), message=(ID.message, "children", True),
                query=URL.output(), table=(ID.table, "children", True),
                download_label=(ID.download_button, "children"), edit_hidden=(ID.edit, "hidden"),
                rename_value=(ID.rename_name, "value"), notice=(ID.notice, "data", True),
                confirm=(ID.confirm_delete, "message"), cond_interference=(ID.cond_interference, "value"),
                cond_lam=(ID.cond_lam, "value"), cond_duration=(ID.cond_duration, "value"))


@callback(output=SHOWN, inputs=[Input(ID.solution, "value")], state=[State(ID.notice, "data")],
          prevent_initial_call=True)
def show_genome(solution_id, notice=None):
    """A solution -> its weights heatmap, τ and β, its details, its row marked, and (for a user
    solution) the rename and delete controls. ``notice`` is what a deletion that picked this
    solution has to say (shown once)."""
    note = message(notice["text"], "info") if notice and notice.get("for") == solution_id else None
    try:
        library = default_library()
        solution = library.get(solution_id)
        genome = library.genome(solution)
        return {"figure": figures.genome_figure(genome), "details": solution_details(solution),
                "explore_href": _explore_href(solution), "message": note,
                "query": query_string({"solution": solution.id}),
                "table": solutions_table(library, solution.id),
                "download_label": _download_label(solution),
                "edit_hidden": solution.source == "shipped", "rename_value": solution.name, "notice": None,
                "confirm": _delete_question(solution), **_condition_values(solution)}
    except Exception as exc:
        return {"figure": no_update, "details": None, "explore_href": no_update,
                "message": message(problem_text(exc)), "query": no_update, "table": no_update,
                "download_label": no_update, "edit_hidden": True, "rename_value": no_update, "notice": None,
                "confirm": no_update, "cond_interference": no_update, "cond_lam": no_update,
                "cond_duration": no_update}


def _condition_values(solution) -> dict:
    """The condition form's values: the solution's recorded condition, or none, λ 0, T 10."""
    c = solution.condition or {}
    kind = c.get("interference", "none")
    return {"cond_interference": kind if kind in INTERFERENCE_KINDS else "none", "cond_lam": c.get("lam", 0),
            "cond_duration": c.get("duration", DEFAULT_EVOLUTION_DURATION)}


def _delete_question(solution) -> str:
    """What the browser asks before a deletion (a plain-text dialog)."""
    size = "its genome" if solution.members == 1 else f"its {solution.members} genomes"
    return (f"Delete {solution.name} ({solution.id}) from the library? Its file and {size} are removed; "
            "this cannot be undone.")


# The selected row scrolled into view within the table's box (after the table is drawn).
clientside_callback(
    """function(table) {
        window.requestAnimationFrame(function () {
            var box = document.getElementById('lib-table');
            var row = box && box.querySelector('tr.selected');
            if (!row) { return; }
            var head = box.querySelector('thead');
            var headHeight = head ? head.offsetHeight : 0;
            var top = row.getBoundingClientRect().top - box.getBoundingClientRect().top;
            if (top < headHeight || top + row.offsetHeight > box.clientHeight) {
                box.scrollTop += top - headHeight - 4;
            }
        });
        return window.dash_clientside.no_update;
    }""",
    Output(ID.scrolled, "children"),
    Input(ID.table, "children"),
)


def _solution_file(_n, solution_id):
    """The chosen solution as its file: a population whole, a genome as a genome file, named by its name."""
    name, text = default_library().export(solution_id)
    return dcc.send_string(text, name, type="application/json")


download_genome = download_callback(ID.download, ID.message, [Input(ID.download_button, "n_clicks")],
                                    [State(ID.solution, "value")], _solution_file)

CHANGED = outputs(table=(ID.table, "children", True), options=(ID.solution, "options"),
                  value=(ID.solution, "value"), message=(ID.upload_message, "children"),
                  contents=(ID.upload, "contents"))


@callback(output=CHANGED, inputs=[Input(ID.upload, "contents")], state=[State(ID.upload, "filename")],
          prevent_initial_call=True)
def upload(contents, filename):
    """A file dropped: checked and stored (or found: the same genomes are in the library already); the
    table and the picker show it, and it is picked (so its row is marked and scrolled into view).

    The upload's contents are emptied after, so the same file dropped again is seen again (and told
    it is in the library already) rather than ignored as unchanged."""
    if contents is None:
        return {**dict.fromkeys(CHANGED, no_update)}
    try:
        library = default_library()
        outcome = store_upload(library, contents, filename)
        return {"table": solutions_table(library, outcome.id), "options": _options(library.solutions()),
                "value": outcome.id, "message": upload_note(library, outcome, filename), "contents": None}
    except Exception as exc:
        return {"table": no_update, "options": no_update, "value": no_update,
                "message": message("Not stored: " + problem_text(exc)), "contents": None}


EDITED = outputs(table=(ID.table, "children", True), options=(ID.solution, "options", True),
                 value=(ID.solution, "value", True), message=(ID.message, "children", True),
                 details=(ID.details, "children", True), upload_message=(ID.upload_message, "children", True),
                 notice=(ID.notice, "data", True), confirm=(ID.confirm_delete, "message", True))


@callback(output=EDITED, inputs=[Input(ID.rename, "n_clicks"), Input(ID.rename_name, "n_submit")],
          state=[State(ID.solution, "value"), State(ID.rename_name, "value")], prevent_initial_call=True)
def rename(_n, _submit, solution_id, name):
    """The solution shown gets the name typed (user solutions only; a bad name is refused)."""
    try:
        library = default_library()
        solution = library.rename(solution_id, name)
        return {"table": solutions_table(library, solution.id), "options": _options(library.solutions()),
                "value": no_update, "message": message(f"Renamed {solution.id} to {solution.name}.", "info"),
                "details": solution_details(solution), "upload_message": None, "notice": no_update,
                "confirm": _delete_question(solution)}
    except Exception as exc:
        return {"table": no_update, "options": no_update, "value": no_update,
                "message": message("Not renamed: " + problem_text(exc)), "details": no_update,
                "upload_message": no_update, "notice": no_update, "confirm": no_update}


CONDITIONED = outputs(table=(ID.table, "children", True), message=(ID.message, "children", True),
                      details=(ID.details, "children", True), explore_href=(ID.explore_link, "href", True))


@callback(output=CONDITIONED, inputs=[Input(ID.set_condition, "n_clicks")],
          state=[State(ID.solution, "value"), State(ID.cond_interference, "value"),
                 State(ID.cond_lam, "value"), State(ID.cond_duration, "value")], prevent_initial_call=True)
def set_condition(_n, solution_id, interference, lam, duration):
    """The solution shown gets the condition it was evolved under (user solutions only; a bad value
    is refused): Explore and the analysis pages then open it in that condition, at its T."""
    try:
        library = default_library()
        # nothing typed is refused here; a number out of range by the condition's own check
        solution = library.set_condition(solution_id, interference, number("lam", lam),
                                         number("duration", duration))
        text = f"{solution.name} is now recorded as evolved under {solution.condition_text()}."
        return {"table": solutions_table(library, solution.id), "message": message(text, "info"),
                "details": solution_details(solution), "explore_href": _explore_href(solution)}
    except Exception as exc:
        return {"table": no_update, "message": message("Condition not set: " + problem_text(exc)),
                "details": no_update, "explore_href": no_update}


@callback(output=EDITED, inputs=[Input(ID.confirm_delete, "submit_n_clicks")],
          state=[State(ID.solution, "value")], prevent_initial_call=True)
def delete(_n, solution_id):
    """The solution shown leaves the library, once the browser's "OK" confirms it (its file is
    deleted; shipped ones cannot be)."""
    try:
        library = default_library()
        solution = library.get(solution_id)
        library.remove(solution_id)
        ids = [s.id for s in library.solutions()]
        chosen = "ancestor" if "ancestor" in ids else (ids[0] if ids else None)
        text = f"Deleted {solution.name} ({solution.id}) from the library."
        return {"table": solutions_table(library, chosen), "options": _options(library.solutions()),
                "value": chosen, "message": message(text, "info"), "details": no_update,
                "upload_message": None, "notice": {"for": chosen, "text": text}, "confirm": no_update}
    except Exception as exc:
        return {"table": no_update, "options": no_update, "value": no_update,
                "message": message("Not deleted: " + problem_text(exc)), "details": no_update,
                "upload_message": no_update, "notice": no_update, "confirm": no_update}
