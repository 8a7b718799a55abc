"""Paper figures: the paper's Figures 1-13, each reproduced live from the shipped solutions.

Every figure comes with a caption in our words (saying where the shipped
solutions differ from the paper), a link that opens the same view, its
parameters filled in, on the interactive page, and the data behind it (CSV). The figures are built lazily,
one callback each, as each comes near the screen (assets/paper_lazy.js).

URL query parameter: ``figure`` (1..13) scrolls to that figure.
"""

from __future__ import annotations

import dash
from dash import MATCH, Input, Output, State, callback, clientside_callback, dcc, html, no_update

from . import _analysis_paper as paper
from ._analysis_common import LOADING_OVERLAY
from ._common import first, graph_config, message, problem_text, safe_layout
from ._protocol import Ids, download_callback, send_frame

dash.register_page(__name__, path="/paper", name="Paper figures", title="selfcause: the paper's figures",
                   order=5)

# Every element id of the page, for its layout and its callbacks (ID.x is "pf-x").
ID = Ids("pf", "graph", "holder", "seen", "note", "download_csv", "download", "download_message")

INTRO = ("Garner & Egbert (2022) show 13 figures, all of them from the model: Figure 4 plots the "
         "interference functions from their equations; the other twelve show evolved solutions. Each is "
         "reproduced below, live, from the solutions shipped in data/populations (evolved again by this "
         "project's GA, so they are not the paper's genomes). Each caption says what matches and what does "
         "not; the link under it opens the same view on the interactive page, where every parameter can be "
         "changed.")
STATUS_CLASS = {"reproduced": "ok", "partly reproduced": "partly", "not reproduced": "no",
                "from the model's equations": "model"}
# Each kind of live figure has its height in assets/style.css (.paper-graph-PAGE-PART), as do the
# status colours (.status-ok, ...), the card and its grid of figures (.paper-figures-N).


DRAWN_AT_ONCE = 1
"""The figure whose graph comes in the layout: the first card is on the first screen of every window.
The page's first answer then brings it, and dcc.Graph's code and plotly.js start loading with it,
while the lazy parts near the screen are asked for."""


def _card(fig: paper.PaperFigure):
    parts = []
    for part in fig.parts:
        key = f"{fig.number}-{part}"
        graph, note = _drawn(key) if fig.number == DRAWN_AT_ONCE else (None, None)
        # assets/paper_lazy.js marks the others when near (and this one, if it could not be built here)
        lazy = {} if graph is not None else {"data-paper-part": key}
        parts.append(html.Div(className=f"paper-part paper-{part}", **lazy, children=[
            dcc.Store(id={"type": ID.seen, "index": key}),  # set by assets/paper_lazy.js when near the screen
            # the figure's place, its height kept, until draw() puts the graph in it: an empty graph
            # in each of the fourteen places cost plotly a draw apiece at load
            dcc.Loading(type="circle", delay_show=200, overlay_style=LOADING_OVERLAY, children=html.Div(
                id={"type": ID.holder, "index": key}, className=f"paper-graph-{fig.page}-{part}",
                children=graph)),
            html.Div(id={"type": ID.note, "index": key}, className="hint paper-note", children=note),
        ]))
    status = STATUS_CLASS[fig.status]
    return html.Article(id=f"figure-{fig.number}", className="paper-card", children=[
        html.Div(className="paper-text", children=[
            html.H2(f"Figure {fig.number}. {fig.title}"),
            html.Span(fig.status, className=f"status status-{status}"),
            html.P(fig.caption, className="paper-caption"),
            dcc.Link(f"Open on the {fig.page_name} page ›", href=fig.href, className="button cta paper-link",
                     id=f"pf-link-{fig.number}"),
            html.Div(className="downloads", children=[
                html.Span("Data:", className="control-label"),
                html.Button("CSV", id={"type": ID.download_csv, "index": fig.number}, className="button"),
                dcc.Download(id={"type": ID.download, "index": fig.number}),
                html.Span(id={"type": ID.download_message, "index": fig.number}),
            ]),
            html.Div(fig.href, className="hint mono paper-href"),
        ]),
        html.Div(className=f"paper-figures paper-figures-{len(fig.parts)}", children=parts),
    ])


@safe_layout
def layout(**query):
    wanted = first(query, "figure")
    note = None
    if wanted is not None and wanted not in {str(f.number) for f in paper.FIGURES}:
        note = message(f"URL figure={str(wanted)[:20]}: no such figure; the paper has 1 to 13.", "warning")
    contents = html.Nav(className="paper-contents", children=[
        html.A(f"{f.number}", href=f"#figure-{f.number}", title=f.title, className="paper-jump")
        for f in paper.FIGURES])
    return html.Div(className="paper", children=[
        note,
        html.H2("The paper's figures, reproduced live"),
        html.P(INTRO, className="paper-intro"),
        html.P(["These are the fittest of five runs per condition, as the paper shows them. What many runs "
                "find, by fixed rules, and which of the paper's claims they reproduce: ",
                dcc.Link("Strategies: the paper against the census ›", href="/strategies",
                         id="pf-strategies")],
               className="paper-intro"),
        html.Div(["Jump to figure ", contents], className="paper-nav"),
        *(_card(f) for f in paper.FIGURES),
    ])


@callback(
    Output({"type": ID.holder, "index": MATCH}, "children"),
    Output({"type": ID.note, "index": MATCH}, "children"),
    Input({"type": ID.seen, "index": MATCH}, "data"),
    State({"type": ID.holder, "index": MATCH}, "id"),
    prevent_initial_call=True,
)
def draw(_seen, component_id):
    """Build one paper figure (one part of it) once it comes near the screen (assets/paper_lazy.js):
    the first screen's figures first, the others as the reader scrolls. Returns its graph."""
    graph, note = _drawn(str(component_id["index"]))
    return no_update if graph is None else graph, note


def _drawn(key: str) -> tuple:
    """(the graph, its live note) of part ``key`` ("N-PART"), or (None, the message saying why not)."""
    try:
        number, part = key.split("-", 1)
        fig, note = paper.build_part(int(number), part)
        page = paper.BY_NUMBER[int(number)].page
        graph = dcc.Graph(id={"type": ID.graph, "index": key}, figure=fig, config=graph_config(),
                          className=f"paper-graph paper-graph-{page}-{part}")
        return graph, note
    except Exception as exc:
        return None, message(problem_text(exc))


def warm_up() -> None:
    """The figure the layout brings (DRAWN_AT_ONCE), its run simulated before the app serves
    (app.warm_pages)."""
    for part in paper.BY_NUMBER[DRAWN_AT_ONCE].parts:
        paper.build_part(DRAWN_AT_ONCE, part)


def _figure_data(_clicks, component_id):
    """The data behind one paper figure, as its interactive page would download it (CSV)."""
    number = int(component_id["index"])
    return send_frame(paper.data_frame(number), f"selfcause-paper-figure-{number}", False)


download = download_callback(
    Output({"type": ID.download, "index": MATCH}, "data"),
    Output({"type": ID.download_message, "index": MATCH}, "children"),
    [Input({"type": ID.download_csv, "index": MATCH}, "n_clicks")],
    [State({"type": ID.download_csv, "index": MATCH}, "id")], _figure_data, done=None)


# Scroll to ?figure=N once the page is there (a plain #figure-N anchor works too).
clientside_callback(
    """
    function(id) {
        const n = new URLSearchParams(window.location.search).get('figure');
        const el = n && document.getElementById('figure-' + n);
        if (el) { setTimeout(() => el.scrollIntoView(), 50); }
        return window.dash_clientside.no_update;
    }
    """,
    Output("figure-1", "className"),
    Input("figure-1", "id"),
)
