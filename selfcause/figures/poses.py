"""The robot in the arena: where it is at a time, its triangles as SVG paths, and its poses for a page.

:func:`robot_pose` and :func:`robot_shapes` place the robot on every light at time t;
:func:`facing_triangles` and :func:`facing_image` draw the small triangles along a trajectory as one
layout image; :func:`pose_table` packs the poses of a whole run for the page to move the robot itself.
"""

from __future__ import annotations

import base64
import math
import re

import numpy as np

from selfcause.core.memo import derived
from selfcause.figures.style import light_colour

__all__ = ["FACING_TRIANGLE", "ROBOT_TRIANGLE", "facing_image", "facing_paths", "facing_triangles",
           "pose_table", "robot_path", "robot_pose", "robot_shapes", "sample_at", "triangles_path"]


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


ROBOT_TRIANGLE = ((0.34, 0.0), (-0.22, 0.22), (-0.22, -0.22))
"""The robot drawn as a shape: a triangle pointing along its facing, in model units (body frame,
forward along +x; the body's radius is 0.25), so it keeps its size in the arena when zoomed."""


FACING_TRIANGLE = ((0.12, 0.0), (-0.08, 0.1), (-0.08, -0.1))
"""A facing triangle along a trajectory, in model units (body frame, forward along +x), in an arena
view of half-side :data:`~selfcause.figures.arena.ARENA_HALF`; a larger view scales it up to keep
its size on screen."""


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
