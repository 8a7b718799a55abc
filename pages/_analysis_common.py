"""Pieces shared by the analysis pages (Rainclouds, Lesions, Probes, Paper figures).

Pure Python plus small Dash layout helpers: lesion ids in words and in URLs, the
"own or chosen" evolution condition of a solution, a cache of runs (through the
library's run cache), the analysis pages' frame and controls, HTML tables and
orbit chips (styled by assets/style.css). The number checks, query_take and
send_frame live in pages/_protocol.py and are re-exported here.
"""

from __future__ import annotations

import contextlib
import math

from dash import Input, Output, clientside_callback, dcc, html

from selfcause import figures
from selfcause.analysis.paper import ORBIT_LABELS, ORBIT_MEANINGS, orbit_rule
from selfcause.core.params import DT, INTERFERENCE_KINDS
from selfcause.library import (  # noqa: F401 (cached_trace re-exported)
    DEFAULT_EVOLUTION_DURATION,
    Library,
    Solution,
    cached_trace,
    clear_run_cache,
)
from selfcause.model.sim import LESIONS, Condition

from ._common import first, graph_config, message
from ._neurons import NEURON_OPTIONS
from ._protocol import num_text, number, query_take, send_frame  # noqa: F401 (re-exported)
from ._slider import SliderBox

OWN = "own"
"""The condition-control value meaning 'each solution in its own evolution condition'."""
DEFAULT_LAM = 0.5
"""λ of a chosen (not own) condition when the URL does not give one: the paper's value."""
PAPER_SOLUTIONS = ("ancestor", "control", "sigmoid", "squared", "sinusoidal")
"""The five solutions the paper compares (Figures 5 and 8), in its order."""
LOADING_OVERLAY = {"visibility": "visible", "opacity": 0.6}
"""While a recompute runs (over 300 ms) the old figure stays visible, dimmed, under a spinner."""

LESION_NAMES = {
    "interference-left": "no left interference",
    "interference-right": "no right interference",
    "environment-left": "left sensor blind to the light",
    "environment-right": "right sensor blind to the light",
}
"""How each lesion reads on the pages (sim.LESIONS gives the ids)."""
assert set(LESION_NAMES) == set(LESIONS)


# --- checked numbers --------------------------------------------------------------------------

def parse_lesions(value) -> frozenset:
    """Lesion ids from a list or from URL text ``interference-left,environment-right`` (``intact``: none)."""
    if value is None:
        return frozenset()
    items = str(value).split(",") if isinstance(value, str) else list(value)
    chosen = set()
    for item in items:
        item = str(item).strip()
        if not item or item in ("intact", "none"):
            continue
        if item not in LESIONS:
            raise ValueError(f"lesion: unknown {item[:40]!r}; choose from {', '.join(LESIONS)}")
        chosen.add(item)
    return frozenset(chosen)


def at_least_one_step(name: str, value: float) -> float:
    """``value``, a duration, if it lasts at least one step of the model (else a one-line ValueError)."""
    if value < DT:
        raise ValueError(f"{name}: {value:g} is shorter than one step ({DT:g})")
    return value


def check_lam(raw) -> float:
    """λ of a chosen function, 0..1."""
    return Condition(lam=number("lam", raw, 0.0, 1.0)).lam


def lesion_text(lesions) -> str:
    """``interference-left,interference-right`` in sim.LESIONS order (URL form), or ``intact``."""
    ordered = [lesion for lesion in LESIONS if lesion in lesions]
    return ",".join(ordered) if ordered else "intact"


def lesion_words(lesions) -> str:
    """``no left interference + no right interference``, or ``intact``."""
    ordered = [LESION_NAMES[lesion] for lesion in LESIONS if lesion in lesions]
    return " + ".join(ordered) if ordered else "intact"


# --- solutions and their conditions -----------------------------------------------------------

def solution_options(library: Library, current: str | None = None) -> list[dict]:
    """Every listed solution; plus ``current`` when it is a census run (those are opened, not listed)."""
    options = [{"label": s.name if s.source == "shipped" else f"{s.name} ({s.source})", "value": s.id}
               for s in library.solutions()]
    if current and current not in {o["value"] for o in options}:
        with contextlib.suppress(LookupError):
            options.append({"label": library.get(current).name, "value": current})
    return options


def pick_solution(library: Library, preferred: str) -> str | None:
    """``preferred`` if the library has it, else ``ancestor``, else its first solution, else None."""
    ids = [s.id for s in library.solutions()]
    for wanted in (preferred, "ancestor"):
        if wanted in ids:
            return wanted
    return ids[0] if ids else None


def solution_default(library: Library, query: dict, preferred: str) -> Solution | None:
    """The solution the URL names (if the library has it), else ``preferred`` (pick_solution), or None."""
    for sid in (first(query, "solution"), pick_solution(library, preferred)):
        if sid:
            try:
                return library.get(sid)
            except LookupError:
                continue
    return None


def own_duration(solution: Solution | None, lo: float = 0.0, hi: float = math.inf) -> float:
    """The solution's evolution T (its recorded condition's duration), kept within [lo, hi]."""
    duration = DEFAULT_EVOLUTION_DURATION if solution is None else solution.evolution_duration
    return float(min(max(duration, lo), hi))


def get_solution(library: Library, solution_id) -> Solution:
    if not solution_id:
        raise ValueError("solution: pick one (the library is empty: upload a genome file on Explore)")
    return library.get(solution_id)


def own_condition(solution: Solution) -> tuple[str, float]:
    """(interference, λ) the solution was evolved with; none and 0 when its file does not say."""
    c = solution.condition
    if not c:
        return "none", 0.0
    return c["interference"], float(c["lam"])


def own_psi(solution: Solution) -> str:
    """The ψ expression of a solution evolved with a custom interference, else ''."""
    return str((solution.condition or {}).get("psi") or "")


def check_interference(value) -> str:
    """``own``, one of the interference functions, or ``custom`` (its ψ is checked with the condition)."""
    if value in (OWN, "custom"):
        return str(value)
    Condition(interference=value)  # raises the one-line message
    return str(value)


def condition_for(solution: Solution, interference: str, lam, duration: float, **extra) -> Condition:
    """The checked condition a solution runs in: its own (interference == 'own') or the one chosen."""
    if interference == OWN:
        kind, weight = own_condition(solution)
        extra["psi"] = own_psi(solution)  # its own condition, a custom ψ included
    else:
        if lam is None or lam == "":
            raise ValueError("lam: enter a number between 0 and 1")
        kind, weight = check_interference(interference), lam
        if kind != "custom":
            extra.pop("psi", None)
    return Condition(interference=kind, lam=weight, duration=duration, **extra)


def condition_words(condition: Condition) -> str:
    return f"{condition.interference}, λ = {condition.lam:g}"


_LAM_SLIDERS: dict[str, SliderBox] = {}


def lam_slider(prefix: str) -> SliderBox:
    """The λ box ``{prefix}-lam`` (what the page's callback reads) and its slider ``{prefix}-lam-slider``.

    Made once per page, at the page's import (it registers its callbacks), before
    :func:`condition_controls` lays it out.
    """
    if prefix not in _LAM_SLIDERS:
        _LAM_SLIDERS[prefix] = SliderBox(f"{prefix}-lam", lo=0, hi=1, step=0.01,
                                         marks={0: "0", 0.5: "0.5", 1: "1"})
    return _LAM_SLIDERS[prefix]


def condition_controls(prefix: str, interference: str, lam: float, psi: str | None = None) -> list:
    """The "run in" dropdown (own, or a chosen function) and its λ slider, ids {prefix}-interference, -lam
    (the page made the slider at import with :func:`lam_slider`).

    With psi (a string), also a custom ψ(m): a "custom" choice and a text box {prefix}-psi.
    """
    kinds = INTERFERENCE_KINDS + (("custom",) if psi is not None else ())
    custom = [] if psi is None else [label("Your ψ(m) (for custom)", dcc.Input(
        id=f"{prefix}-psi", type="text", value=psi, debounce=True, className="text-input",
        placeholder="e.g. 0.5*(1 + tanh(20*(abs(m) - 0.3)))"))]
    return [
        label("Run each solution in", dcc.Dropdown(
            id=f"{prefix}-interference", clearable=False, searchable=False, value=interference,
            options=[{"label": "its own evolution condition", "value": OWN}]
                    + [{"label": figures.INTERFERENCE_NAMES[k], "value": k} for k in kinds])),
        *custom,
        label("λ (when a function is chosen)",
              _LAM_SLIDERS[prefix].components(lam, disabled=interference == OWN), hint="0 ≤ λ ≤ 1"),
    ]


# --- a cache of sim.trace runs ------------------------------------------------------------------

# Trace runs share the library's bounded run cache (selfcause.library.cached_trace).
clear_trace_cache = clear_run_cache


# --- layout pieces ----------------------------------------------------------------------------
# Styles are classes in assets/style.css (analysis-grid, pair, table-scroll, rule, orbit, ...).

def label(text, *children, hint=None, **kwargs):
    """A control with its label (and a hint under it), as on Explore."""
    return html.Div(className="control", **kwargs, children=[
        html.Label(text, className="control-label"), *children,
        html.Div(hint, className="hint") if hint else None,
    ])


def neuron_clamp_control(ids, neuron, clamp, clamp_from, hint):
    """The 'clamp a neuron's output' control (neuron, to its mean or 0, from t), as Explore and Lesions
    show it; ``ids`` is the page's Ids (``neuron``, ``clamp``, ``clamp_from``)."""
    return label("Clamp a neuron's output σ(y + β)", dcc.Dropdown(
        id=ids.neuron, options=NEURON_OPTIONS, clearable=False, searchable=False,
        value="none" if neuron is None else str(neuron)),
        dcc.RadioItems(id=ids.clamp, value=clamp, className="radio", inline=True,
                       options=[{"label": " to its mean ", "value": "mean"},
                                {"label": " to 0", "value": "0"}]),
        html.Div(["from t = ", dcc.Input(
            id=ids.clamp_from, type="number", value=clamp_from, step="any",
            debounce=True, className="number-input")]),
        hint=hint)


def analysis_layout(url, url_message_id: str, problems: list[str], controls: list, main: list):
    """An analysis page: its URL sync, the URL's warnings, the controls on the left, the main column."""
    return html.Div(className="analysis", children=[
        *url.components(),
        html.Div(id=url_message_id, children=message(problems, "warning")),
        html.Div(className="analysis-grid", children=[
            html.Aside(className="controls", children=controls),
            html.Section(className="analysis-main", children=main),
        ]),
    ])


def number_box(component_id: str, value, text: str):
    """A small number box with its label above it (a probe's onset, duration, amplitude)."""
    return html.Div(className="probe-number", children=[
        html.Label(text, htmlFor=component_id, className="hint"),
        dcc.Input(id=component_id, type="number", value=value, step="any", debounce=True,
                  className="number-input")])


def runs_page(url, ids, problems: list[str], state, controls: list, main: list, summary_id: str,
              psi: str | None = None):
    """A page of runs (Rainclouds, Lesions, Probes): :func:`analysis_layout` with the condition they
    run in (:func:`condition_controls`, ``psi`` as there) and the downloads under the controls, and
    the callback's message and the summary of what is shown (``summary_id``) above the main column."""
    condition = condition_controls(ids.prefix, state.interference, state.lam, psi=psi)
    head = [html.Div(id=ids.message), html.Div(id=summary_id, className="summary")]
    return analysis_layout(url, ids.url_message, problems, [*controls, *condition, downloads(ids.prefix)],
                           [*head, *main])


def solution_control(component_id: str, library: Library, value, text: str = "Solution", **kwargs):
    """The labelled dropdown of the library's solutions (one picked)."""
    return label(text, dcc.Dropdown(id=component_id, options=solution_options(library), value=value,
                                    clearable=False), **kwargs)


def downloads(prefix: str):
    """CSV and Parquet buttons (``{prefix}-download-csv``, ``-parquet``) and the dcc.Download."""
    return html.Div(className="downloads", children=[
        html.Span("Data:", className="control-label"),
        html.Button("CSV", id=f"{prefix}-download-csv", className="button"),
        html.Button("Parquet", id=f"{prefix}-download-parquet", className="button"),
        dcc.Download(id=f"{prefix}-download"),
    ])


def empty_figure() -> dict:
    return {"layout": {"xaxis": {"visible": False}, "yaxis": {"visible": False}}}


def graph(graph_id: str, height: int, **config):
    """A dcc.Graph ``height`` pixels tall under a dcc.Loading spinner, blank until its callback fills it.

    The spinner's box holds the height from the start: dcc.Graph draws nothing until its code has
    loaded, and the page below would move up and then down again (a graph drawn as the reader
    scrolls toward it, :class:`LazyGraph`, would be taken for near and drawn at once)."""
    return dcc.Loading(type="circle", delay_show=300, overlay_style=LOADING_OVERLAY,
                       parent_style={"minHeight": f"{height}px"},
                       children=dcc.Graph(id=graph_id, style={"height": f"{height}px"}, figure=empty_figure(),
                                          config=graph_config(**config)))


class LazyGraph:
    """A :func:`graph` whose figure waits in a dcc.Store until the reader scrolls near it: for a graph
    far below the first screen, which a first load then need not draw (assets/lazy_graphs.js marks
    it half a screen ahead, so it is drawn before it is scrolled to).

    Create it once at import (it registers the clientside callback that hands the figure over); put
    ``components()`` in the layout and send the figure to ``output()``.
    """

    def __init__(self, graph_id: str, height: int, **config):
        self.graph_id, self.height, self.config = graph_id, height, config
        self.figure_store, self.seen = f"{graph_id}-figure", f"{graph_id}-seen"
        clientside_callback(
            "function (figure, seen) { return seen && figure ? figure : window.dash_clientside.no_update; }",
            Output(graph_id, "figure"), Input(self.figure_store, "data"), Input(self.seen, "data"))

    def components(self) -> html.Div:
        return html.Div(className="lazy-graph", **{"data-lazy-seen": self.seen}, children=[
            dcc.Store(id=self.figure_store), dcc.Store(id=self.seen),
            graph(self.graph_id, self.height, **self.config)])

    def output(self) -> tuple:
        """The target for :func:`~pages._protocol.outputs`: ``name=lazy.output()``."""
        return (self.figure_store, "data")


def table(header: list, rows: list[list], class_name: str = "table", **kwargs) -> html.Table:
    """A plain table; cells that are numbers are right-aligned."""
    def cell(value):
        if isinstance(value, float):
            return html.Td(f"{value:.3f}", className="num")
        if isinstance(value, int):
            return html.Td(str(value), className="num")
        return html.Td(value)

    return html.Table([html.Thead(html.Tr([html.Th(h) for h in header])),
                       html.Tbody([html.Tr([cell(v) for v in row]) for row in rows])],
                      className=class_name, **kwargs)


def light_header(labels) -> list:
    """Column headers ``● 1`` .. ``● 12`` in each light's colour."""
    return [html.Span([html.Span("●", style={"color": figures.light_colour(h)}), f" {int(h)}"],
                      className="nowrap") for h in labels]


ORBIT_SHORT = {1: "T1", 2: "T2", 3: "B", 0: "–"}
"""Orbit classes in table cells (orbit_key() explains them)."""


def orbit_cell(code: int):
    code = int(code)
    return html.Span(ORBIT_SHORT[code], className=f"orbit orbit-{code}",
                     title=f"{ORBIT_LABELS[code]}: {ORBIT_MEANINGS[code]}")


def orbit_chips(labels, types, title: str):
    """Each light's number and orbit class as a wrapping row of chips, after a bold title."""
    chips = [html.Span([html.Span("●", style={"color": figures.light_colour(h)}), f" {int(h)} ",
                        orbit_cell(t)], className="orbit-chip")
             for h, t in zip(labels, types, strict=True)]
    return html.Div(className="orbit-chips", children=[html.Span(title, className="control-label"), *chips])


def orbit_key():
    """One line saying what T1, T2, B and – mean."""
    parts = []
    for code in (1, 2, 3, 0):
        parts += [html.Span(ORBIT_SHORT[code], className=f"orbit orbit-{code}"),
                  f" {ORBIT_LABELS[code]}: {ORBIT_MEANINGS[code]}", html.Br() if code != 0 else None]
    return html.Div(parts, className="key orbit-key")


def orbit_rule_box(open_: bool = False):
    """The orbit classification rule in words (from selfcause.analysis.paper, one source)."""
    return html.Details(className="rule", open=open_, children=[
        html.Summary("How orbit types are decided"),
        html.Ul([html.Li(line) for line in orbit_rule()]),
    ])
