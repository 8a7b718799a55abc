"""The figure of a study: each hypothesis' label share per level, with its 95 % Wilson interval.

One panel per hypothesis: a compare hypothesis shows its label's share in every cell of its condition
(the levels it varies) and, beside it, the share of runs that still reach at least 10 of 12 lights
(reaches-10); a
mean hypothesis (H1) shows, per condition, the share of runs needing their interference that need only
its mean, in the study's runs and in the census's.
"""

from __future__ import annotations

import re

import plotly.graph_objects as go
from plotly.subplots import make_subplots

from selfcause.census.findings import verdicts
from selfcause.figures.style import FONT, without_template

COLOURS = {"label": "#d62728", "reach": "#1f77b4", "study": "#2ca02c", "census": "#7f7f7f"}


def short_level(cell: str) -> str:
    """A level's name as a tick label: ``key=value`` on two lines, a run's name by its seed
    (``ancestor=none-lam0-T10-seed13`` is ``ancestor`` over ``seed 13``), so no label needs turning."""
    key, sep, value = cell.partition("=")
    if not sep:
        return cell
    seed = re.search(r"seed(\d+)$", value)
    return f"{key}<br>{'seed ' + seed.group(1) if seed else value}"


def _points(name: str, xs: list[str], parts: list[dict], colour: str, show: bool,
            side: str = "right") -> go.Scatter:
    """Each part's share as a point with its Wilson interval, labelled k/n on its ``side`` (the left
    series of a pair on the left, the right one on the right, so their labels never overlap)."""
    return go.Scatter(
        name=name, x=xs, y=[p["share"] for p in parts], mode="markers+text", showlegend=show,
        legendgroup=name, marker={"color": colour, "size": 11, "symbol": "diamond"},
        text=[f"{p['k']}/{p['n']}" for p in parts], textposition=f"middle {side}",
        textfont={"size": 13, "color": colour}, cliponaxis=False,
        error_y={"type": "data", "symmetric": False, "array": [p["high"] - p["share"] for p in parts],
                 "arrayminus": [p["share"] - p["low"] for p in parts], "color": colour, "thickness": 2,
                 "width": 6},
        hovertemplate="%{x}: %{text} (%{y:.0%})<extra>" + name + "</extra>")


def study_figure(design, frame, census=None, *, width: int = 1200) -> go.Figure:
    """The study's figure (a plotly Figure that saves as PNG, SVG or HTML)."""
    found = verdicts(design, frame, census)
    titles = [f"{v['key']}: {v['verdict']}" for v in found]
    columns = 2 if len(found) > 1 else 1
    rows = -(-len(found) // columns)
    fig = make_subplots(rows=rows, cols=columns, subplot_titles=titles, vertical_spacing=0.16,
                        horizontal_spacing=0.08)
    shown = set()
    for i, v in enumerate(found):
        row, col = i // columns + 1, i % columns + 1
        if v["kind"] == "mean":
            for source in ("study", "census"):
                parts = [(c, e[source][0]) for c, e in v["conditions"].items() if source in e]
                if parts:
                    name = f"needs only its mean ({source})"
                    fig.add_trace(_points(name, [c for c, _ in parts], [p for _, p in parts],
                                          COLOURS[source], name not in shown,
                                          "left" if source == "study" else "right"), row=row, col=col)
                    shown.add(name)
        else:
            xs = [cell for cell, _, _ in v["levels"]]
            series = [(v["label"], 1, COLOURS["label"])]
            if v["label"] != "reaches-10":
                series.append(("reaches-10", 2, COLOURS["reach"]))
            for name, index, colour in series:
                colour = COLOURS["reach"] if name == "reaches-10" else colour
                fig.add_trace(_points(name, xs, [lv[index] for lv in v["levels"]], colour, name not in shown,
                                      "left" if index == 1 else "right"), row=row, col=col)
                shown.add(name)
            fig.update_xaxes(tickvals=xs, ticktext=[short_level(x) for x in xs], tickangle=0, row=row,
                             col=col)
        fig.update_yaxes(range=[-0.05, 1.08], tickformat=".0%", row=row, col=col, gridcolor="#dddddd",
                         zeroline=False)
        fig.update_xaxes(tickfont={"size": 13}, row=row, col=col)
    fig.update_layout(scattermode="group", scattergap=0.6, font=FONT, width=width,
                      height=330 * rows + 120, margin={"l": 60, "r": 20, "t": 70, "b": 60},
                      plot_bgcolor="#ffffff", paper_bgcolor="#ffffff",
                      title={"text": design.title, "font": {"size": 18}},
                      legend={"orientation": "h", "y": -0.08, "yanchor": "top", "x": 0})
    return without_template(fig)
