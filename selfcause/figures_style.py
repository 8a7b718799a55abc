"""What every figure shares: colours, the font, axis styling, decimation, and the one Figure builder.

Colours: :data:`LIGHT_COLOURS` gives light h of the clock (and light h of any
other set) the same colour in every figure.
"""

from __future__ import annotations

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
_VALIDATE = False
"""Check every property against plotly's schema when building (slow; the tests switch it on)."""


def _figure(traces: list[dict], layout: dict) -> go.Figure:
    return go.Figure(data=traces, layout=layout, _validate=_VALIDATE)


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


def decimation(n_samples: int, max_points: int) -> np.ndarray:
    """Indices of at most about ``max_points`` evenly spaced samples, first and last included."""
    step = max(1, math.ceil(n_samples / max(1, max_points)))
    index = np.arange(0, n_samples, step)
    if index[-1] != n_samples - 1:
        index = np.append(index, n_samples - 1)
    return index


def _axis(title: str, **extra) -> dict:
    return {"title": {"text": title, "font": FONT}, "tickfont": {"size": 14}, "gridcolor": _GRID,
            "zerolinecolor": "#bbbbbb", "showline": True, "linecolor": "#444444", "mirror": True, **extra}
