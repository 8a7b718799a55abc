"""Figures of the analysis pages: rainclouds, probe responses, fitness curves (no dash here).

* :func:`raincloud_figure`: one panel per motor; per solution a box (quartiles,
  median line, mean marker, 1.5-IQR whiskers), a half-violin density to its
  right and jittered points to its left (the paper's Figures 5 and 8).
* :func:`probe_figure`: two conditions overlaid: the probe stimulus, the
  interference, the motors and the input neurons' outputs (Figures 11, 13).
* :func:`fitness_figure`: a GA run's best and median fitness by generation.
"""

from __future__ import annotations

import numpy as np
from plotly.subplots import make_subplots

from selfcause.analysis.paper import box_stats, density
from selfcause.figures.style import (
    FONT,
    _axis,
    _f32,
    _figure,
    decimation,
    log_ticks,
    without_template,
)

SOLUTION_COLOURS = {"ancestor": "#444444", "control": "#1f77b4", "sigmoid": "#d62728",
                    "squared": "#2ca02c", "sinusoidal": "#9467bd"}
_OTHER_COLOURS = ("#ff7f0e", "#8c564b", "#e377c2", "#17becf", "#bcbd22")
POINTS_PER_CLOUD = 150
"""Jittered points drawn per solution and motor: a fixed-seed sample that shows the spread (the cloud and
the box show the distribution of every sample). SVG points, not WebGL, so a saved SVG keeps them as
vectors and the page needs no WebGL bundle; 150 keeps eight solutions' figure drawn in a fraction of a
second (1200 took about a second more in headless Chromium)."""


def solution_colour(name: str, index: int) -> str:
    return SOLUTION_COLOURS.get(name, _OTHER_COLOURS[index % len(_OTHER_COLOURS)])


MOTOR_TITLES = {"motor_left": ("left motor m<sub>L</sub>", "m<sub>L</sub>"),
                "motor_right": ("right motor m<sub>R</sub>", "m<sub>R</sub>")}


def raincloud_titles(squared: bool = False, psi_names: dict | None = None) -> tuple[str, str]:
    """The two panel titles: what each plots (the motor, ψ = m² of it, or ψ of it under a function)."""
    titles = []
    for motor in ("motor_left", "motor_right"):
        full, m = MOTOR_TITLES[motor]
        if psi_names:
            kinds = set(psi_names.values())
            under = f"under {kinds.pop()}" if len(kinds) == 1 else "under each<br>solution's own function"
            titles.append(f"ψ({m}) {under}")
        elif squared:
            titles.append(f"ψ({m}) = {m}²<br>for every solution")
        else:
            titles.append(full)
    return tuple(titles)


def raincloud_figure(samples: dict, *, squared: bool = False, window=(20.0, 50.0),
                     psi_names: dict | None = None, thresholds: dict | None = None) -> object:
    """samples: {solution name: {"motor_left": values, "motor_right": values}} in display order.

    squared: the values are ψ = m² of the motor activity (the paper's Figure 8); psi_names
    ({solution: the function's name}): the values are the interference ψ each solution made under
    that function (its own), named under each solution. thresholds ({solution: p}): dashed lines at
    m = ±p across those solutions' clouds (the sigmoid's threshold; drawn in the motor view only).
    Both panels share a fixed y range (m in [−1, 1], ψ in [0, 1]) so solutions and motors compare at
    a glance; the x axis names the solutions.

    Built as dicts, not with make_subplots and add_trace, which validate every property (0.13 s of
    each view on the server). Automargin, which draws a figure twice when it has to grow a margin, is on
    for the solutions' names only (on a tablet they turn and need more room); the bottom margin holds
    them level, so a wide page draws once.
    """
    is_psi = squared or bool(psi_names)
    rng = np.random.default_rng(0)  # the jitter only: fixed so a view looks the same each time
    names = list(samples)
    ticks = [f"{n}<br><span style='font-size:12px'>ψ: {psi_names[n]}</span>" if psi_names else n
             for n in names]
    label = "interference ψ" if psi_names else "interference ψ = m²" if squared else "motor activity m"
    traces, shapes, layout = [], [], {}
    gap = 0.07  # between the two panels, as a fraction of the width
    for col, motor in enumerate(("motor_left", "motor_right"), start=1):
        x_name, y_name = ("x", "y") if col == 1 else ("x2", "y2")
        for i, name in enumerate(names):
            values = np.asarray(samples[name][motor], dtype=float)
            colour = solution_colour(name, i)
            stats = box_stats(values)
            on = {"xaxis": x_name, "yaxis": y_name, "legendgroup": name, "showlegend": False}
            traces.append(dict(type="box", x=[i], q1=[stats.q1], median=[stats.median], q3=[stats.q3],
                               lowerfence=[stats.whisker_low], upperfence=[stats.whisker_high],
                               mean=[stats.mean], width=0.2, boxpoints=False, name=name,
                               line={"color": colour, "width": 2.5}, fillcolor="rgba(255,255,255,0.6)",
                               hovertemplate=f"{name}<br>median %{{median:.3f}}<br>mean %{{mean:.3f}}"
                                             "<extra></extra>", **on))
            # The mean, drawn as the paper does: a cross on the box.
            traces.append(dict(type="scatter", x=[i], y=[stats.mean], mode="markers", name=f"{name} mean",
                               marker={"symbol": "x-thin", "size": 14, "line": {"width": 3, "color": "#111"}},
                               hoverinfo="skip", **on))
            grid, dens = density(values)
            half = 0.36 * dens / dens.max() if dens.max() > 0 else 0 * dens
            traces.append(dict(type="scatter", x=_f32(np.concatenate([i + 0.12 + half, [i + 0.12] * 2])),
                               y=_f32(np.concatenate([grid, [grid[-1], grid[0]]])), mode="lines",
                               fill="toself", fillcolor=_rgba(colour, 0.35), name=f"{name} density",
                               line={"color": colour, "width": 1}, hoverinfo="skip", **on))
            pick = rng.choice(values.size, size=min(POINTS_PER_CLOUD, values.size), replace=False)
            traces.append(dict(type="scatter", x=_f32(i - 0.14 - 0.22 * rng.random(pick.size)),
                               y=_f32(values[pick]), mode="markers", name=f"{name} samples",
                               marker={"size": 4, "color": colour, "opacity": 0.55}, hoverinfo="skip", **on))
            p = (thresholds or {}).get(name)
            if p is not None and not is_psi:
                for y in (p, -p):
                    shapes.append(dict(type="line", x0=i - 0.45, x1=i + 0.5, y0=y, y1=y, xref=x_name,
                                       yref=y_name, name=f"{name}: |m| = {p:g} (sigmoid threshold p)",
                                       line={"color": "#555555", "width": 1.5, "dash": "dash"}))
        domain = [0.0, (1 - gap) / 2] if col == 1 else [(1 + gap) / 2, 1.0]
        layout["xaxis" if col == 1 else "xaxis2"] = _axis(
            "", anchor=y_name, domain=domain, tickvals=list(range(len(names))), ticktext=ticks,
            zeroline=False, range=[-0.6, len(names) - 0.4], tickfont={"size": 15}, automargin=True)
        layout["yaxis" if col == 1 else "yaxis2"] = _axis(
            label if col == 1 else "", anchor=x_name, domain=[0.0, 1.0],
            range=[-0.03, 1.03] if is_psi else [-1.06, 1.06], dtick=0.25 if is_psi else 0.5,
            **({} if col == 1 else {"matches": "y", "showticklabels": False}))
    if psi_names:
        what = "interference ψ the motor activity made"
    elif squared:
        what = "ψ = m² of the motor activity"
    else:
        what = "motor activity"
    two_lines = is_psi  # the ψ panels' titles take two lines
    subtitle = f"over the 12 clock lights, {window[0]:g} ≤ t ≤ {window[1]:g}"
    titles = [dict(text=text, x=x, xref="paper", y=1.0, yref="paper", xanchor="center", yanchor="bottom",
                   showarrow=False, font={**FONT, "size": 18})
              for text, x in zip(raincloud_titles(squared, psi_names), ((1 - gap) / 4, (3 + gap) / 4),
                                 strict=True)]
    layout.update(font=FONT, plot_bgcolor="white", paper_bgcolor="white",
                  showlegend=False, hovermode="closest", annotations=titles, shapes=shapes,
                  margin={"l": 75, "r": 15, "t": 125 if two_lines else 100, "b": 76 if psi_names else 56},
                  title={"text": what, "font": {**FONT, "size": 18},
                         "subtitle": {"text": subtitle, "font": {**FONT, "size": 15}},
                         "yref": "container", "y": 1, "yanchor": "top", "pad": {"t": 8},
                         "x": 0.5, "xanchor": "center"})
    return _figure(traces, layout)  # (no template: _figure adds none)


def _rgba(hex_colour: str, alpha: float) -> str:
    r, g, b = (int(hex_colour[i:i + 2], 16) for i in (1, 3, 5))
    return f"rgba({r},{g},{b},{alpha})"


LEFT, RIGHT = "#1f77b4", "#d62728"
"""Side colours in the probe figure: left blue, right red, in every row."""
PROBE_ROWS = ("stimulus: probe p", "interference ψ", "motors m", "input neuron outputs σ(y + β)")
LIT_TITLE = "stimulus: probe p (thick) and light s (thin)"
_DASHES = ("solid", "dash", "dot", "dashdot")


def probe_figure(runs: dict, genome, light: int = 0, *, max_points: int = 3000) -> object:
    """runs: {condition label: Trajectories}, overlaid (solid, then dashed), one light's time series.

    Rows: the probe stimulus p (and, thin, the light's stimulation s when the
    light is on), the interference ψ, the motors m and the input neurons'
    outputs σ(y + β). Colour is the side (left blue, right red); the line
    style is the condition. Under the sigmoid interference dashed lines mark
    |m| = p on the motors row. Lines are thinned to about ``max_points`` samples.
    Built as dicts, as :func:`raincloud_figure` is and for the same reason.
    """
    lit = any(run.condition.light_on for run in runs.values())
    titles = (LIT_TITLE, *PROBE_ROWS[1:]) if lit else PROBE_ROWS
    gap = 0.055  # between rows, as a fraction of the height
    height = (1 - 3 * gap) / 4
    tops = [1 - r * (height + gap) for r in range(4)]
    axes = [("x" if r == 1 else f"x{r}", "y" if r == 1 else f"y{r}") for r in range(1, 5)]
    traces = []

    def line(row, x, y, name, colour, dash, width, hovertemplate, showlegend=False):
        x_name, y_name = axes[row - 1]
        traces.append(dict(type="scatter", x=x, y=y, mode="lines", name=name, showlegend=showlegend,
                           line={"color": colour, "dash": dash, "width": width}, xaxis=x_name, yaxis=y_name,
                           **({"hovertemplate": hovertemplate} if hovertemplate else {})))

    for n, (label, run) in enumerate(runs.items()):
        index = decimation(run.t.size, max_points)
        t = _f32(run.t[index])
        dash = _DASHES[n % len(_DASHES)]
        series = [
            (1, "probe_left", LEFT, 2.5), (1, "probe_right", RIGHT, 2.5),
            (2, "psi_left", LEFT, 2.5), (2, "psi_right", RIGHT, 2.5),
            (3, "motor_left", LEFT, 2.5), (3, "motor_right", RIGHT, 2.5),
        ]
        if run.condition.light_on:
            series += [(1, "env_left", LEFT, 1.2), (1, "env_right", RIGHT, 1.2)]
        for row, column, colour, width in series:
            line(row, t, _f32(run.column(column)[light, index]), f"{label}: {column.replace('_', ' ')}",
                 colour, dash, width, f"{label}<br>{column}: %{{y:.3f}}<extra>t = %{{x:.2f}}</extra>")
        for neuron, side, colour in ((0, "left", LEFT), (1, "right", RIGHT)):
            out = 1.0 / (1.0 + np.exp(-(run.column(f"n{neuron}")[light, index] + genome.bias[neuron])))
            line(4, t, _f32(out), f"{label}: {side} input", colour, dash, 2.5,
                 f"{label}<br>σ(y + β) {side}: %{{y:.3f}}<extra>t = %{{x:.2f}}</extra>")
    # The legend: one entry per condition (its line style) and per side (its colour).
    for n, label in enumerate(runs):
        line(1, [None], [None], label, "#333333", _DASHES[n % len(_DASHES)], 2.5, None, showlegend=True)
    for side, colour in (("left sensor / motor", LEFT), ("right sensor / motor", RIGHT)):
        line(1, [None], [None], side, colour, "solid", 4, None, showlegend=True)
    shapes = []
    sigmoid = next((run.condition for run in runs.values() if run.condition.interference == "sigmoid"), None)
    if sigmoid is not None:  # |m| = p on the motors row: below it the sigmoid's ψ is near 0
        for y in (sigmoid.params.sigmoid_p, -sigmoid.params.sigmoid_p):
            shapes.append(dict(type="line", xref="x3 domain", x0=0, x1=1, yref="y3", y0=y, y1=y,
                               name=f"|m| = {abs(y):g} (sigmoid threshold p)",
                               line={"color": "#7f7f7f", "width": 1.5, "dash": "dash"}))
    ranges = {2: [-0.03, 1.03], 3: [-1.05, 1.05], 4: [-0.03, 1.03]}
    layout = {}
    for row, (x_name, y_name) in enumerate(axes, start=1):
        shared = {} if row == 4 else {"matches": "x4", "showticklabels": False}
        layout["xaxis" + x_name[1:]] = _axis("time (model units)" if row == 4 else "", anchor=y_name,
                                             domain=[0.0, 1.0], **shared)
        layout["yaxis" + y_name[1:]] = _axis("", anchor=x_name, domain=[max(0.0, tops[row - 1] - height),
                                                                        tops[row - 1]],
                                             **({"range": ranges[row]} if row in ranges else {}))
    annotations = [dict(text=title, x=0.5, xref="paper", y=top, yref="paper", xanchor="center",
                        yanchor="bottom", showarrow=False, font={**FONT, "size": 16})
                   for title, top in zip(titles, tops, strict=True)]
    layout.update(font=FONT, plot_bgcolor="white", paper_bgcolor="white",
                  margin={"l": 60, "r": 20, "t": 75, "b": 50}, hovermode="closest", annotations=annotations,
                  shapes=shapes, legend={"orientation": "h", "x": 0, "y": 1.04, "yanchor": "bottom",
                                         "font": {"size": 15}})
    return _figure(traces, layout)  # (no template: _figure adds none)


def fitness_figure(rows: list[dict], generations: int | None = None) -> object:
    """Best and median fitness by generation (lower is better), from a job's progress rows."""
    gen = [r["generation"] for r in rows]
    traces = [dict(type="scatter", x=gen, y=[r["best"] for r in rows], mode="lines", name="best",
                   line={"color": "#d62728", "width": 3}),
              dict(type="scatter", x=gen, y=[r["median"] for r in rows], mode="lines", name="median",
                   line={"color": "#1f77b4", "width": 2})]
    layout = {"font": FONT, "plot_bgcolor": "white", "paper_bgcolor": "white", "height": 420,
              "margin": {"l": 70, "r": 20, "t": 30, "b": 60},
              "xaxis": _axis("generation", range=[0, generations] if generations else None),
              "yaxis": _axis("fitness F (lower is better)", type="log",
                             **log_ticks([r[k] for r in rows for k in ("best", "median")])),
              "legend": {"orientation": "h", "y": 1.08, "font": {"size": 15}}}
    return _figure(traces, layout)


def robustness_figure(curves: dict, n_lights: int = 12) -> object:
    """curves: {solution: (lams, fitness, reached)}: fitness (log axis) and lights reached against λ."""
    fig = make_subplots(rows=1, cols=2, horizontal_spacing=0.1,
                        subplot_titles=("mean fitness (lower is better)", "lights reached"))
    for i, (name, (lams, fitness, reached)) in enumerate(curves.items()):
        colour = solution_colour(name, i)
        x = [float(v) for v in lams]
        fig.add_scatter(x=x, y=[float(v) for v in fitness], mode="lines+markers", name=name, legendgroup=name,
                        line={"color": colour, "width": 2}, row=1, col=1)
        fig.add_scatter(x=x, y=[int(v) for v in reached], mode="lines+markers", name=name, legendgroup=name,
                        showlegend=False, line={"color": colour, "width": 2}, row=1, col=2)
    fig.update_xaxes(**_axis("λ"), range=[-0.02, 1.02])
    fig.update_yaxes(**_axis("F"), type="log", row=1, col=1,
                     **log_ticks([v for _, fitness, _ in curves.values() for v in fitness]))
    fig.update_yaxes(**_axis("of " + str(n_lights)), range=[-0.5, n_lights + 0.5], dtick=2, row=1, col=2)
    fig.update_layout(margin={"l": 60, "r": 20, "t": 40, "b": 50}, plot_bgcolor="white", font=FONT,
                      legend={"orientation": "h", "y": -0.2})
    return without_template(fig)
