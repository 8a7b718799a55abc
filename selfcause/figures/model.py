"""The Model page's figures: the robot, the interference functions ψ and a genome's parameters.

* :func:`robot_figure`, :func:`interference_figure`: the robot and its ψ(m) curves (the paper's Figure 4).
* :func:`genome_figure`: a genome's weights as a heatmap, with τ and β.
"""

from __future__ import annotations

import math

import numpy as np
import plotly.graph_objects as go

from selfcause.core.params import DEFAULT_PARAMS, N_NEURONS, ModelParams
from selfcause.figures.style import FONT, NO_TEMPLATE, _axis, _figure, neuron_label


def interference_curves(kind: str, m: np.ndarray, params: ModelParams = DEFAULT_PARAMS) -> np.ndarray:
    """ψ(m) of a pure function of m (none, sigmoid, squared), vectorised."""
    m = np.asarray(m, dtype=float)
    if kind == "none":
        return np.zeros_like(m)
    if kind == "sigmoid":
        return 1.0 / (1.0 + np.exp(-params.sigmoid_k * (np.abs(m) - params.sigmoid_p)))
    if kind == "squared":
        return m * m
    raise ValueError(f"interference: {kind!r} is not a function of m alone; choose none, sigmoid or squared")


def _sinusoidal_history(t: np.ndarray, m: np.ndarray, params: ModelParams) -> np.ndarray:
    """ψ(t) = (sin c + 1)/2 with ċ = (b + |m|)·r_f, c(0) = 0, by the Euler rule of the model."""
    dt = np.diff(t, prepend=t[0])
    rate = (params.sine_base + np.abs(m)) * params.sine_rate
    c = np.concatenate([[0.0], np.cumsum(rate[:-1] * dt[1:])])
    return (np.sin(c) + 1.0) / 2.0


def interference_figure(lam: float = 0.5, s: float = 0.0, params: ModelParams = DEFAULT_PARAMS,
                        custom: str = "") -> go.Figure:
    """ψ and the mixed input s′ = λψ + (1 − λ)s for each interference function (the paper's Figure 4).

    Left: none, sigmoid and squared, functions of the motor activity m. Right:
    the sinusoidal one, a function of time driven by an example motor history
    m(t) (orange), as in the paper's Figure 4C.
    """
    m = np.linspace(-1.0, 1.0, 401)
    colours = {"none": "#7f7f7f", "sigmoid": "#1f77b4", "squared": "#d62728", "sinusoidal": "#1f77b4",
               "yours": "#2ca02c"}
    traces: list[dict] = []
    for kind in ("none", "sigmoid", "squared") + (("yours",) if custom else ()):
        if kind == "yours":  # a user's ψ (custom: its expression), as the kernels interpolate it
            from selfcause.model.psi import interpolate, tabulate

            psi = interpolate(tabulate(custom), m)
        else:
            psi = interference_curves(kind, m, params)
        traces.append({"type": "scatter", "mode": "lines", "x": m, "y": lam * psi + (1 - lam) * s,
                       "name": kind, "legendgroup": kind,
                       "line": {"color": colours[kind], "width": 3}, "xaxis": "x", "yaxis": "y"})
        if kind != "none":
            traces.append({"type": "scatter", "mode": "lines", "x": m, "y": psi, "name": f"ψ {kind}",
                           "legendgroup": kind, "showlegend": False,
                           "line": {"color": colours[kind], "width": 1.5, "dash": "dot"},
                           "xaxis": "x", "yaxis": "y"})
    t = np.linspace(0.0, 10.0, 1001)
    motor = 0.9 * np.sin(2 * np.pi * t / 10.0)
    psi = _sinusoidal_history(t, motor, params)
    traces += [
        {"type": "scatter", "mode": "lines", "x": t, "y": motor, "name": "motor m(t)",
         "line": {"color": "#ff7f0e", "width": 2.5}, "xaxis": "x2", "yaxis": "y2"},
        {"type": "scatter", "mode": "lines", "x": t, "y": psi, "name": "ψ(t)",
         "line": {"color": "#1f77b4", "width": 1.5, "dash": "dot"}, "xaxis": "x2", "yaxis": "y2"},
        {"type": "scatter", "mode": "lines", "x": t, "y": lam * psi + (1 - lam) * s,
         "name": "s′(t)", "line": {"color": "#1f77b4", "width": 3}, "xaxis": "x2", "yaxis": "y2"},
    ]
    layout = {
        "template": NO_TEMPLATE, "font": FONT, "margin": {"l": 70, "r": 20, "t": 75, "b": 55},
        "xaxis": _axis("motor activity m", domain=[0, 0.44], range=[-1, 1]),
        "yaxis": _axis("ψ (dotted), s′ (solid)", range=[-0.05, 1.05]),
        "xaxis2": _axis("time (model units)", domain=[0.56, 1], anchor="y2"),
        "yaxis2": _axis("m, ψ, s′", anchor="x2", range=[-1.05, 1.05]),
        "legend": {"orientation": "h", "x": 0, "y": 1.09, "yanchor": "bottom", "font": {"size": 14}},
        "annotations": [
            {"text": "ψ(m): none, sigmoid, squared", "x": 0.0, "xanchor": "left", "y": 1.02, "xref": "paper",
             "yref": "paper", "showarrow": False, "yanchor": "bottom", "font": {"size": 16}},
            {"text": "ψ(t): sinusoidal", "x": 0.56, "xanchor": "left", "y": 1.02, "xref": "paper",
             "yref": "paper",
             "showarrow": False, "yanchor": "bottom", "font": {"size": 16}},
        ],
    }
    return _figure(traces, layout)


def robot_figure(params: ModelParams = DEFAULT_PARAMS) -> go.Figure:
    """The robot at the start (facing +y): body, wheels at ±π/2, sensors at ±θ with their facing."""
    r = params.radius
    alpha = math.pi / 2
    a = np.linspace(0, 2 * math.pi, 121)
    traces: list[dict] = [{"type": "scatter", "mode": "lines", "x": r * np.cos(a), "y": r * np.sin(a),
                           "fill": "toself", "fillcolor": "#eeeeee", "line": {"color": "#333", "width": 3},
                           "name": "body", "hoverinfo": "skip", "showlegend": False}]
    shapes, annotations = [], []
    for side, sign in (("left", 1), ("right", -1)):
        # wheel: a rectangle tangent to the body at angle α ± π/2
        wx, wy = r * math.cos(alpha + sign * math.pi / 2), r * math.sin(alpha + sign * math.pi / 2)
        shapes.append({"type": "rect", "x0": wx - 0.035, "x1": wx + 0.035,
                       "y0": wy - 0.11, "y1": wy + 0.11, "fillcolor": "#444", "line": {"color": "#222"}})
        annotations.append({"x": wx - sign * 0.06, "y": wy - 0.17,
                            "text": f"{side} wheel<br>m<sub>{side[0].upper()}</sub>", "showarrow": False,
                            "font": {"size": 14}, "xanchor": "right" if sign > 0 else "left"})
        theta = alpha + sign * params.sensor_angle
        sx, sy = r * math.cos(theta), r * math.sin(theta)
        traces.append({"type": "scatter", "mode": "markers", "x": [sx], "y": [sy], "hoverinfo": "skip",
                       "marker": {"size": 16, "color": "#ffbf00", "line": {"width": 2, "color": "#000"}},
                       "showlegend": False, "name": f"{side} sensor"})
        annotations.append({"ax": sx, "ay": sy, "x": sx + 0.18 * math.cos(theta),
                            "y": sy + 0.18 * math.sin(theta),
                            "xref": "x", "yref": "y", "axref": "x", "ayref": "y", "showarrow": True,
                            "arrowhead": 2, "arrowwidth": 2, "arrowcolor": "#b8860b", "text": ""})
        annotations.append({"x": sx + 0.25 * math.cos(theta), "y": sy + 0.25 * math.sin(theta),
                            "text": f"{side} sensor<br>θ = {'+' if sign > 0 else '−'}π/3", "showarrow": False,
                            "font": {"size": 14}, "xanchor": "right" if sign > 0 else "left"})
    annotations.append({"ax": 0, "ay": 0, "x": 0, "y": r + 0.28, "xref": "x", "yref": "y", "axref": "x",
                        "ayref": "y", "showarrow": True, "arrowhead": 3, "arrowwidth": 3,
                        "arrowcolor": "#d62728",
                        "text": ""})
    annotations.append({"x": 0, "y": r + 0.31, "text": "facing α", "showarrow": False, "yanchor": "bottom",
                        "font": {"size": 15, "color": "#d62728"}})
    annotations.append({"x": 0, "y": -r - 0.05, "text": f"radius r = {r:g}", "showarrow": False,
                        "yanchor": "top", "font": {"size": 14}})
    layout = {
        "template": NO_TEMPLATE, "font": FONT, "margin": {"l": 10, "r": 10, "t": 10, "b": 10},
        "xaxis": {"range": [-0.75, 0.75], "visible": False},
        "yaxis": {"range": [-0.5, 0.75], "visible": False, "scaleanchor": "x", "scaleratio": 1},
        "shapes": shapes, "annotations": annotations, "showlegend": False, "dragmode": False,
    }
    return _figure(traces, layout)


def genome_figure(genome) -> go.Figure:
    """A genome: weights ω[i][j] (from neuron j, columns, to neuron i, rows) as a heatmap, then τ and β."""
    labels = [neuron_label(i) for i in range(N_NEURONS)]
    w = np.asarray(genome.weights)
    traces = [
        {"type": "heatmap", "z": w, "x": labels, "y": labels, "zmin": -5, "zmax": 5, "zmid": 0,
         "colorscale": "RdBu", "reversescale": True, "xaxis": "x", "yaxis": "y",
         "colorbar": {"title": {"text": "ω"}, "x": 0.46, "xanchor": "left", "len": 1.0, "thickness": 14},
         "text": np.round(w, 1).astype(str), "texttemplate": "%{text}", "textfont": {"size": 12},
         "hovertemplate": "from %{x} to %{y}: %{z:.3f}<extra></extra>", "name": "weights"},
        {"type": "bar", "x": np.asarray(genome.tau), "y": labels, "orientation": "h", "xaxis": "x2",
         "yaxis": "y2", "marker": {"color": "#1f77b4"}, "name": "τ",
         "hovertemplate": "τ of %{y}: %{x:.3f}<extra></extra>"},
        {"type": "bar", "x": np.asarray(genome.bias), "y": labels, "orientation": "h", "xaxis": "x3",
         "yaxis": "y3", "marker": {"color": "#d62728"}, "name": "β",
         "hovertemplate": "β of %{y}: %{x:.3f}<extra></extra>"},
    ]
    ticks = {"tickfont": {"size": 13}}
    # τ and β are read along the heatmap's rows: each chart names its rows too, by number alone
    numbers = {"tickvals": labels, "ticktext": [str(i + 1) for i in range(N_NEURONS)],
               "tickfont": {"size": 13}, "autorange": "reversed", "type": "category"}
    layout = {
        "template": NO_TEMPLATE, "font": FONT, "showlegend": False,
        "margin": {"l": 90, "r": 20, "t": 40, "b": 70},
        "xaxis": _axis("from neuron j", domain=[0, 0.44], tickangle=-45, type="category", **ticks),
        "yaxis": _axis("to neuron i", autorange="reversed", type="category", **ticks),
        "xaxis2": _axis("time constant τ", domain=[0.6, 0.78], anchor="y2", range=[0, 3]),
        "yaxis2": {**_axis("", anchor="x2"), **numbers},
        "xaxis3": _axis("bias β", domain=[0.85, 1.0], anchor="y3", range=[-5, 5]),
        "yaxis3": {**_axis("", anchor="x3"), **numbers},
    }
    return _figure(traces, layout)


INTERFERENCE_NAMES = {
    "none": "none (the control)",
    "sigmoid": "sigmoid (avoidable)",
    "squared": "squared (unavoidable)",
    "sinusoidal": "sinusoidal (time-dep.)",
    "custom": "custom: your ψ(m) below",
}
"""Labels for the interference functions, in :data:`selfcause.core.params.INTERFERENCE_KINDS` order."""
