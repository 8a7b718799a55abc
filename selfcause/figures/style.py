"""What every figure shares: colours, the font, axis styling, decimation, and the one Figure builder.

Colours: :data:`LIGHT_COLOURS` gives light h of the clock (and light h of any
other set) the same colour in every figure.
"""

from __future__ import annotations

import base64
import math

import numpy as np
import plotly.graph_objects as go

LIGHT_COLOURS = (
    "#1f77b4",  # 1 blue
    "#ff7f0e",  # 2 orange
    "#2ca02c",  # 3 green
    "#d62728",  # 4 red
    "#9467bd",  # 5 purple
    "#8c564b",  # 6 brown
    "#e377c2",  # 7 pink
    "#17becf",  # 8 cyan
    "#bcbd22",  # 9 olive
    "#7f7f7f",  # 10 grey
    "#393b79",  # 11 navy
    "#000000",  # 12 black
)
"""One colour per light label 1..12 (label h gets ``LIGHT_COLOURS[h - 1]``)."""

SENSOR_COLOURS = {"env": "#1f77b4", "psi": "#ff7f0e", "input": "#000000"}
MOTOR_COLOURS = {"left": "#9467bd", "right": "#2ca02c", "net": "#888888"}
FONT = {"size": 16, "family": "Arial, Helvetica, sans-serif", "color": "#111111"}
_GRID = "#dddddd"
NO_TEMPLATE: dict = {}
"""A figure's ``layout.template``: none, the look is set here property by property. Not a template's name:
plotly.js knows no names (it showed such figures without one), and a name in a figure built
unvalidated stays a string that plotly.py then fails on when the figure is printed, saved or shown."""


def without_template(fig: go.Figure) -> go.Figure:
    """``fig`` (a validated Figure: make_subplots', go.Figure()'s) with no ``layout.template``, drawn as
    set property by property. Not ``template={}``: on a validated Figure that merges into plotly's default
    template, whose axes have automargin on, which makes plotly.js draw a figure twice."""
    fig.layout.template = None
    return fig


_VALIDATE = False
"""Check every property against plotly's schema when building (slow; the tests switch it on)."""


class PlainArray:
    """An array a figure dict sends as a JSON list of numbers, not as a typed array (see
    :func:`_figure`). plotly.js decodes a typed array anew at every redraw, so it always finds the
    data changed and redraws everything; a list keeps its identity in the page across a Patch of the
    figure, so a Patch that only restyles (Explore's focused light) redraws no line: about 10 ms
    instead of 30-40. Rounded to ``decimals`` so the JSON stays short."""

    __slots__ = ("values",)

    def __init__(self, values, decimals: int):
        self.values = np.round(np.asarray(values, dtype=np.float64), decimals)
        self.values.flags.writeable = False  # figures of the same run share it (memo.derived)


def _figure(traces: list[dict], layout: dict, as_dict: bool = False) -> go.Figure | dict:
    """The Figure of these traces and layout; or, ``as_dict``, the dict plotly.js draws (what the
    Figure's JSON says, arrays as base64 typed arrays, a :class:`PlainArray` as a list), built
    without the Figure, which costs a page that redraws at every change about a third of its time
    on the server (copying every property twice on the way to JSON).

    The layout has no template unless it names one (:data:`NO_TEMPLATE`): plotly.py would otherwise add
    its default, whose axes have automargin on, which makes plotly.js draw a figure twice."""
    layout = {"template": NO_TEMPLATE, **layout}
    if _VALIDATE or not as_dict:
        figure = go.Figure(data=_unwrapped(traces), layout=_unwrapped(layout), _validate=_VALIDATE)
        if not as_dict:
            return figure
    return {"data": [_typed_arrays(t) for t in traces], "layout": _typed_arrays(layout)}


def _unwrapped(value):
    """``value`` with every :class:`PlainArray` in it as its NumPy array."""
    if isinstance(value, dict):
        return {k: _unwrapped(v) for k, v in value.items()}
    if isinstance(value, list | tuple):
        return [_unwrapped(v) for v in value]
    return value.values if isinstance(value, PlainArray) else value


_TYPED = {"float32": "f4", "float64": "f8", "int8": "i1", "int16": "i2", "int32": "i4", "uint8": "u1",
          "uint16": "u2", "uint32": "u4"}
"""NumPy dtypes plotly.js reads as typed arrays ({"dtype", "bdata"[, "shape"]}), by their codes."""


def _typed_arrays(value):
    """``value`` with every NumPy array in it (in dicts and lists, at any depth) as a plotly.js typed
    array, or a list if its dtype has none; a :class:`PlainArray` as its NumPy array (a list in the
    JSON); other values as they are."""
    if isinstance(value, dict):
        return {k: _typed_arrays(v) for k, v in value.items()}
    if isinstance(value, list | tuple):
        return [_typed_arrays(v) for v in value]
    if isinstance(value, PlainArray):  # NumPy: Dash's JSON encoder writes it as a list
        return value.values
    if isinstance(value, np.ndarray):
        code = _TYPED.get(str(value.dtype))
        if code is None or value.size == 0:
            return value.tolist()
        spec = {"dtype": code, "bdata": base64.b64encode(np.ascontiguousarray(value)).decode("ascii")}
        if value.ndim > 1:
            spec["shape"] = ", ".join(str(n) for n in value.shape)
        return spec
    if isinstance(value, np.generic):
        return value.item()
    return value


def _f32(values) -> np.ndarray:
    """Plot data as float32: half the bytes to the browser, far more precision than a screen shows."""
    return np.asarray(values, dtype=np.float32)


def light_colour(label: int) -> str:
    """The colour of light ``label`` (1-based; labels above 12 wrap round)."""
    return LIGHT_COLOURS[(int(label) - 1) % len(LIGHT_COLOURS)]


def neuron_label(i: int) -> str:
    """The paper's name (1..10) and role of neuron ``i`` (0..9 in code)."""
    roles = {0: " L in", 1: " R in", 8: " L motor", 9: " R motor"}
    return f"{i + 1}{roles.get(i, '')}"


def decimation(n_samples: int, max_points: int, last: bool = True) -> np.ndarray:
    """Indices of at most about ``max_points`` evenly spaced samples, the first included, and the
    last too (``last``, which breaks the even spacing at the end)."""
    step = max(1, math.ceil(n_samples / max(1, max_points)))
    index = np.arange(0, n_samples, step)
    if last and index[-1] != n_samples - 1:
        index = np.append(index, n_samples - 1)
    return index


def log_ticks(values, max_ticks: int = 7) -> dict:
    """``tickvals`` and ``ticktext`` of a log axis over ``values``: 1-2-5 per decade, else 1-3, else the
    powers of ten (every second, third... if still too many), the first that puts at most ``max_ticks``
    within the values' range, each written out (``0.3``, ``100``). Plotly's own log labels add small
    2s and 5s without their magnitude, which crowd and cannot be read on a projector."""
    data = np.asarray([v for v in np.ravel(np.asarray(values, dtype=float)) if np.isfinite(v) and v > 0])
    if data.size == 0:
        return {}
    lo, hi = float(data.min()), float(data.max())
    decades = range(math.floor(math.log10(lo)), math.ceil(math.log10(hi)) + 1)
    for mantissas in ((1, 2, 5), (1, 3), (1,)):
        ticks = [m * 10.0 ** e for e in decades for m in mantissas if lo <= m * 10.0 ** e <= hi]
        if len(ticks) <= max_ticks:
            break
    else:
        every = math.ceil(len(ticks) / max_ticks)
        ticks = ticks[::every]
    if len(ticks) < 2:  # a narrow range: its two ends, rounded to two digits
        ticks = sorted({float(f"{lo:.2g}"), float(f"{hi:.2g}")} | set(ticks))
    ticks = [float(f"{t:.6g}") for t in ticks]
    return {"tickvals": ticks, "ticktext": [f"{t:g}" for t in ticks]}


def _axis(title: str, **extra) -> dict:
    return {"title": {"text": title, "font": FONT}, "tickfont": {"size": 14}, "gridcolor": _GRID,
            "zerolinecolor": "#bbbbbb", "showline": True, "linecolor": "#444444", "mirror": True, **extra}
