"""The time series figure: one light's sensors, motors and neurons (the paper's Figures 2, 3, 7, 10, 12).

Rows: the left and right sensors (environment s, interference ψ, mixed input s′), the motors
(m_L, m_R and the net m_L + m_R) and the neuron outputs σ(y + β) as a heatmap, with a time cursor.
"""

from __future__ import annotations

import numpy as np
import plotly.graph_objects as go

from selfcause.core.memo import derived
from selfcause.core.params import N_NEURONS
from selfcause.figures.style import (
    FONT,
    MOTOR_COLOURS,
    NO_TEMPLATE,
    SENSOR_COLOURS,
    _axis,
    _f32,
    _figure,
    decimation,
)
from selfcause.kernels.thinning import simplify_scaled_rows

__all__ = ["MOTOR_RANGE", "SERIES_PIXELS", "SERIES_TOLERANCE", "sigmoid_threshold_shapes",
           "timeseries_figure"]

SERIES_PIXELS = (600, 140)
"""A time series plot's width and one of its rows' height, in pixels, about as drawn on a page: the
lines are thinned to stay within SERIES_TOLERANCE pixels of every sample on a plot of that size."""
SERIES_TOLERANCE = 0.25
MOTOR_RANGE = (-2.05, 2.05)
"""The time series' motor row's y range."""


def timeseries_figure(run, light: int = 0, *, genome=None, t: float = 0.0,
                      max_points: int = 300, as_dict: bool = False, narrow: bool = False) -> go.Figure | dict:
    """One light's sensorimotor time series (the paper's Figures 2, 3, 7, 10, 12).

    Rows, top to bottom: the left sensor and the right sensor (environmental
    stimulation s, interference ψ, mixed input s′ = λψ + (1 − λ)s); the motors
    m_L, m_R and the net m_L + m_R; the neuron outputs σ(y_i + β_i) as a heatmap
    (the states y_i if no genome is given). A dotted vertical line (layout shape
    0) marks time ``t``; under the sigmoid interference, dashed lines on the motor row mark
    |m| = p, its threshold (:func:`sigmoid_threshold_shapes`).

    Each line keeps the samples it needs to stay within :data:`SERIES_TOLERANCE` pixels of all of
    them on a plot of :data:`SERIES_PIXELS`; the neuron heatmap has about ``max_points`` columns.
    as_dict: the figure as the dict plotly.js draws, not a Figure (faster, for a page). narrow: for a
    half-width column: legend entries as wide as their text, wrapping (fixed widths overlapped there).
    """
    t_end = float(run.t[-1])
    x_pixel = (t_end or 1.0) / SERIES_PIXELS[0]

    def full(name):
        return run.column(name)[light]

    def span(*names):
        values = np.concatenate([full(n) for n in names])
        values = values[np.isfinite(values)]
        return float(np.ptp(values)) if values.size else 1.0

    # Evenly spaced columns (the last sample not added at the end): plotly then draws the heatmap
    # as an image of one pixel per cell, scaled by the browser, instead of filling a canvas of the
    # plot's size cell by cell (10 ms of each redraw).
    index = decimation(run.t.size, max_points, last=False)
    time = _f32(run.t[index])
    col = lambda name: _f32(run.column(name)[light, index])
    rows = [("left<br>sensor", "y"), ("right<br>sensor", "y2"), ("motor", "y3"), ("neuron", "y4")]
    domains = [(0.79, 1.0), (0.555, 0.765), (0.32, 0.53), (0.0, 0.295)]
    def thinned():
        m_l, m_r = full("motor_left"), full("motor_right")
        # (values, their row's span) of the nine lines, top to bottom, thinned together (in parallel)
        row_spans = {side: span(f"env_{side}", f"psi_{side}", f"input_{side}") for side in ("left", "right")}
        sensors = [(full(f"{key}_{side}"), row_spans[side])
                   for side in ("left", "right") for key in ("env", "psi", "input")]
        motors = [(values, MOTOR_RANGE[1] - MOTOR_RANGE[0]) for values in (m_l + m_r, m_l, m_r)]
        return _thinned_lines(run.t, sensors + motors, x_pixel)

    # the same for every redraw of this light of this run: remembered with the run
    lines = iter(derived(run, ("series lines", int(light)), thinned))
    traces: list[dict] = []
    for row, side in ((0, "left"), (1, "right")):
        axis = rows[row][1]
        for key, label, dash, width in (("env", "s (environment)", "solid", 2.5),
                                        ("psi", "ψ (interference)", "dot", 2),
                                        ("input", "s′ (mixed input)", "solid", 1.5)):
            traces.append({
                "type": "scatter", "mode": "lines", **next(lines), "yaxis": axis,
                "xaxis": "x", "name": label, "legendgroup": key, "showlegend": row == 0,
                "line": {"color": SENSOR_COLOURS[key], "dash": dash, "width": width},
                "hovertemplate": f"{side} {label}: %{{y:.3f}}<extra>t = %{{x:.2f}}</extra>",
            })
    for label, key, width in (("m<sub>L</sub> + m<sub>R</sub> (net)", "net", 3),
                              ("m<sub>L</sub> (left motor)", "left", 2),
                              ("m<sub>R</sub> (right motor)", "right", 2)):
        traces.append({
            "type": "scatter", "mode": "lines", **next(lines),
            "yaxis": "y3", "xaxis": "x",
            "name": label, "line": {"color": MOTOR_COLOURS[key], "width": width},
            "hovertemplate": f"{label}: %{{y:.3f}}<extra>t = %{{x:.2f}}</extra>",
        })
    states = np.stack([col(f"n{i}") for i in range(N_NEURONS)])
    if genome is not None:
        z = 1.0 / (1.0 + np.exp(-(states + np.asarray(genome.bias)[:, None])))
        z_title, zrange = "σ(y+β)", (0.0, 1.0)
    else:
        z = states
        z_title, zrange = "y", (float(z.min()), float(z.max()) or 1.0)
    traces.append({
        "type": "heatmap", "x": time, "y": list(range(1, N_NEURONS + 1)), "z": _f32(z),
        "yaxis": "y4", "xaxis": "x",
        "colorscale": "Viridis", "zmin": zrange[0], "zmax": zrange[1], "name": "neuron outputs",
        "colorbar": {"title": {"text": z_title, "side": "right"}, "len": 0.3, "y": 0.0, "yanchor": "bottom",
                     "thickness": 14, "tickfont": {"size": 12}},
        "hovertemplate": "neuron %{y}: %{z:.3f}<extra>t = %{x:.2f}</extra>",
    })

    layout = {
        "template": NO_TEMPLATE, "font": FONT,
        "margin": {"l": 80, "r": 10, "t": 80, "b": 55},
        "xaxis": _axis("time (model units)", range=[0, t_end], anchor="y4"),
        "legend": {"orientation": "h", "x": 0, "y": 1.0, "yanchor": "bottom",
                   **({"font": {"size": 13}, "entrywidth": 0, "entrywidthmode": "pixels"} if narrow else
                      {"font": {"size": 14}, "entrywidth": 0.36, "entrywidthmode": "fraction"})},
        "hovermode": "closest",
        "shapes": [{"type": "line", "xref": "x", "yref": "paper", "x0": t, "x1": t, "y0": 0, "y1": 1,
                    "line": {"color": "#000000", "width": 1.5, "dash": "dot"}}],
    }
    layout["shapes"] += sigmoid_threshold_shapes(run.condition, "y3")
    # Every range explicit: moving the cursor (a relayout of shape 0) then recomputes no autorange.
    y_extra = {"y": {"range": _padded(traces[0:3])}, "y2": {"range": _padded(traces[3:6])},
               "y3": {"range": list(MOTOR_RANGE)}, "y4": {"range": [N_NEURONS + 0.5, 0.5]}}
    for (title, axis), domain in zip(rows, domains, strict=True):
        name = "yaxis" + axis[1:]
        layout[name] = _axis(title, domain=list(domain), anchor="x", **y_extra[axis])
        layout[name]["title"]["font"] = {"size": 15}
    # every row named, as the paper numbers the neurons (1..10; the interneurons by number alone)
    layout["yaxis4"].update(tickvals=list(range(1, N_NEURONS + 1)), tickfont={"size": 12},
                            ticktext=["1 L in", "2 R in", *map(str, range(3, 9)), "9 L mot", "10 R mot"])
    return _figure(traces, layout, as_dict)


def _thinned_lines(t, lines, x_pixel: float) -> list[dict]:
    """{"x", "y"} of each time-series line (``lines``: (values over ``t``, the span of its row)),
    keeping the samples it needs to stay within SERIES_TOLERANCE pixels of all of them on a plot
    of SERIES_PIXELS (the lines in parallel)."""
    values = np.stack([np.asarray(v, dtype=np.float64) for v, _ in lines])
    y_pixels = [y_span / SERIES_PIXELS[1] for _, y_span in lines]
    kept = simplify_scaled_rows(t, values, x_pixel, y_pixels, SERIES_TOLERANCE)
    lines = [{"x": _f32(t[keep]), "y": _f32(row[keep])} for row, keep in zip(values, kept, strict=True)]
    for line in lines:  # shared by every figure of this run (memo.derived)
        line["x"].flags.writeable = line["y"].flags.writeable = False
    return lines


def sigmoid_threshold_shapes(condition, yref: str = "y") -> list[dict]:
    """Dashed lines at m = ±p (the sigmoid interference's threshold, ``condition.params.sigmoid_p``).

    No lines unless ``condition`` interferes through the sigmoid: only there does |m| < p keep ψ near 0.
    """
    if condition.interference != "sigmoid":
        return []
    p = float(condition.params.sigmoid_p)
    return [{"type": "line", "xref": "x domain", "yref": yref, "x0": 0, "x1": 1, "y0": y, "y1": y,
             "name": f"|m| = {p:g} (sigmoid threshold p)",
             "line": {"color": "#7f7f7f", "width": 1.5, "dash": "dash"}} for y in (p, -p)]


def _padded(traces: list[dict]) -> list[float]:
    """The y range plotly's autorange gives these line traces (their span and 5% on each side)."""
    values = np.concatenate([np.asarray(t["y"], dtype=float) for t in traces])
    values = values[np.isfinite(values)]
    lo, hi = (float(values.min()), float(values.max())) if values.size else (0.0, 1.0)
    if hi - lo < 1e-9:
        lo, hi = lo - 1.0, hi + 1.0
    pad = 0.05 * (hi - lo)
    return [lo - pad, hi + pad]
