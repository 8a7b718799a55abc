"""The one way to write a page: field specs, a state, named outputs, and the shared callbacks.

A page is four small pieces (pages/model.py is the example to copy):

* **ids**: one :class:`Ids` namespace, ``ID = Ids("mo", "lam", "s", ...)``, used by the layout and
  the callbacks alike (``ID.lam == "mo-lam"``).
* **state**: a :class:`PageState` subclass listing its :class:`Field` specs (URL key, parse,
  format, default); it gives ``from_query(query)`` (URL -> state and one message per refused
  value), ``from_controls(*values)`` (control values -> checked state, or a one-line ValueError)
  and ``to_query()`` (state -> ``?a=1&b=2``). Dash-free, so tests build it directly.
* **compute(state) -> view**: the library calls (pure Python).
* **render(view) -> {output name: value}**: the callback is declared with ``output=outputs(...)``
  (a dict of Outputs by name) so it returns a dict; a test reads ``out["figure"]``, never ``out[3]``.
  A page with figures draws its first view in its layout (:func:`first_view`, the callback declared
  with ``prevent_initial_call=True``), so that opening it asks the server once.

The URL sync (:class:`UrlSync`), the data downloads (:func:`download_callback`,
:func:`frame_download`) and the upload of a genome file (:func:`upload_callback`) are
factories every page shares, as are the number parsers and formatters below.
"""

from __future__ import annotations

import dataclasses
import math
from collections.abc import Callable
from dataclasses import dataclass
from typing import Any, ClassVar

import dash
from dash import Input, Output, State, callback, clientside_callback, dcc, html, no_update

from selfcause.core.checked import finite as checked_finite
from selfcause.library import default_library

from ._common import REPLACE_QUERY_JS, first, message, problem_text, query_string, store_upload

# --- numbers: parsed from a URL or a control, and spelled back ------------------------------------


def num_text(value) -> str | None:
    """A number as short URL text (``0.5``, ``50``), or None if it is not a finite number."""
    try:
        x = float(value)
    except (TypeError, ValueError):
        return None
    return f"{x:.6g}" if math.isfinite(x) else None


def finite(name: str, value) -> float:
    """``value`` as a finite float, else a one-line ValueError naming ``name``
    (selfcause.core.checked.finite)."""
    return checked_finite(name, value, clip=40)


def number(name: str, value, lo: float | None = None, hi: float | None = None, *,
           lo_open: bool = False) -> float:
    """A finite float within [lo, hi] (or (lo, hi] with lo_open), else a one-line ValueError.

    Nothing typed (None: a number box holding no number) is refused with the range it wants.
    """
    if value is None or value == "":
        raise ValueError(f"{name}: enter a number{range_words(lo, hi, lo_open)}")
    return checked_finite(name, value, lo, hi, lo_open=lo_open, clip=40)


def range_words(lo: float | None = None, hi: float | None = None, lo_open: bool = False) -> str:
    """`` between 0 and 1``, `` > 0 and <= 200``, `` >= 0`` (with its leading space), or ``""``."""
    if lo is not None and hi is not None:
        return f" > {lo:g} and <= {hi:g}" if lo_open else f" between {lo:g} and {hi:g}"
    if lo is not None:
        return f" > {lo:g}" if lo_open else f" >= {lo:g}"
    return f" <= {hi:g}" if hi is not None else ""


def safe_float(value, default: float) -> float:
    """``value`` as a finite float, or ``default`` if it is not one (never raises)."""
    try:
        x = float(value)
    except (TypeError, ValueError):
        return default
    return x if math.isfinite(x) else default


def whole(name: str, value, lo: int | None = None, hi: int | None = None) -> int:
    """A whole number (``3`` or ``3.0``) within [lo, hi] when given, else a one-line ValueError naming
    ``name`` and the range (``generations: must be a whole number from 1 to 1,000,000, got 0``)."""
    wanted = (f" from {lo:,} to {hi:,}" if lo is not None and hi is not None
              else f" >= {lo:,}" if lo is not None else f" <= {hi:,}" if hi is not None else "")
    if value is None or value == "" or isinstance(value, bool):
        raise ValueError(f"{name}: enter a whole number{wanted}")
    try:
        x = float(value)
    except (TypeError, ValueError):
        raise ValueError(f"{name}: must be a whole number{wanted}, got {str(value)[:40]!r}") from None
    if not math.isfinite(x) or x != int(x) or (lo is not None and x < lo) or (hi is not None and x > hi):
        raise ValueError(f"{name}: must be a whole number{wanted}, got {value}")
    return int(x)


# --- URL values, one check each -------------------------------------------------------------------


def query_take(query: dict, problems: list[str], key: str, parse, default):
    """``parse(value)`` of a URL parameter, or ``default`` (and a message in problems) if it is bad."""
    raw = first(query, key)
    if raw is None:
        return default
    try:
        return parse(raw)
    except (ValueError, LookupError) as exc:
        problems.append(f"URL {key}={str(raw)[:40]}: {exc}; using the default.")
        return default


def parse_query(query: dict, base, checks: dict) -> tuple:
    """(``base`` with each URL parameter in ``checks`` parsed by its check, one message per refused value).

    ``base`` is a frozen dataclass; ``checks`` maps a field (and URL key) to its check, in the order
    the messages are reported; a refused value keeps base's.
    """
    problems: list[str] = []
    values = {key: query_take(query, problems, key, check, getattr(base, key))
              for key, check in checks.items()}
    return dataclasses.replace(base, **values), problems


# --- field specs and the state built from them -----------------------------------------------------


@dataclass(frozen=True)
class Field:
    """One piece of a page's state: its URL key, how it is parsed and spelled, its default.

    ``parse(value)`` takes URL text or a control's value and returns the checked value, raising a
    one-line ValueError (or LookupError) naming the problem; ``format(value)`` spells it for the
    URL (None leaves it out). ``bounds`` (lo, hi), if given, must hold the parsed number (NaN never
    does); ``refused`` says what the URL message adds after a refused value.
    """

    name: str
    default: Any
    parse: Callable[[Any], Any] = str
    format: Callable[[Any], str | None] = str
    bounds: tuple[float, float] | None = None
    refused: str = "using the default"

    def check(self, value):
        value = self.parse(value)
        if self.bounds is not None and not self.bounds[0] <= value <= self.bounds[1]:
            raise ValueError(f"must be a number between {self.bounds[0]:g} and {self.bounds[1]:g}")
        return value


class PageState:
    """What a page's controls hold, as named fields (see :class:`Field`); immutable and comparable.

    A subclass lists ``FIELDS``; its instances have one attribute per field. Not a dataclass: Dash's
    page loader imports page modules outside ``sys.modules``, where a dataclass cannot be defined.
    """

    FIELDS: ClassVar[tuple[Field, ...]] = ()

    def __init__(self, *args, **values):
        """Values by name, or in ``FIELDS`` order; a field not given has its default."""
        if len(args) > len(self.FIELDS):
            raise TypeError(f"{type(self).__name__}: {len(self.FIELDS)} fields, got {len(args)} values")
        values = {**{f.name: v for f, v in zip(self.FIELDS, args, strict=False)}, **values}
        names = {f.name for f in self.FIELDS}
        unknown = set(values) - names
        if unknown:
            raise TypeError(f"{type(self).__name__}: no field {', '.join(sorted(unknown))}")
        for f in self.FIELDS:
            object.__setattr__(self, f.name, values.get(f.name, f.default))

    def __setattr__(self, name, value):
        raise AttributeError(f"{type(self).__name__} is immutable; use replace()")

    def values(self) -> dict:
        return {f.name: getattr(self, f.name) for f in self.FIELDS}

    def replace(self, **changes) -> PageState:
        return type(self)(**{**self.values(), **changes})

    def __eq__(self, other):
        return type(other) is type(self) and other.values() == self.values()

    def __hash__(self):
        return hash((type(self), tuple(self.values().values())))

    def __repr__(self):
        return f"{type(self).__name__}({', '.join(f'{k}={v!r}' for k, v in self.values().items())})"

    @classmethod
    def from_query(cls, query: dict) -> tuple[PageState, list[str]]:
        """The state a URL asks for, and one message per value refused (that field keeps its default)."""
        values, problems = {}, []
        for f in cls.FIELDS:
            raw = first(query, f.name)
            if raw is None:
                continue
            try:
                values[f.name] = f.check(raw)
            except (ValueError, LookupError) as exc:
                problems.append(f"URL {f.name}={str(raw)[:30]}: {exc}; {f.refused}.")
        return cls(**values), problems

    @classmethod
    def from_controls(cls, *values) -> PageState:
        """A checked state from the controls' values, in ``FIELDS`` order (a one-line ValueError if bad)."""
        return cls(**{f.name: f.check(v) for f, v in zip(cls.FIELDS, values, strict=True)})

    def to_query(self) -> str:
        """``?key=text&...`` of every field (fields whose text is None or empty are left out)."""
        return query_string({f.name: f.format(getattr(self, f.name)) for f in self.FIELDS})


# --- ids and named outputs ---------------------------------------------------------------------------


class Ids:
    """A page's element ids in one place: ``Ids("mo", "lam", "psi")`` has ``.lam == "mo-lam"``.

    Names spell ids with ``_`` for ``-`` (``query_sink`` is ``mo-query-sink``).
    """

    def __init__(self, prefix: str, *names: str):
        self.prefix = prefix
        for name in names:
            setattr(self, name, f"{prefix}-{name.replace('_', '-')}")

    def __getattr__(self, name: str) -> str:  # a name not listed: raise, don't invent an id
        raise AttributeError(f"page {self.prefix!r} has no id {name!r}")


def outputs(**targets: tuple) -> dict:
    """``dict(figure=(id, "figure"), ...)`` -> a dict of Outputs for ``@callback(output=...)``.

    A target may carry a third item, True, for ``allow_duplicate``. The callback returns a dict
    with the same keys (``no_update`` for those it leaves alone).
    """
    return {name: Output(t[0], t[1], allow_duplicate=bool(t[2:] and t[2])) for name, t in targets.items()}


def prefill(tree, targets: dict, values: dict):
    """``tree`` (a page's layout) with each output of ``targets`` (Outputs, or (id, prop) pairs) set to
    its value in ``values``, a callback's answer (no_update leaves the layout's); returns ``tree``."""
    from ._common import find_component

    for name, target in targets.items():
        value = values.get(name, no_update)
        if value is no_update:
            continue
        component_id, prop = ((target.component_id, target.component_property) if isinstance(target, Output)
                              else target[:2])
        component = find_component(tree, component_id)
        if component is None:
            raise LookupError(f"prefill: no component {component_id!r} in the layout")
        setattr(component, prop, value)
    return tree


def first_view(tree, targets: dict, update: Callable, ids) -> Any:
    """A page's layout ``tree`` with its first view drawn in: ``update`` (the page's callback, declared
    with ``prevent_initial_call=True``) called with the values the controls ``ids`` have in the tree,
    and its answer put where its ``targets`` go.

    The browser then draws the figures as soon as plotly.js is ready, from the answer that brought the
    page, instead of asking for them once the page is on screen: a first load or a switch to a page
    makes one request to the server, not two, and the server computes while the browser loads its
    code. The state the URL asked for is what the controls hold, so the view is the URL's.
    """
    from ._common import default_values

    return prefill(tree, targets, update(*default_values(tree, ids)))


def unchanged(names, **values) -> dict:
    """``{name: no_update}`` for every name, except those given."""
    return {**dict.fromkeys(names, no_update), **values}


# --- URL sync: Store + hidden sink + clientside replaceState -------------------------------------------


class UrlSync:
    """The page's address bar follows its controls: a callback writes ``?query`` to ``{prefix}-query``,
    and a clientside callback puts it in the address bar (history.replaceState: no reload).

    Create it once at import (it registers the clientside callback); put ``components()`` in the layout.
    """

    def __init__(self, prefix: str):
        self.store, self.sink = f"{prefix}-query", f"{prefix}-query-sink"
        clientside_callback(REPLACE_QUERY_JS, Output(self.sink, "children"), Input(self.store, "data"))

    def components(self, query: str | None = None) -> list:
        """The store and the sink; ``query``, the state the layout shows, goes into the address bar
        at once (a page whose first callback does not run writes what it shows: a URL value it
        refused is replaced by the one shown)."""
        return [dcc.Store(id=self.store, data=query), html.Div(id=self.sink, hidden=True)]

    def output(self, allow_duplicate: bool = False) -> tuple:
        """The target for :func:`outputs`: ``query=url.output()``."""
        return (self.store, "data", allow_duplicate)


# --- downloads -----------------------------------------------------------------------------------------


def send_frame(frame, name: str, parquet: bool):
    """dcc.send_data_frame of a DataFrame as ``name.csv`` or ``name.parquet``."""
    if parquet:
        return dcc.send_data_frame(frame.to_parquet, name + ".parquet", index=False)
    # floats as their shortest repr that reads back exactly (every digit the data has, none more)
    return dcc.send_data_frame(frame.to_csv, name + ".csv", index=False)


def download_callback(download, message_target, inputs: list, states: list, make: Callable,
                      done=no_update):
    """Register a download: ``inputs`` (buttons) clicked -> ``make(*button values, *state values)``.

    ``make`` returns the dcc.Download data; a problem shows as a message in ``message_target``
    (an id, or an Output for pattern-matching ids), which gets ``done`` on success. Returns the
    callback function (tests call it directly).
    """
    target = message_target if isinstance(message_target, Output) else Output(
        message_target, "children", allow_duplicate=True)
    download = download if isinstance(download, Output) else Output(download, "data")

    @callback(download, target, *inputs, *states, prevent_initial_call=True)
    def send(*values):
        try:
            return make(*values), done
        except Exception as exc:
            return no_update, message(problem_text(exc))

    send.__doc__ = make.__doc__
    return send


def frame_download(prefix: str, states: list, make_frame: Callable):
    """CSV and Parquet buttons ``{prefix}-download-csv``, ``-parquet`` -> ``{prefix}-download``.

    ``make_frame(*state values)`` returns (DataFrame, file name without extension); a problem shows
    in ``{prefix}-message``. The callback's arguments: the two buttons' clicks, then the states.
    """
    def make(_csv, _parquet, *values):
        frame, name = make_frame(*values)
        return send_frame(frame, name, dash.ctx.triggered_id == f"{prefix}-download-parquet")

    make.__doc__ = make_frame.__doc__
    return download_callback(f"{prefix}-download", f"{prefix}-message",
                             [Input(f"{prefix}-download-csv", "n_clicks"),
                              Input(f"{prefix}-download-parquet", "n_clicks")], states, make)


# --- the upload of a genome or population file --------------------------------------------------------


def upload_note(library, outcome, filename: str | None):
    """What storing an upload did, in one message: stored (its size, name and id) or already there."""
    solution = library.get(outcome.id)
    if outcome.added:
        size = "1 genome" if solution.members == 1 else f"{solution.members} genomes"
        return message(f"Stored {filename} ({size}, named {solution.name}) as {solution.id}.", "info")
    return message(f"{filename} is already in the library as {solution.name} "
                   f"({solution.source}, {solution.id}); nothing stored.", "warning")


def upload_callback(upload_id: str, targets: list, message_id: str, stored: Callable, refused: str = ""):
    """A dcc.Upload ``upload_id``: the file is checked, stored in the library (or found there: the
    same genomes), and ``stored(library, id, filename)`` gives the values of ``targets`` (Outputs);
    ``message_id`` says what happened (:func:`upload_note`).

    A refused file changes nothing but the message (``refused`` + the problem). The upload's
    contents are emptied after, so the same file dropped again is seen again. Returns the callback
    function: ``upload(contents, filename) -> (*targets' values, message, contents)``.
    """
    @callback(*targets, Output(message_id, "children"), Output(upload_id, "contents"),
              Input(upload_id, "contents"), State(upload_id, "filename"), prevent_initial_call=True)
    def upload(contents, filename):
        if contents is None:
            return (*(no_update,) * len(targets), no_update, no_update)
        try:
            library = default_library()
            outcome = store_upload(library, contents, filename)
            return (*stored(library, outcome.id, filename), upload_note(library, outcome, filename), None)
        except Exception as exc:
            return (*(no_update,) * len(targets), message(refused + problem_text(exc)), None)

    return upload
