"""The lesson: the paper's story in steps a teacher can give (``/lesson/N``; ← and → step).

URL: ``/lesson/N`` is step N (``/lesson`` is step 1); ``?present=1`` is the presenter mode (large type,
one screen per step at 1280×720 and 1920×1080). Each step shows a few sentences, a guess to make
before revealing the answer, a live figure (drawn after the page has loaded, so a step opens at once)
and a link to the full page in the same state. The steps and their numbers are
:mod:`selfcause.lesson.steps`'s, computed from the shipped solutions, census and study.
"""

from __future__ import annotations

import dash
from dash import Input, Output, callback, dcc, html

from selfcause.lesson.steps import build_step, step_count

from ._analysis_common import LOADING_OVERLAY, empty_figure
from ._common import first, graph_config, heavy_slot, message, problem_text, safe_layout
from ._protocol import Ids

dash.register_page(__name__, path="/lesson", path_template="/lesson/<step>", name="Lesson",
                   title="selfcause: a lesson", order=0.5)

# Every element id of the page, for its layout and its callbacks (ID.x is "ls-x").
ID = Ids("ls", "graph", "step", "prev", "next", "present", "message")


def step_href(number: int, present: bool) -> str:
    return f"/lesson/{number}" + ("?present=1" if present else "")


def parse_step(raw) -> int:
    """The step a URL names (1..N), a one-line ValueError for anything else."""
    if raw in (None, ""):
        return 1
    text = str(raw).strip()
    if not text.isdigit() or not 1 <= int(text) <= step_count():
        raise ValueError(f"step: expected 1..{step_count()}, got {text[:20]!r}")
    return int(text)


def _dots(current: int, present: bool):
    return html.Nav(className="lesson-dots", **{"aria-label": "steps"}, children=[
        dcc.Link(str(n), href=step_href(n, present), title=f"step {n}",
                 className="lesson-dot" + (" current" if n == current else ""))
        for n in range(1, step_count() + 1)])


@safe_layout
def layout(step=None, **query):
    present = first(query, "present") in ("1", "true", "yes")
    problems = []
    try:
        number = parse_step(step)
    except ValueError as exc:
        number, problems = 1, [f"URL: {exc}; showing step 1."]
    with heavy_slot():
        s = build_step(number)
    last = step_count()
    return html.Div(className="lesson" + (" present" if present else ""), children=[
        dcc.Store(id=ID.step, data=number),
        html.Div(id=ID.message, children=message(problems, "warning")),
        html.Div(className="lesson-bar", children=[
            dcc.Link("← back", id=ID.prev, href=step_href(max(1, number - 1), present),
                     className="button lesson-nav" + (" disabled" if number == 1 else "")),
            html.Span(f"Step {number} of {last}", className="lesson-count"),
            dcc.Link("next →", id=ID.next, href=step_href(min(last, number + 1), present),
                     className="button lesson-nav" + (" disabled" if number == last else "")),
            _dots(number, present),
            dcc.Link("leave presenter mode" if present else "presenter mode", id=ID.present,
                     href=step_href(number, not present), className="lesson-mode"),
        ]),
        html.Div(className="lesson-body", children=[
            html.Div(className="lesson-text", children=[
                html.H2(s.title),
                *[html.P(p) for p in s.text],
                html.Details(className="lesson-guess", children=[
                    html.Summary([html.Strong("Guess first: "), s.question, html.Span(" (click to reveal)",
                                                                                    className="hint")]),
                    *[html.P(a) for a in s.answer],
                ]),
                dcc.Link(f"Open this on {s.link} ›", href=s.href, className="button cta lesson-open",
                         id="ls-open"),
            ]),
            dcc.Loading(type="circle", delay_show=200, overlay_style=LOADING_OVERLAY, children=dcc.Graph(
                id=ID.graph, className="lesson-graph", figure=empty_figure(), config=graph_config(),
                style={"--figure-height": f"{s.height}px"} if s.height else None)),
        ]),
    ])


@callback(Output(ID.graph, "figure"), Output(ID.message, "children", allow_duplicate=True),
          Input(ID.step, "data"), prevent_initial_call="initial_duplicate")
def draw(number):
    """The step's figure, after the page has loaded (built once per process)."""
    try:
        with heavy_slot():
            return build_step(int(number)).figure, dash.no_update
    except Exception as exc:
        return dash.no_update, message(problem_text(exc))
