"""Helpers shared by the pages: user-facing messages and small layout pieces."""

from __future__ import annotations

import base64
import contextlib
import functools
import logging
import os
import threading
from urllib.parse import urlencode

from dash import html

from selfcause.genomes.checks import GenomeFileError

log = logging.getLogger("selfcause.app")


GRAPH_CONFIG = {
    "displaylogo": False,
    "displayModeBar": "hover",  # shown while the pointer is over the figure
    "modeBarButtonsToRemove": ["select2d", "lasso2d", "autoScale2d", "toggleSpikelines",
                               "hoverClosestCartesian", "hoverCompareCartesian", "sendChartToCloud"],
    "toImageButtonOptions": {"format": "png", "scale": 2},
}
"""The one configuration of every figure in the app: a mode bar on hover with zoom, pan, reset and
the downloads. The camera saves a PNG (twice the screen's resolution); assets/figures.js adds the
SVG button beside it and names both files after the figure (selfcause-ID.png, selfcause-ID.svg).
No ``responsive``: dcc.Graph's own 'auto' already follows its box's width, and True would drop the
heights the pages give their figures' boxes in assets/style.css."""


def graph_config(**overrides) -> dict:
    """:data:`GRAPH_CONFIG` with some keys changed (``scrollZoom=False``, ``static=True``...).

    ``static=True``: a figure that does not move (no zoom, pan or hover), its mode bar keeping only
    the PNG and SVG downloads (plotly's ``staticPlot`` would hide the mode bar, and the downloads).
    """
    config = dict(GRAPH_CONFIG)
    if overrides.pop("static", False):
        config.update(scrollZoom=False, doubleClick=False, showAxisDragHandles=False,
                      modeBarButtons=[["toImage"]])
    config.update(overrides)
    return config


class ServerBusy(Exception):
    """Every slot for heavy work is taken: the user is asked to try again (nothing is queued)."""


USER_ERRORS = (ValueError, LookupError, GenomeFileError, OSError, ServerBusy)
"""Exceptions whose message is written for the user (one line naming the problem)."""

HEAVY_SLOTS = int(os.environ.get("SELFCAUSE_HEAVY_SLOTS") or 0) or max(2, os.cpu_count() or 1)
"""Heavy computations (simulating solutions for a view) in flight at once, in this app process.
A slot holds one view's runs (a few hundred MB at most: 8 solutions × 12 lights at T = 200), so
this bounds the app's memory however many requests arrive; the rest are told the server is busy."""
HEAVY_WAITING = int(os.environ.get("SELFCAUSE_HEAVY_WAITING") or 16)
"""Requests that may wait for a slot at once (one page, such as Paper figures, asks for 14 views
together); any more are turned away at once, so the line never grows past this."""
HEAVY_WAIT = 60.0
"""Seconds a waiting request waits for a slot before it is turned away."""
_HEAVY = threading.BoundedSemaphore(HEAVY_SLOTS)
_HEAVY_HELD = threading.local()
_WAITING = [0]
_WAITING_LOCK = threading.Lock()


@contextlib.contextmanager
def heavy_slot():
    """Hold one of :data:`HEAVY_SLOTS` slots for the with block, or raise ServerBusy.

    Re-entrant: inside a block that holds a slot, another one uses the same slot.
    """
    if getattr(_HEAVY_HELD, "depth", 0):
        _HEAVY_HELD.depth += 1
        try:
            yield
        finally:
            _HEAVY_HELD.depth -= 1
        return
    if not _HEAVY.acquire(blocking=False):
        with _WAITING_LOCK:
            full = _WAITING[0] >= HEAVY_WAITING
            if not full:
                _WAITING[0] += 1
        if full:
            raise ServerBusy("The server is busy computing other views; try again in a moment.")
        try:
            got = _HEAVY.acquire(timeout=HEAVY_WAIT)
        finally:
            with _WAITING_LOCK:
                _WAITING[0] -= 1
        if not got:
            raise ServerBusy("The server is busy computing other views; try again in a moment.")
    _HEAVY_HELD.depth = 1
    try:
        yield
    finally:
        _HEAVY_HELD.depth = 0
        _HEAVY.release()


def heavy_slot_if(needed: bool):
    """:func:`heavy_slot` if ``needed``, else a with block that holds nothing."""
    return heavy_slot() if needed else contextlib.nullcontext()


def checked_psi(text) -> str:
    """selfcause.model.psi.check inside a heavy slot: a new ψ's tabulation is heavy work (up to 8 × 2^25
    parts at points), so the URL parse and the forms that check one hold a slot for it."""
    from selfcause.model.psi import check

    with heavy_slot():
        return check(text)


def store_upload(library, contents, filename: str | None):
    """A dcc.Upload's file checked and stored in ``library`` (its outcome), inside a heavy slot:
    checking reads a file of up to the upload limit and tabulates the custom ψ its condition may
    name. The name and size are checked first (:func:`decode_upload`), without a slot."""
    data = decode_upload(contents, filename)
    with heavy_slot():
        return library.store_upload(data, filename or "<upload>")


def heavy(build):
    """Run ``build`` (a page's view builder) inside :func:`heavy_slot`."""

    @functools.wraps(build)
    def wrapper(*args, **kwargs):
        with heavy_slot():
            return build(*args, **kwargs)

    return wrapper


def problem_text(exc: BaseException) -> str:
    """A one-line message for the page: the user's mistake as such, anything else as an internal error."""
    if isinstance(exc, USER_ERRORS):
        return " ".join(str(exc).split()) or type(exc).__name__
    log.exception("internal error in a callback", exc_info=exc)
    return f"Internal error ({type(exc).__name__}: {' '.join(str(exc).split())[:200]}); see the server log."


def safe_layout(layout):
    """A page's layout function that shows a message instead of raising (a 500 in the browser)."""

    @functools.wraps(layout)
    def wrapper(**query):
        try:
            return layout(**query)
        except Exception as exc:  # the page must render something, whatever went wrong
            heading = "Busy" if isinstance(exc, ServerBusy) else "This page could not be shown"
            return html.Div([html.H2(heading), message(problem_text(exc))])

    return wrapper


def message(text: str | list[str] | None, kind: str = "error"):
    """A visible message box (``kind`` error, warning or info); nothing for no text."""
    if not text:
        return None
    lines = [text] if isinstance(text, str) else list(text)
    return html.Div([html.Div(line) for line in lines], className=f"message message-{kind}", role="alert")


def query_string(params: dict) -> str:
    """``?a=1&b=2`` from a dict, leaving out None values."""
    clean = {k: v for k, v in params.items() if v is not None and v != ""}
    return "?" + urlencode(clean, safe=",") if clean else ""


def first(query: dict, key: str):
    """The value of a query parameter Dash passed to a layout function (a str, or a list when repeated)."""
    value = query.get(key)
    if isinstance(value, (list, tuple)):
        return value[-1] if value else None
    return value


# A clientside callback body: put a query string into the address bar without reloading
# or re-rendering the page (replaceState fires no event that Dash's router listens to).
REPLACE_QUERY_JS = """
function(search) {
    if (typeof search === 'string' && window.location.search !== search) {
        window.history.replaceState(window.history.state, '', window.location.pathname + search);
    }
    return '';
}
"""


def decode_upload(contents, filename: str | None = None) -> bytes:
    """The bytes of a dcc.Upload ``contents`` data URL (``data:...;base64,...``).

    The file's name must end in .json and its size (known from the base64 text's length) be at
    most the library's upload limit: both are checked before anything is decoded.
    """
    from selfcause.library import MAX_UPLOAD_BYTES

    if filename is not None and not str(filename).lower().endswith(".json"):
        raise ValueError(f"upload: {filename} is not a .json file; upload a genome or population file")
    if not isinstance(contents, str) or "," not in contents:
        raise ValueError("upload: no file content received")
    size = (len(contents) - contents.index(",") - 1) * 3 // 4
    if size > MAX_UPLOAD_BYTES:
        raise ValueError(f"upload: file too large (about {size:,} bytes; the limit is {MAX_UPLOAD_BYTES:,})")
    try:
        return base64.b64decode(contents.split(",", 1)[1], validate=False)
    except ValueError:
        raise ValueError("upload: the file content could not be decoded") from None


def find_component(component, component_id):
    """The component with this id inside a layout tree, or None."""
    if getattr(component, "id", None) == component_id:
        return component
    children = getattr(component, "children", None)
    for child in children if isinstance(children, (list, tuple)) else [children]:
        if hasattr(child, "to_plotly_json"):
            found = find_component(child, component_id)
            if found is not None:
                return found
    return None


def default_values(layout, ids) -> list:
    """The ``value`` each of ``ids`` has in a page's layout tree (None where no component has the id):
    the values its callback gets on a first visit, for a page's ``warm_up()`` to compute that view."""
    return [getattr(find_component(layout, i), "value", None) for i in ids]
