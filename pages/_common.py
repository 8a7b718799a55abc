"""Helpers shared by the pages: user-facing messages and small layout pieces."""

from __future__ import annotations

import base64
import functools
import logging
from urllib.parse import urlencode

from dash import html

from selfcause.genome import GenomeFileError

log = logging.getLogger("selfcause.app")

USER_ERRORS = (ValueError, LookupError, GenomeFileError, OSError)
"""Exceptions whose message is written for the user (one line naming the problem)."""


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
            return html.Div([html.H2("This page could not be shown"), message(problem_text(exc))])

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


def decode_upload(contents) -> bytes:
    """The bytes of a dcc.Upload ``contents`` data URL (``data:...;base64,...``)."""
    if not isinstance(contents, str) or "," not in contents:
        raise ValueError("upload: no file content received")
    try:
        return base64.b64decode(contents.split(",", 1)[1], validate=False)
    except ValueError:
        raise ValueError("upload: the file content could not be decoded") from None
