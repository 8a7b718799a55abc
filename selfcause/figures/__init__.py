"""The figures by name, one namespace for notebooks and pages; and the rainclouds of several runs.

Pure functions from results to plotly Figures (no dash here), each written in the module of its job:

* :func:`arena_figure` (arena.py): every trajectory with facing triangles, a star at the
  end of the evolution trial, the lights as circles in their trajectory's colour, the robot at
  time t, equal axis scales (the paper's Figure 1); the robot's poses and triangles (robot_pose,
  robot_shapes, facing_triangles, facing_image, pose_table) are poses.py.
* :func:`timeseries_figure` (series.py): one light's sensors (environment s, interference ψ,
  mixed input s′), motors (m_L, m_R and the net m_L + m_R) and neuron outputs
  σ(y + β), with a time cursor (the paper's Figures 2, 3, 7, 10, 12).
* :func:`robot_figure`, :func:`interference_figure`: the Model page's drawing of
  the robot and its ψ(m) curves (the paper's Figure 4), and :func:`genome_figure`:
  a genome's weights as a heatmap, with τ and β (these three live in model.py;
  the colours, font and axis styling every figure shares in style.py).
* :func:`raincloud` (here): motor (or ψ = m²) distributions of several runs (the paper's Figures 5, 8).

Colours: :data:`LIGHT_COLOURS` gives light h of the clock (and light h of any
other set) the same colour in every figure. Time is in model units; lengths are
in the model's (arbitrary) unit, in which the robot's radius is 0.25.
"""

from __future__ import annotations

import plotly.graph_objects as go

from selfcause.figures.arena import ARENA_HALF as ARENA_HALF
from selfcause.figures.arena import ARENA_ROBOT_TRACE, arena_figure, trajectory_style
from selfcause.figures.arena import ARENA_TOLERANCE as ARENA_TOLERANCE
from selfcause.figures.model import INTERFERENCE_NAMES as INTERFERENCE_NAMES
from selfcause.figures.model import _sinusoidal_history as _sinusoidal_history
from selfcause.figures.model import genome_figure, interference_curves, interference_figure, robot_figure
from selfcause.figures.poses import FACING_TRIANGLE as FACING_TRIANGLE
from selfcause.figures.poses import (
    facing_image,
    facing_paths,
    facing_triangles,
    pose_table,
    robot_path,
    robot_pose,
    robot_shapes,
    sample_at,
)
from selfcause.figures.series import SERIES_PIXELS as SERIES_PIXELS
from selfcause.figures.series import SERIES_TOLERANCE as SERIES_TOLERANCE
from selfcause.figures.series import sigmoid_threshold_shapes, timeseries_figure
from selfcause.figures.style import LIGHT_COLOURS, decimation, light_colour, neuron_label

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


def raincloud(runs: dict, *, squared: bool = False, window=(20.0, 50.0)) -> go.Figure:
    """Rainclouds of the motor activity of several runs (the paper's Figures 5 and 8).

    runs: {label: Trajectories} in display order, each pooled over its lights within
    ``window`` (the paper's 20 ≤ t ≤ 50, so the runs must last at least until its end);
    squared=True shows ψ = m² instead of m.
    """
    from selfcause.analysis.paper import motor_samples
    from selfcause.figures.analysis import raincloud_figure

    if not runs:
        raise ValueError("runs: give at least one {label: Trajectories}")
    samples = {str(label): motor_samples(run, window, squared=squared) for label, run in runs.items()}
    return raincloud_figure(samples, squared=squared, window=window)
