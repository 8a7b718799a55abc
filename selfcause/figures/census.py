"""Figures of the census (the Strategies page): label counts and fitness against motor avoidance."""

from __future__ import annotations

import numpy as np

from selfcause.census import AVOID_SHARE, LABELS, label_counts
from selfcause.figures.analysis import solution_colour
from selfcause.figures.style import FONT, _axis, _figure

LOG_TICKS = tuple(m * 10.0 ** e for e in range(-3, 4) for m in (1, 2, 5))
"""The fitness axis' ticks: 1, 2 and 5 of every decade from 0.001 to 5000."""
SIDES = {"left": "left motor", "right": "right motor", "larger": "the more avoiding motor"}
"""Which below-threshold share the scatter plots: one side, or the larger of the two."""


def below_share(frame, side: str) -> np.ndarray:
    """The share of samples with |m| < 0.5 of each row on ``side`` (left, right or the larger)."""
    if side not in SIDES:
        raise ValueError(f"side: expected one of {', '.join(SIDES)}, got {side!r}")
    if side == "larger":
        return np.maximum(
            frame["below_threshold_left"].to_numpy(float), frame["below_threshold_right"].to_numpy(float)
        )
    return frame[f"below_threshold_{side}"].to_numpy(float)


def label_counts_figure(frame):
    """Grouped bars: per label, how many runs of each condition earned it, labelled 'k/N'."""
    counts = label_counts(frame)
    conditions = list(dict.fromkeys(c["condition"] for c in counts))
    traces = []
    for i, condition in enumerate(conditions):
        mine = [c for c in counts if c["condition"] == condition]
        traces.append(
            dict(
                type="bar",
                name=f"{condition} (N = {mine[0]['total']})",
                x=list(LABELS),
                y=[c["count"] for c in mine],
                text=[f"{c['count']}/{c['total']}" if c["count"] else "" for c in mine],
                customdata=[f"{c['count']}/{c['total']}" for c in mine],
                textposition="outside",
                cliponaxis=False,
                marker={"color": solution_colour(condition, i)},
                hovertemplate=f"{condition}: %{{x}}<br>%{{customdata}} runs<extra></extra>",
            )
        )
    top = max([c["count"] for c in counts] + [1])
    layout = dict(
        barmode="group",
        font=FONT,
        margin={"l": 60, "r": 10, "t": 10, "b": 90},
        xaxis=_axis("label", automargin=True),
        yaxis=_axis("runs", range=[0, top * 1.2 + 0.5], rangemode="tozero"),
        legend={"orientation": "h", "y": 1.02, "yanchor": "bottom", "x": 0},
        autosize=True,
        plot_bgcolor="#ffffff",
        paper_bgcolor="#ffffff",
    )
    return _figure(traces, layout)


def threshold_scatter(frame, side: str = "larger", by: str = "condition"):
    """Fitness (12 clock lights, own condition and T) against the share of time |m| < 0.5, one colour
    per value of the column ``by`` (the condition, or a study's cell, mutation or ancestor).

    Each point's customdata is its row number in ``frame``, for click-through. A dashed line marks
    the avoids-SIDE rule (:data:`selfcause.census.AVOID_SHARE`).
    """
    share = below_share(frame, side)
    traces = []
    for i, level in enumerate(dict.fromkeys(frame[by])):
        condition = level
        rows = np.flatnonzero((frame[by] == level).to_numpy())
        part = frame.iloc[rows]
        text = [
            f"{r} (seed {s}, mutation {m:g}, from {a})<br>labels: {lab or 'none'}"
            for r, s, m, a, lab in zip(
                part["run"], part["seed"], part["mutation"], part["ancestor"], part["labels"], strict=True
            )
        ]
        traces.append(
            dict(
                type="scatter",
                mode="markers",
                name=_level_name(by, condition),
                x=share[rows].tolist(),
                y=part["fitness"].astype(float).tolist(),
                customdata=rows.tolist(),
                text=text,
                marker={
                    "size": 11,
                    "color": solution_colour(str(condition), i),
                    "line": {"width": 1, "color": "#111"},
                },
                hovertemplate="%{text}<br>below 0.5: %{x:.1%}<br>fitness %{y:.3f}<extra></extra>",
            )
        )
    layout = dict(
        font=FONT,
        margin={"l": 70, "r": 10, "t": 10, "b": 60},
        autosize=True,
        xaxis=_axis(
            f"share of |m| < 0.5, {SIDES[side]} (20 ≤ t ≤ 50, 12 clock lights)",
            range=[-0.02, 1.02],
            tickformat=".0%",
        ),
        # ticks at 1, 2, 5 of each decade, labelled plainly: plotly's own log ticks (2, 3, ..., 9 of every
        # decade, their labels shrunk) crowd on a projector
        yaxis=_axis("fitness F (12 clock lights, own T; lower is better)", type="log",
                    tickvals=LOG_TICKS, ticktext=[f"{v:g}" for v in LOG_TICKS]),
        shapes=[
            {
                "type": "line",
                "x0": AVOID_SHARE,
                "x1": AVOID_SHARE,
                "yref": "paper",
                "y0": 0,
                "y1": 1,
                "line": {"dash": "dash", "color": "#444", "width": 2},
            }
        ],
        annotations=[
            {
                "x": AVOID_SHARE,
                "y": 1,
                "yref": "paper",
                "text": "avoids: 99%",
                "showarrow": False,
                "xanchor": "right",
                "yanchor": "bottom",
                "font": {"size": 13},
            }
        ],
        legend={"orientation": "h", "y": 1.02, "yanchor": "bottom", "x": 0},
        plot_bgcolor="#ffffff",
        paper_bgcolor="#ffffff",
    )
    return _figure(traces, layout)


def _level_name(by: str, value) -> str:
    if by == "mutation":
        return f"mutation {float(value):g}"
    return str(value)


def _wrapped(name: str, width: int = 14) -> str:
    """A column name broken at its hyphens, spaces or '=' into lines of about ``width`` characters
    (plotly draws long tick labels over each other)."""
    import re

    lines, line = [], ""
    for part in re.findall(r"[^-\s=]+[-\s=]?", name):
        if line and len(line) + len(part) > width:
            lines.append(line)
            line = ""
        line += part
    return "<br>".join([*lines, line] if line else lines)


def label_share_grid(frame, by: str = "condition", labels=LABELS):
    """A grid of labels (rows) by the values of ``by`` (columns): each cell says k/N, the runs of that
    column earning that label, shaded by the share. Readable on a projector however many labels."""
    levels = list(dict.fromkeys(frame[by]))
    earned = frame["labels"].map(lambda text: set(filter(None, str(text).split(";"))))
    z, text = [], []
    for label in labels:
        row_z, row_t = [], []
        for level in levels:
            mine = earned[frame[by] == level]
            k, n = int(sum(label in e for e in mine)), len(mine)
            row_z.append(k / n if n else 0.0)
            row_t.append(f"{k}/{n}")
        z.append(row_z)
        text.append(row_t)
    names = [_wrapped(_level_name(by, v)) for v in levels]
    trace = dict(type="heatmap", x=names, y=list(labels), z=z, text=text, texttemplate="%{text}",
                 textfont={"size": 16}, colorscale=[[0, "#ffffff"], [1, "#0b5cad"]], zmin=0, zmax=1,
                 xgap=2, ygap=2, showscale=False,
                 hovertemplate="%{y}, %{x}: %{text} runs (%{z:.0%})<extra></extra>")
    rows = max(name.count("<br>") for name in names) + 1
    layout = dict(font=FONT, margin={"l": 190, "r": 10, "t": 20 + 20 * rows, "b": 10}, autosize=True,
                  height=max(300, 34 * len(labels) + 120),
                  xaxis=_axis(by if by != "condition" else "", side="top", tickangle=0, automargin=True,
                              showgrid=False),
                  yaxis=_axis("", autorange="reversed", showgrid=False, tickfont={"size": 15}),
                  plot_bgcolor="#ffffff", paper_bgcolor="#ffffff")
    return _figure([trace], layout)
