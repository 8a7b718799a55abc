"""Figures: pure functions from results to plotly Figures (no dash here).

* :func:`arena_figure`: every trajectory with facing triangles, a star at the end
  of the evolution trial, the lights as circles in their trajectory's colour,
  the robot at time t, equal axis scales (the paper's Figure 1).
* :func:`timeseries_figure`: one light's sensors (environment s, interference ψ,
  mixed input s′), motors (m_L, m_R and the net m_L + m_R) and neuron outputs
  σ(y + β), with a time cursor (the paper's Figures 2, 3, 7, 10, 12).
* :func:`robot_figure`, :func:`interference_figure`: the Model page's drawing of
  the robot and its ψ(m) curves (the paper's Figure 4), and :func:`genome_figure`:
  a genome's weights as a heatmap, with τ and β (these three live in figures_model.py;
  the colours, font and axis styling every figure shares in figures_style.py).
* :func:`raincloud`: motor (or ψ = m²) distributions of several runs (the paper's Figures 5, 8).

Colours: :data:`LIGHT_COLOURS` gives light h of the clock (and light h of any
other set) the same colour in every figure. Time is in model units; lengths are
in the model's (arbitrary) unit, in which the robot's radius is 0.25.
"""

from __future__ import annotations

import base64
import math
import re

import numpy as np
import plotly.graph_objects as go

from .figures_model import INTERFERENCE_NAMES as INTERFERENCE_NAMES
from .figures_model import _sinusoidal_history as _sinusoidal_history
from .figures_model import genome_figure, interference_curves, interference_figure, robot_figure
from .figures_style import (
    FONT,
    LIGHT_COLOURS,
    MOTOR_COLOURS,
    NO_TEMPLATE,
    SENSOR_COLOURS,
    PlainArray,
    _axis,
    _f32,
    _figure,
    decimation,
    light_colour,
    neuron_label,
)
from .memo import derived
from .params import N_NEURONS
from .thinning import simplify_rows, simplify_scaled_rows

__all__ = [
    "ARENA_ROBOT_TRACE",
    "LIGHT_COLOURS",
    "arena_figure",
    "decimation",
    "facing_image",
    "facing_paths",
    "facing_triangles",
    "genome_figure",
    "interference_curves",
    "interference_figure",
    "light_colour",
    "neuron_label",
    "pose_table",
    "raincloud",
    "robot_figure",
    "robot_path",
    "robot_pose",
    "robot_shapes",
    "sample_at",
    "sigmoid_threshold_shapes",
    "timeseries_figure",
    "trajectory_style",
]

ARENA_ROBOT_TRACE = -1
"""The robot-at-time-t trace is the arena figure's last trace (see :func:`robot_pose`)."""


def sample_at(run, t: float) -> int:
    """The index of the recorded sample nearest to time ``t`` (clamped to the run)."""
    times = run.t
    if not math.isfinite(t):
        return 0
    return int(np.clip(np.searchsorted(times, t - 0.5 * _sample_dt(run)), 0, times.size - 1))


def _sample_dt(run) -> float:
    return float(run.t[1] - run.t[0]) if run.t.size > 1 else run.condition.params.dt


def _marker_angle(alpha) -> np.ndarray:
    """Plotly's marker angle (degrees clockwise from up) for a facing α (radians from +x)."""
    return 90.0 - np.degrees(alpha)


def robot_pose(run, t: float) -> dict:
    """x, y and marker angle of the robot on every light at time ``t`` (lists, for a Patch)."""
    k = sample_at(run, t)
    return {
        "x": run.column("x")[:, k].tolist(),
        "y": run.column("y")[:, k].tolist(),
        "angle": _marker_angle(run.column("alpha")[:, k]).tolist(),
        "t": float(run.t[k]),
    }


def _outward(points: np.ndarray) -> list[str]:
    """A text position for each point's label on the side away from the origin (the start)."""
    names = ("middle right", "top right", "top center", "top left", "middle left", "bottom left",
             "bottom center", "bottom right")
    angle = np.arctan2(points[:, 1], points[:, 0])
    angle[np.hypot(points[:, 0], points[:, 1]) < 1e-9] = np.pi / 2
    return [names[round(a / (np.pi / 4)) % 8] for a in angle]


ARENA_HALF = 6.0
"""Half the side of the arena's square view, centred on the start (0, 0), while everything fits."""
ARENA_STEP = 2.0
"""The view grows in steps of this when a trajectory or a light lies beyond it, so that runs of the
same size share their axes (switching lights or a condition does not make them jump)."""


def _arena_bounds(xs: list, ys: list, pad: float = 0.6) -> tuple[float, float, float, float]:
    """A square view centred on the start: ±ARENA_HALF, or the next ARENA_STEP that holds the data
    with room (``pad``) for the markers and labels, which have a size on screen, not in data units."""
    # the farthest |coordinate| (NaN ignored), array by array: concatenating every sample took 2 ms
    reach = max((float(np.fmax.reduce(np.abs(np.asarray(a, dtype=float)), axis=None, initial=0.0))
                 for a in (*xs, *ys)), default=0.0)
    need = reach + pad + 0.06 * reach
    half = ARENA_HALF if need <= ARENA_HALF else ARENA_HALF + ARENA_STEP * math.ceil(
        (need - ARENA_HALF) / ARENA_STEP)
    return -half, half, -half, half


def trajectory_style(i: int, focus: int | None) -> dict:
    """Line width and opacity of light i's trajectory: thick and opaque when it is the focused one."""
    wide = focus is not None and i == focus
    return {"width": 3.5 if wide else 2, "opacity": 1.0 if (focus is None or wide) else 0.75}


ROBOT_TRIANGLE = ((0.34, 0.0), (-0.22, 0.22), (-0.22, -0.22))
"""The robot drawn as a shape: a triangle pointing along its facing, in model units (body frame,
forward along +x; the body's radius is 0.25), so it keeps its size in the arena when zoomed."""


FACING_TRIANGLE = ((0.12, 0.0), (-0.08, 0.1), (-0.08, -0.1))
"""A facing triangle along a trajectory, in model units (body frame, forward along +x), in an arena
view of half-side :data:`ARENA_HALF`; a larger view scales it up to keep its size on screen."""


def triangles_path(x, y, alpha, triangle, scale: float = 1.0, digits: int = 3) -> str:
    """The SVG path of one filled ``triangle`` (three body-frame corners, forward along +x) per
    pose, × ``scale``, turned to α at (x, y), its numbers with ``digits`` decimals."""
    x, y, alpha = (np.asarray(v, dtype=float).ravel() for v in (x, y, alpha))
    u, v = (np.array([p[i] for p in triangle]) * scale for i in (0, 1))
    c, s = np.cos(alpha)[:, None], np.sin(alpha)[:, None]
    px, py = x[:, None] + c * u - s * v, y[:, None] + s * u + c * v
    corners = np.stack([px, py], axis=2).ravel().tolist()  # x0, y0, x1, y1, x2, y2 of each
    number = f"%.{digits}f"
    return (f"M{number},{number}L{number},{number}L{number},{number}Z" * x.size) % tuple(corners)


def facing_triangles(x, y, alpha, scale: float = 1.0) -> str:
    """The SVG path of one filled :data:`FACING_TRIANGLE` (× ``scale``) per pose. A light's
    triangles are one path of the arena's :func:`facing_image`: drawn as one marker each they were
    480 SVG elements for the 12 clock lights, as one trace per light 12 more traces, and as one
    layout shape per light a third of each redraw."""
    return triangles_path(x, y, alpha, FACING_TRIANGLE, scale)


def facing_image(paths: list[str], colours: list[str], bounds) -> dict:
    """The facing triangles of every light as one layout image over the arena's view ``bounds``
    (x0, x1, y0, y1): an SVG of one filled path per light (``paths`` in data units, from
    :func:`facing_triangles`, each in its ``colours``), stretched over the view, under the lines.
    As layout shapes they cost plotly a third of each arena redraw (12 ms of 32 for the 12 clock
    lights: it reparses every number of a shape's path to place it); an image is only placed. Zoomed,
    the browser draws the SVG again at the new size, so the triangles stay sharp."""
    x0, x1, y0, y1 = (float(v) for v in bounds)
    body = "".join(f'<path fill="{c}" d="{d}"/>' for d, c in zip(paths, colours, strict=True))
    # y up in the data, down in SVG: the view box is the view flipped, and so are the paths
    svg = (f'<svg xmlns="http://www.w3.org/2000/svg" viewBox="{x0!r} {-y1!r} {x1 - x0!r} {y1 - y0!r}" '
           f'preserveAspectRatio="none"><g transform="scale(1,-1)">{body}</g></svg>')
    return {"source": "data:image/svg+xml;base64," + base64.b64encode(svg.encode()).decode("ascii"),
            "name": "facing triangles", "xref": "x", "yref": "y", "x": x0, "y": y1, "sizex": x1 - x0,
            "sizey": y1 - y0, "sizing": "stretch", "xanchor": "left", "yanchor": "top", "layer": "below"}


def facing_paths(figure) -> list[tuple[str, str]]:
    """(colour, SVG path) of each light's facing triangles in an arena figure (a Figure or its
    dict), read back from its :func:`facing_image`; [] if it has none."""
    layout = figure["layout"] if isinstance(figure, dict) else figure.layout.to_plotly_json()
    for image in layout.get("images") or []:
        if image.get("name") == "facing triangles":
            svg = base64.b64decode(image["source"].split(",", 1)[1]).decode()
            return re.findall(r'<path fill="([^"]+)" d="([^"]+)"/>', svg)
    return []


def robot_path(x: float, y: float, alpha: float) -> str:
    """The SVG path of the robot's triangle at (x, y) facing α (:data:`ROBOT_TRIANGLE`)."""
    return triangles_path([x], [y], [alpha], ROBOT_TRIANGLE, digits=4)


def robot_shapes(run, t: float) -> list[dict]:
    """The robot on every light at time ``t`` as layout shapes (triangles in the light's colour):
    the page moves them with a relayout, which redraws no trace."""
    k = sample_at(run, t)
    xs, ys, alpha = run.column("x")[:, k], run.column("y")[:, k], run.column("alpha")[:, k]
    return [{"type": "path", "xref": "x", "yref": "y", "path": robot_path(float(x), float(y), float(a)),
             "fillcolor": light_colour(h), "line": {"color": "#000000", "width": 1.5}, "layer": "above"}
            for x, y, a, h in zip(xs, ys, alpha, run.labels, strict=True)]


def pose_table(run, step: float = 0.05) -> dict:
    """The robot's x, y and facing α on every light every ``step`` time units, for the page to move
    the robot itself: {"dt", "n" (times), "lights", "triangle" (:data:`ROBOT_TRIANGLE`), and "x",
    "y", "alpha" as base64 of little-endian int16, light-major, in units of "xy_step" and
    "alpha_step"}. The samples are recorded ones; α is wrapped to [-π, π].

    int16, not float32: half the bytes of the page's largest reply (about 110 kB instead of 220 kB
    for 12 lights at T = 50, a few ms of every change), and the robot is still placed to well under
    a pixel (a step of at most 1/32767 of the farthest coordinate; 0.0001 rad).
    """
    table = derived(run, ("poses", float(step)), lambda: _pose_table(run, step))
    return {**table, "triangle": [list(p) for p in ROBOT_TRIANGLE]}  # the one list in it: a new one


def _pose_table(run, step: float) -> dict:
    stride = max(1, round(step / _sample_dt(run)))
    k = np.arange(0, run.t.size, stride)
    x, y = (np.nan_to_num(run.column(name)[:, k]) for name in ("x", "y"))
    alpha = np.remainder(np.nan_to_num(run.column("alpha")[:, k]) + np.pi, 2 * np.pi) - np.pi
    reach = float(max(np.abs(x).max(initial=0.0), np.abs(y).max(initial=0.0)))
    xy_step = max(reach, 1e-3) / 32767
    alpha_step = np.pi / 32767

    def pack(values, unit) -> str:
        quantised = np.clip(np.rint(values / unit), -32767, 32767).astype("<i2")
        return base64.b64encode(np.ascontiguousarray(quantised).tobytes()).decode()

    return {"dt": float(run.t[k[1]] - run.t[0]) if k.size > 1 else step, "n": int(k.size),
            "lights": len(run.labels), "xy_step": xy_step, "alpha_step": alpha_step,
            "x": pack(x, xy_step), "y": pack(y, xy_step), "alpha": pack(alpha, alpha_step)}


ARENA_TOLERANCE = 1 / 2000
"""How far (a fraction of the arena view's side) a drawn trajectory may stray from the recorded
one: a third of a pixel on a 600-pixel arena (:func:`selfcause.thinning.simplify`)."""
SERIES_PIXELS = (600, 140)
"""A time series plot's width and one of its rows' height, in pixels, about as drawn on a page: the
lines are thinned to stay within SERIES_TOLERANCE pixels of every sample on a plot of that size."""
SERIES_TOLERANCE = 0.25
MOTOR_RANGE = (-2.05, 2.05)
"""The time series' motor row's y range."""


def arena_figure(run, *, star_time: float | None = 10.0, t: float = 0.0, focus: int | None = None,
                 tolerance: float = ARENA_TOLERANCE, n_triangles: int = 40, robot_shapes_: bool = False,
                 dragmode: str = "pan", as_dict: bool = False) -> go.Figure | dict:
    """The trajectories of a run in the arena (the paper's Figure 1), without a legend.

    Each light and its trajectory share a colour and the light is labelled
    with its number; the symbols (▲ facing, ★ end of the evolution trial,
    ● light, large ▲ robot at time t) are for the page to explain.

    run: a :class:`selfcause.sim.Trajectories`. star_time: the evolution trial
    duration, where a star marks each trajectory (none if the run is shorter,
    or None). t: where the robot is drawn (the last trace, see
    :data:`ARENA_ROBOT_TRACE`). focus: index of a light to draw thicker.
    Traces: light i's trajectory is trace i, then the star, the lights and the robot; the facing
    triangles are one layout image (:func:`facing_image`; :func:`facing_paths` reads it back).
    robot_shapes_: draw the robot as layout shapes 0..n-1
    (:func:`robot_shapes`) instead of the last trace, for a page that moves them. Each line keeps the
    samples it needs to stay within ``tolerance`` (a fraction of the view's side) of all of them;
    about ``n_triangles`` facing triangles are drawn along each.
    dragmode: what a drag does (Explore zooms; its clicks place a light, assets/arena_click.js).
    as_dict: the figure as the dict plotly.js draws, not a Figure (faster, for a page); its arrays
    go as JSON lists (:class:`~selfcause.figures_style.PlainArray`), so a Patch that only restyles
    the lines (a new focus) makes plotly redraw none of them.
    """
    drawn = _arena_lines(run, tolerance, n_triangles)
    xs, ys = drawn["x"], drawn["y"]
    colours = [light_colour(h) for h in run.labels]
    x0, x1, y0, y1 = drawn["bounds"]
    traces: list[dict] = []
    for i, (x, y, t_drawn) in enumerate(drawn["lines"]):
        style = trajectory_style(i, focus)
        traces.append({
            # lists, not typed arrays: a Patch that only restyles the lines then redraws none
            "type": "scatter", "mode": "lines", "x": x, "y": y, "customdata": t_drawn,
            "line": {"color": colours[i], "width": style["width"]}, "opacity": style["opacity"],
            "name": f"light {run.labels[i]}", "legendgroup": f"light {run.labels[i]}",
            "showlegend": False,
            "hovertemplate": "robot at (%{x:.2f}, %{y:.2f})<br>t = %{customdata:.2f}<extra>light "
                             f"{run.labels[i]}</extra>",
        })

    if star_time is not None and star_time <= run.t[-1] + 1e-9:
        ks = sample_at(run, star_time)
        traces.append({
            "type": "scatter", "mode": "markers", "x": PlainArray(xs[:, ks], 5),
            "y": PlainArray(ys[:, ks], 5),
            "marker": {"symbol": "star", "size": 17, "color": colours, "line": {"width": 1, "color": "#000"}},
            "name": f"t = {star_time:g} (evolution T)", "showlegend": True, "hoverinfo": "skip",
        })

    traces.append({
        "type": "scatter", "mode": "markers+text", "x": PlainArray(run.lights[:, 0], 5),
        "y": PlainArray(run.lights[:, 1], 5),
        "marker": {"symbol": "circle", "size": 20, "color": colours, "line": {"width": 1.5, "color": "#000"}},
        "text": [str(h) for h in run.labels], "textposition": _outward(run.lights),
        "textfont": {"size": 16, "color": colours},
        "name": "light", "showlegend": True, "hoverinfo": "skip",
    })
    if not robot_shapes_:
        pose = robot_pose(run, t)
        traces.append({
            "type": "scatter", "mode": "markers", "x": pose["x"], "y": pose["y"],
            "marker": {"symbol": "triangle-up", "size": 17, "angle": pose["angle"], "color": colours,
                       "line": {"width": 2, "color": "#000"}},
            "name": "robot at t", "showlegend": True, "hoverinfo": "skip",
        })

    layout = {
        "template": NO_TEMPLATE, "font": FONT,
        "margin": {"l": 60, "r": 10, "t": 10, "b": 50}, "showlegend": False,
        "xaxis": _axis("x", range=[x0, x1], constrain="domain", zeroline=False),
        "yaxis": _axis("y", range=[y0, y1], scaleanchor="x", scaleratio=1, constrain="domain",
                       zeroline=False),
        "hovermode": "closest", "dragmode": dragmode, "uirevision": "arena",
        "plot_bgcolor": "#ffffff", "paper_bgcolor": "#ffffff",
        "clickmode": "event",
    }
    # the robots (if drawn as shapes) first: shape i is light i's, for the page that moves them
    layout["shapes"] = robot_shapes(run, t) if robot_shapes_ else []
    layout["images"] = [dict(drawn["facing"])] if drawn["facing"] else []  # a copy: the run keeps its own
    return _figure(traces, layout, as_dict)


def _arena_lines(run, tolerance: float, n_triangles: int) -> dict:
    """What the arena draws of a run whatever the focus and the time, remembered with the run
    (:func:`selfcause.memo.derived`): its view (bounds), each light's line (the samples it
    needs to stay within ``tolerance`` of the view's side; x, y and t as
    :class:`~selfcause.figures_style.PlainArray`), its facing triangles (:func:`facing_image`), and contiguous
    copies of x and y (n_lights, n_samples)."""
    def make():
        # contiguous copies: the columns are strided views of the run, slow to scan more than once
        xs, ys = np.ascontiguousarray(run.column("x")), np.ascontiguousarray(run.column("y"))
        xs.flags.writeable = ys.flags.writeable = False  # shared by every figure of this run
        alpha = run.column("alpha")
        n_lights, n_samples = xs.shape
        x0, x1, y0, y1 = _arena_bounds([xs, run.lights[:, 0]], [ys, run.lights[:, 1]])
        kept = simplify_rows(xs, ys, tolerance * (x1 - x0))  # the lines in parallel
        lines = [(PlainArray(xs[i, index], 5), PlainArray(ys[i, index], 5), PlainArray(run.t[index], 3))
                 for i, index in enumerate(kept)]
        # Facing triangles every `every` samples: one path per light in one image under the lines,
        # the size they have on screen kept as the view grows.
        every = max(1, round((n_samples - 1) / max(1, n_triangles)))
        k = np.arange(every, n_samples, every)
        scale = (x1 - x0) / (2 * ARENA_HALF)
        paths = [facing_triangles(xs[i, k], ys[i, k], alpha[i, k], scale) for i in range(n_lights)]
        colours = [light_colour(h) for h in run.labels]
        facing = facing_image(paths, colours, (x0, x1, y0, y1)) if k.size else None
        return {"x": xs, "y": ys, "bounds": (x0, x1, y0, y1), "lines": lines, "facing": facing}

    return derived(run, ("arena lines", float(tolerance), int(n_triangles)), make)


def timeseries_figure(run, light: int = 0, *, genome=None, t: float = 0.0,
                      max_points: int = 300, as_dict: bool = False) -> go.Figure | dict:
    """One light's sensorimotor time series (the paper's Figures 2, 3, 7, 10, 12).

    Rows, top to bottom: the left sensor and the right sensor (environmental
    stimulation s, interference ψ, mixed input s′ = λψ + (1 − λ)s); the motors
    m_L, m_R and the net m_L + m_R; the neuron outputs σ(y_i + β_i) as a heatmap
    (the states y_i if no genome is given). A dotted vertical line (layout shape
    0) marks time ``t``; under the sigmoid interference, dashed lines on the motor row mark
    |m| = p, its threshold (:func:`sigmoid_threshold_shapes`).

    Each line keeps the samples it needs to stay within :data:`SERIES_TOLERANCE` pixels of all of
    them on a plot of :data:`SERIES_PIXELS`; the neuron heatmap has about ``max_points`` columns.
    as_dict: the figure as the dict plotly.js draws, not a Figure (faster, for a page).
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
        "legend": {"orientation": "h", "x": 0, "y": 1.0, "yanchor": "bottom", "font": {"size": 14},
                   "entrywidth": 0.36, "entrywidthmode": "fraction"},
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


def raincloud(runs: dict, *, squared: bool = False, window=(20.0, 50.0)) -> go.Figure:
    """Rainclouds of the motor activity of several runs (the paper's Figures 5 and 8).

    runs: {label: Trajectories} in display order, each pooled over its lights within
    ``window`` (the paper's 20 ≤ t ≤ 50, so the runs must last at least until its end);
    squared=True shows ψ = m² instead of m.
    """
    from .analysis import motor_samples
    from .figures_analysis import raincloud_figure

    if not runs:
        raise ValueError("runs: give at least one {label: Trajectories}")
    samples = {str(label): motor_samples(run, window, squared=squared) for label, run in runs.items()}
    return raincloud_figure(samples, squared=squared, window=window)
