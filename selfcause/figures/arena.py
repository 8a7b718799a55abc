"""The arena figure (the paper's Figure 1): every trajectory, the lights, the robot at time t.

Each light and its trajectory share a colour; facing triangles along each line (one layout image,
:mod:`selfcause.figures.poses`), a star at the end of the evolution trial, equal axis scales.
"""

from __future__ import annotations

import math

import numpy as np
import plotly.graph_objects as go

from selfcause.core.memo import derived
from selfcause.figures.poses import facing_image, facing_triangles, robot_pose, robot_shapes, sample_at
from selfcause.figures.style import FONT, NO_TEMPLATE, PlainArray, _axis, _figure, light_colour
from selfcause.kernels.thinning import simplify_rows

__all__ = ["ARENA_HALF", "ARENA_ROBOT_TRACE", "ARENA_STEP", "ARENA_TOLERANCE", "arena_figure",
           "trajectory_style"]

ARENA_ROBOT_TRACE = -1
"""The robot-at-time-t trace is the arena figure's last trace
(see :func:`~selfcause.figures.poses.robot_pose`)."""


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


ARENA_TOLERANCE = 1 / 2000
"""How far (a fraction of the arena view's side) a drawn trajectory may stray from the recorded
one: a third of a pixel on a 600-pixel arena (:func:`selfcause.kernels.thinning.simplify`)."""


def arena_figure(run, *, star_time: float | None = 10.0, t: float = 0.0, focus: int | None = None,
                 tolerance: float = ARENA_TOLERANCE, n_triangles: int = 40, robot_shapes_: bool = False,
                 dragmode: str = "pan", as_dict: bool = False) -> go.Figure | dict:
    """The trajectories of a run in the arena (the paper's Figure 1), without a legend.

    Each light and its trajectory share a colour and the light is labelled
    with its number; the symbols (▲ facing, ★ end of the evolution trial,
    ● light, large ▲ robot at time t) are for the page to explain.

    run: a :class:`selfcause.model.sim.Trajectories`. star_time: the evolution trial
    duration, where a star marks each trajectory (none if the run is shorter,
    or None). t: where the robot is drawn (the last trace, see
    :data:`ARENA_ROBOT_TRACE`). focus: index of a light to draw thicker.
    Traces: light i's trajectory is trace i, then the star, the lights and the robot; the facing
    triangles are one layout image (:func:`~selfcause.figures.poses.facing_image`; ``facing_paths``
    reads it back). robot_shapes_: draw the robot as layout shapes 0..n-1
    (:func:`~selfcause.figures.poses.robot_shapes`) instead of the last trace, for a page that
    moves them. Each line keeps the samples it needs to stay within ``tolerance`` (a fraction of
    the view's side) of all of them; about ``n_triangles`` facing triangles are drawn along each.
    dragmode: what a drag does (Explore zooms; its clicks place a light, assets/arena_click.js).
    as_dict: the figure as the dict plotly.js draws, not a Figure (faster, for a page); its arrays
    go as JSON lists (:class:`~selfcause.figures.style.PlainArray`), so a Patch that only restyles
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
    (:func:`selfcause.core.memo.derived`): its view (bounds), each light's line (the samples it
    needs to stay within ``tolerance`` of the view's side; x, y and t as
    :class:`~selfcause.figures.style.PlainArray`), its facing triangles (``facing_image``), and contiguous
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
