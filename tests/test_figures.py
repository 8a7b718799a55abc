"""Tests of selfcause.figures: figures checked as objects (traces, data, axes), not as JSON text."""

from __future__ import annotations

import base64
import json
import math
import re
from pathlib import Path

import numpy as np
import plotly.graph_objects as go
import pytest
from conftest import distance_to_polyline

from selfcause import figures
from selfcause.core.params import DEFAULT_PARAMS, INPUT_NEURONS
from selfcause.figures import style as figures_style
from selfcause.genomes.types import Genome
from selfcause.model.sim import Condition, simulate


@pytest.fixture(scope="module")
def genome():
    rng = np.random.default_rng(3)
    weights = rng.uniform(-5, 5, (10, 10))
    weights[list(INPUT_NEURONS)] = 0.0
    return Genome.from_arrays(rng.uniform(0.2, 3, 10), np.clip(-0.5 * weights.sum(1), -5, 5), weights)


@pytest.fixture(scope="module")
def run(genome):
    return simulate(genome, "clock", Condition("squared", 0.5, 20.0))


def lines(fig):
    return [t for t in fig.data if t.type == "scatter" and t.mode == "lines"]


def by_name(fig, name):
    return next(t for t in fig.data if t.name == name)


def test_arena_has_one_line_per_light_in_its_colour(run):
    fig = figures.arena_figure(run, star_time=10.0, t=5.0)
    trajectories = lines(fig)
    assert len(trajectories) == 12
    assert [t.name for t in trajectories] == [f"light {h}" for h in range(1, 13)]
    assert [t.line.color for t in trajectories] == list(figures.LIGHT_COLOURS)
    first = trajectories[0]
    assert first.x[0] == 0
    assert first.y[0] == 0
    assert np.isclose(first.x[-1], run.column("x")[0, -1], atol=1e-5)
    lights = by_name(fig, "light")
    assert np.allclose(lights.x, run.lights[:, 0])
    assert np.allclose(lights.y, run.lights[:, 1])
    assert list(lights.marker.color) == list(figures.LIGHT_COLOURS)


def test_arena_axes_are_equal_and_titled(run):
    fig = figures.arena_figure(run)
    assert fig.layout.yaxis.scaleanchor == "x"
    assert fig.layout.yaxis.scaleratio == 1
    x0, x1 = fig.layout.xaxis.range
    y0, y1 = fig.layout.yaxis.range
    assert math.isclose(x1 - x0, y1 - y0)
    assert x0 <= run.column("x").min()
    assert x1 >= run.column("x").max()
    assert fig.layout.xaxis.title.text == "x"
    assert fig.layout.yaxis.title.text == "y"


def test_star_marks_the_end_of_the_evolution_trial(run, genome):
    fig = figures.arena_figure(run, star_time=10.0)
    star = by_name(fig, "t = 10 (evolution T)")
    k = round(10.0 / DEFAULT_PARAMS.dt)
    assert run.t[k] == pytest.approx(10.0)
    assert np.allclose(star.x, run.column("x")[:, k], atol=1e-5)
    assert np.allclose(star.y, run.column("y")[:, k], atol=1e-5)
    assert star.marker.symbol == "star"
    # a run shorter than the evolution trial has no star
    short = simulate(genome, "clock", Condition("none", 0.0, 5.0))
    assert not any(t.marker.symbol == "star" for t in figures.arena_figure(short, star_time=10.0).data
                   if t.type == "scatter" and t.mode == "markers")


def _triangles(path: str) -> np.ndarray:
    """A facing shape's triangles as an array (triangle, corner, x/y)."""
    parts = [p for p in path.split("Z") if p]
    return np.array([[[float(v) for v in c.split(",")] for c in p[1:].split("L")] for p in parts])


def test_facing_triangles_point_along_alpha(run):
    fig = figures.arena_figure(run, n_triangles=20)
    assert not fig.layout.shapes  # one image, not shapes: plotly places it without parsing it
    (image,) = fig.layout.images
    assert (image.layer, image.xref, image.yref, image.sizing) == ("below", "x", "y", "stretch")
    x0, x1 = fig.layout.xaxis.range  # it covers the view, its top left corner at (x0, y1)
    y0, y1 = fig.layout.yaxis.range
    assert (image.x, image.y, image.sizex, image.sizey) == (x0, y1, x1 - x0, y1 - y0)
    facing = figures.facing_paths(fig)
    # a path per light, in its colour
    assert [colour for colour, _ in facing] == [figures.light_colour(h) for h in run.labels]
    assert figures.facing_paths(figures.arena_figure(run, n_triangles=20, as_dict=True)) == facing
    every = max(1, round((run.t.size - 1) / 20))
    k = np.arange(every, run.t.size, every)
    triangles = _triangles(facing[0][1])
    # the SVG's view box is the view with y flipped (the paths flipped too), so a point of the data
    # lands where plotly's axes put it: (x - x0) / width across, (y1 - y) / height down
    svg = base64.b64decode(image.source.split(",", 1)[1]).decode()
    box = [float(v) for v in re.search(r'viewBox="([^"]+)"', svg).group(1).split()]
    assert 'transform="scale(1,-1)"' in svg
    assert 'preserveAspectRatio="none"' in svg
    px, py = triangles[0, 0]
    assert (px - box[0]) / box[2] == pytest.approx((px - x0) / (x1 - x0))
    assert (-py - box[1]) / box[3] == pytest.approx((y1 - py) / (y1 - y0))
    assert 15 <= len(triangles) <= 25
    assert len(triangles) == k.size
    x, y, alpha = (run.column(c)[0, k] for c in ("x", "y", "alpha"))
    # the tip (corner 0) lies ahead of the pose along its facing α; the base corners behind it
    tip = triangles[:, 0] - np.column_stack([x, y])
    assert np.allclose(np.arctan2(tip[:, 1], tip[:, 0]), np.arctan2(np.sin(alpha), np.cos(alpha)), atol=0.02)
    x0, x1 = fig.layout.xaxis.range  # a view larger than ±ARENA_HALF draws them larger
    scale = (x1 - x0) / (2 * figures.ARENA_HALF)
    assert np.allclose(np.hypot(tip[:, 0], tip[:, 1]), scale * figures.FACING_TRIANGLE[0][0], atol=2e-3)


def test_facing_triangles_keep_their_size_on_screen_as_the_view_grows():
    small = _triangles(figures.facing_triangles([0.0], [0.0], [0.0]))
    large = _triangles(figures.facing_triangles([0.0], [0.0], [0.0], scale=2.0))
    assert np.allclose(large, 2 * small)


def test_robot_trace_is_last_and_follows_time(run):
    fig = figures.arena_figure(run, t=7.5)
    robot = fig.data[figures.ARENA_ROBOT_TRACE]
    assert robot.name == "robot at t"
    k = figures.sample_at(run, 7.5)
    assert run.t[k] == pytest.approx(7.5)
    assert np.allclose(robot.x, run.column("x")[:, k])
    pose = figures.robot_pose(run, 7.5)
    assert pose["t"] == pytest.approx(7.5)
    assert pose["x"] == list(robot.x)
    assert figures.sample_at(run, -3) == 0
    assert figures.sample_at(run, 1e9) == run.t.size - 1


def test_arena_lines_stay_within_their_tolerance_of_every_sample(run):
    fig = figures.arena_figure(run)
    (x0, x1), line = fig.layout.xaxis.range, by_name(fig, "light 5")
    assert len(line.x) < run.t.size / 5  # thinned for drawing
    # every recorded sample lies within the tolerance of the drawn polyline
    xs, ys = run.column("x")[4], run.column("y")[4]
    px, py = np.asarray(line.x, dtype=float), np.asarray(line.y, dtype=float)
    assert distance_to_polyline(xs, ys, px, py).max() <= figures.ARENA_TOLERANCE * (x1 - x0) + 1e-5
    # each point's hover time is its sample's
    k = np.rint(np.asarray(line.customdata, dtype=float) / (run.t[1] - run.t[0])).astype(int)
    assert np.allclose(px, xs[k], atol=1e-5)
    assert np.allclose(line.customdata, run.t[k], atol=1e-5)


def test_a_figure_as_a_dict_is_what_its_figure_sends(run, genome):
    """The dict a page sends is the Figure's JSON as Dash sends it: same traces, layout and numbers."""
    from plotly.io.json import to_json_plotly  # what Dash serialises a callback's outputs with

    for build in (lambda **o: figures.arena_figure(run, t=3.0, focus=2, robot_shapes_=True, **o),
                  lambda **o: figures.timeseries_figure(run, 3, genome=genome, t=2.0, **o)):
        as_figure = _numbers(json.loads(to_json_plotly(build())))
        as_dict = _numbers(json.loads(to_json_plotly(build(as_dict=True))))
        assert as_dict == as_figure


def test_the_arena_sends_its_data_as_lists_so_a_restyle_keeps_it(run):
    """plotly.js decodes a typed array anew at each redraw and then finds the data changed; the
    arena's arrays go as JSON lists, which a Patch of the figure leaves as they are in the page."""
    from plotly.io.json import to_json_plotly

    sent = json.loads(to_json_plotly(figures.arena_figure(run, robot_shapes_=True, as_dict=True)))
    assert "bdata" not in json.dumps(sent)
    line = sent["data"][0]
    assert isinstance(line["x"], list)
    assert len(line["x"]) == len(line["y"]) == len(line["customdata"]) > 10
    assert all(len(repr(v)) <= 9 for v in line["x"])  # rounded: short numbers in the JSON


def _numbers(value):
    """A figure's JSON with every array as a list of its numbers, whether it was sent as a typed
    array or (a PlainArray) as a list."""
    from pages_app import _decoded

    def listed(v):
        if isinstance(v, np.ndarray):
            return v.tolist()
        if isinstance(v, dict):
            return {k: listed(x) for k, x in v.items()}
        return [listed(x) for x in v] if isinstance(v, list) else v

    return listed(_decoded(value))


def test_decimation_keeps_the_ends():
    index = figures.decimation(5001, 1500)
    assert index[0] == 0
    assert index[-1] == 5000
    assert len(index) <= 1502
    assert list(figures.decimation(3, 1500)) == [0, 1, 2]


def _samples(run, trace) -> np.ndarray:
    """The recorded sample of each point of a thinned line (its x is that sample's time)."""
    k = np.rint(np.asarray(trace.x, dtype=float) / (run.t[1] - run.t[0])).astype(int)
    assert np.allclose(trace.x, run.t[k], atol=1e-5)
    return k


def test_timeseries_rows_hold_the_recorded_columns(run, genome):
    light = 11
    fig = figures.timeseries_figure(run, light, genome=genome, t=4.0, max_points=10_000)
    env = [t for t in fig.data if t.name == "s (environment)"]
    assert [t.yaxis for t in env] == ["y", "y2"]
    assert np.allclose(env[0].y, run.column("env_left")[light, _samples(run, env[0])], atol=1e-5)
    assert np.allclose(env[1].y, run.column("env_right")[light, _samples(run, env[1])], atol=1e-5)
    psi = [t for t in fig.data if t.name == "ψ (interference)"]
    assert np.allclose(psi[1].y, run.column("psi_right")[light, _samples(run, psi[1])], atol=1e-5)
    mixed = [t for t in fig.data if t.name == "s′ (mixed input)"]
    lam = run.condition.lam
    expected = lam * run.column("psi_left")[light] + (1 - lam) * run.column("env_left")[light]
    assert np.allclose(mixed[0].y, expected[_samples(run, mixed[0])], atol=1e-5)
    net = next(t for t in fig.data if "net" in t.name)
    both = run.column("motor_left")[light] + run.column("motor_right")[light]
    assert np.allclose(net.y, both[_samples(run, net)], atol=1e-5)
    neurons = next(t for t in fig.data if t.type == "heatmap")
    expected = 1 / (1 + np.exp(-(run.column("n3")[light] + genome.bias[3])))
    assert np.allclose(np.asarray(neurons.z)[3], expected, atol=1e-5)  # max_points above the samples
    assert fig.layout.xaxis.title.text == "time (model units)"
    assert fig.layout.shapes[0].x0 == 4.0
    assert fig.layout.shapes[0].yref == "paper"


def test_the_motor_row_marks_the_sigmoid_threshold_only_under_the_sigmoid(run, genome):
    assert len(figures.timeseries_figure(run, 0).layout.shapes) == 1  # squared: the time cursor only
    sigmoid = simulate(genome, "clock", Condition("sigmoid", 0.5, 2.0))
    shapes = figures.timeseries_figure(sigmoid, 0, t=1.0).layout.shapes
    p = DEFAULT_PARAMS.sigmoid_p
    assert shapes[0].x0 == 1.0
    assert shapes[0].yref == "paper"
    assert [(s.y0, s.y1, s.yref, s.xref) for s in shapes[1:]] == [(p, p, "y3", "x domain"),
                                                                  (-p, -p, "y3", "x domain")]
    other = DEFAULT_PARAMS._replace(sigmoid_p=0.3)
    shifted = simulate(genome, "clock", Condition("sigmoid", 0.5, 2.0, params=other))
    assert [s.y0 for s in figures.timeseries_figure(shifted, 0).layout.shapes[1:]] == [0.3, -0.3]


def test_raincloud_titles_say_what_is_plotted():
    from selfcause.figures.analysis import raincloud_titles

    assert raincloud_titles() == ("left motor m<sub>L</sub>", "right motor m<sub>R</sub>")
    assert raincloud_titles(True)[0] == "ψ(m<sub>L</sub>) = m<sub>L</sub>²<br>for every solution"
    assert raincloud_titles(psi_names={"a": "sigmoid"})[1] == "ψ(m<sub>R</sub>) under sigmoid"
    assert raincloud_titles(psi_names={"a": "sigmoid", "b": "none"})[0] == \
        "ψ(m<sub>L</sub>) under each<br>solution's own function"


def test_pose_table_places_the_robot_as_the_run_does(run):
    """The page moves the robot from these poses: int16 in steps small enough to be exact on screen."""
    import base64

    table = figures.pose_table(run)
    stride = round(0.05 / (run.t[1] - run.t[0]))
    k = np.arange(0, run.t.size, stride)
    assert table["n"] == k.size
    assert table["lights"] == len(run.labels)
    assert table["dt"] == pytest.approx(0.05)

    def decoded(name, unit):
        values = np.frombuffer(base64.b64decode(table[name]), dtype="<i2") * table[unit]
        return values.reshape(table["lights"], table["n"])

    reach = max(np.abs(run.column("x")).max(), np.abs(run.column("y")).max())
    assert table["xy_step"] <= reach / 32000
    for name in ("x", "y"):
        assert np.abs(decoded(name, "xy_step") - run.column(name)[:, k]).max() <= table["xy_step"] / 2 + 1e-9
    turn = decoded("alpha", "alpha_step") - run.column("alpha")[:, k]
    assert np.abs(np.angle(np.exp(1j * turn))).max() < 1e-4  # the same facing, modulo a full turn
    assert len(base64.b64decode(table["x"])) == 2 * table["lights"] * table["n"]


def test_timeseries_heatmap_columns_are_evenly_spaced_and_cover_the_run(run):
    """Evenly spaced columns let plotly draw the heatmap as one image pixel per cell (its "fast"
    drawing, spacing equal within 1 %) rather than cell by cell; they still cover the whole run."""
    for n_points in (300, 500, 77):
        heat = next(t for t in figures.timeseries_figure(run, 0, max_points=n_points).data
                    if t.type == "heatmap")
        x = np.asarray(heat.x, dtype=float)
        steps = np.diff(x)
        assert len(x) <= n_points + 1
        assert np.all(np.abs(steps - steps.mean()) <= steps.mean() / 100)
        assert x[0] == 0.0
        assert run.t[-1] - x[-1] < steps.mean()
        assert np.asarray(heat.z).shape == (10, len(x))


def test_timeseries_lines_are_thinned_to_a_fraction_of_a_pixel(run):
    fig = figures.timeseries_figure(run, 0, max_points=500)
    assert len(next(t for t in fig.data if t.type == "heatmap").x) <= 502
    width, height = figures.SERIES_PIXELS
    for trace in (t for t in fig.data if t.type == "scatter"):
        assert len(trace.x) < run.t.size / 3, trace.name  # far fewer points than samples
        # every sample within the tolerance of the line, on a plot of SERIES_PIXELS
        axis = fig.layout["yaxis" + trace.yaxis[1:]]
        y_span = 4.1 if trace.yaxis == "y3" else np.ptp(axis.range) / 1.1  # _padded adds 10 %
        column = _full_column(run, trace)
        k = _samples(run, trace)
        scale_x, scale_y = width / run.t[-1], height / y_span
        error = distance_to_polyline(run.t * scale_x, column * scale_y, run.t[k] * scale_x,
                                      np.asarray(trace.y, dtype=float) * scale_y)
        assert error.max() <= figures.SERIES_TOLERANCE + 1e-3, trace.name


def _full_column(run, trace) -> np.ndarray:
    side = "left" if trace.yaxis == "y" else "right"
    names = {"s (environment)": f"env_{side}", "ψ (interference)": f"psi_{side}",
             "s′ (mixed input)": f"input_{side}"}
    if trace.name in names:
        return run.column(names[trace.name])[0]
    left, right = run.column("motor_left")[0], run.column("motor_right")[0]
    return {"left": left, "right": right}.get(trace.name.split("(")[1].split()[0], left + right)


def test_interference_curves_are_the_models():
    m = np.array([-1.0, -0.5, 0.0, 0.3, 1.0])
    assert np.all(figures.interference_curves("none", m) == 0)
    assert np.allclose(figures.interference_curves("squared", m), m**2)
    sig = figures.interference_curves("sigmoid", m)
    assert sig[1] == pytest.approx(0.5)
    assert sig[0] > 0.99
    assert sig[2] < 1e-10
    with pytest.raises(ValueError, match="not a function of m alone"):
        figures.interference_curves("sinusoidal", m)


def test_interference_figure_shows_the_mixed_input():
    fig = figures.interference_figure(lam=0.25, s=0.4)
    squared = by_name(fig, "squared")
    assert np.allclose(squared.y, 0.25 * np.asarray(squared.x) ** 2 + 0.75 * 0.4)
    none = by_name(fig, "none")
    assert np.allclose(none.y, 0.75 * 0.4)
    # sinusoidal: with the example m(t), ψ = (sin c + 1)/2, ċ = (b + |m|) r_f
    psi = by_name(fig, "ψ(t)")
    motor = by_name(fig, "motor m(t)")
    t = np.asarray(psi.x)
    rate = (DEFAULT_PARAMS.sine_base + np.abs(np.asarray(motor.y))) * DEFAULT_PARAMS.sine_rate
    c = np.concatenate([[0.0], np.cumsum(rate[:-1] * np.diff(t))])
    assert np.allclose(psi.y, (np.sin(c) + 1) / 2)


def test_sinusoidal_history_at_rest_runs_at_the_base_rate():
    t = np.linspace(0, 5, 501)
    psi = figures._sinusoidal_history(t, np.zeros_like(t), DEFAULT_PARAMS)
    c = DEFAULT_PARAMS.sine_base * DEFAULT_PARAMS.sine_rate * t
    assert np.allclose(psi, (np.sin(c) + 1) / 2)


def test_robot_figure_places_the_sensors_at_plus_minus_pi_over_3():
    fig = figures.robot_figure()
    r = DEFAULT_PARAMS.radius
    left, right = by_name(fig, "left sensor"), by_name(fig, "right sensor")
    assert left.x[0] == pytest.approx(r * math.cos(math.pi / 2 + math.pi / 3))
    assert right.y[0] == pytest.approx(r * math.sin(math.pi / 2 - math.pi / 3))
    assert fig.layout.yaxis.scaleanchor == "x"


def test_genome_figure_shows_the_weights_tau_and_bias(genome):
    fig = figures.genome_figure(genome)
    heat = fig.data[0]
    assert heat.type == "heatmap"
    assert np.array_equal(np.asarray(heat.z), genome.weights)
    assert list(heat.y) == [figures.neuron_label(i) for i in range(10)]
    assert fig.layout.yaxis.type == "category"
    assert np.array_equal(by_name(fig, "τ").x, genome.tau)
    assert np.array_equal(by_name(fig, "β").x, genome.bias)


def test_light_colours_are_distinct_and_wrap():
    assert len(set(figures.LIGHT_COLOURS)) == 12
    assert figures.light_colour(13) == figures.light_colour(1)


def test_every_figure_passes_plotly_validation(monkeypatch, run, genome):
    """Built fast without validation in the app; here every property is checked against plotly's schema."""
    monkeypatch.setattr(figures_style, "_VALIDATE", True)
    built = [
        figures.arena_figure(run, focus=3, t=2.0, robot_shapes_=True),
        figures.timeseries_figure(run, 2, genome=genome),
        figures.timeseries_figure(run, 2),
        figures.interference_figure(0.5, 0.2),
        figures.robot_figure(),
        figures.genome_figure(genome),
        figures.raincloud({"squared": run}),
    ]
    assert all(isinstance(f, go.Figure) and f.data for f in built)


def test_no_figure_carries_plotlys_default_template(run, genome):
    """Its axes turn automargin on, which makes plotly.js draw a figure twice: the look is set property by
    property instead (a raincloud turns automargin on for its names alone, test_rainclouds_draw_once...)."""
    from selfcause.census import read_census
    from selfcause.core.paths import shipped_census_dir
    from selfcause.figures.analysis import fitness_figure, probe_figure, robustness_figure
    from selfcause.figures.census import label_counts_figure, label_share_grid, threshold_scatter

    census = read_census(shipped_census_dir() / "census.csv")
    built = {
        "arena": figures.arena_figure(run), "series": figures.timeseries_figure(run, 2, genome=genome),
        "interference": figures.interference_figure(0.5, 0.2), "robot": figures.robot_figure(),
        "genome": figures.genome_figure(genome), "raincloud": figures.raincloud({"squared": run}),
        "probe": probe_figure({"A": run}, genome),
        "fitness": fitness_figure([{"generation": 0, "best": 1.0, "median": 2.0}]),
        "robustness": robustness_figure({"squared": ([0.0, 0.5], [1.0, 0.5], [3, 12])}),
        "counts": label_counts_figure(census), "scatter": threshold_scatter(census),
        "grid": label_share_grid(census),
    }
    with_one = [name for name, fig in built.items() if fig.to_dict()["layout"].get("template")]
    assert with_one == []
    automargins = [axis for axis, value in built["raincloud"].to_dict()["layout"].items()
                   if isinstance(value, dict) and value.get("automargin")]
    assert automargins == ["xaxis", "xaxis2"]


def test_library_figures_print_save_and_show_from_plain_python(tmp_path):
    """run.plot() and run.plot_timeseries() outside Jupyter: repr, write_html, to_html and show (issue 24)."""
    import subprocess
    import sys

    script = (
        "import plotly.io as pio\n"
        "from selfcause import load_genome, simulate\n"
        "run = simulate(load_genome('data/populations/squared.json'), 'clock', interference='squared',\n"
        "               lam=0.5, duration=5)\n"
        "for i, fig in enumerate((run.plot(), run.plot_timeseries(11))):\n"
        f"    fig.write_html(r'{tmp_path}/fig%d.html' % i)\n"
        "    assert pio.to_html(fig, include_plotlyjs=False).count('Plotly.newPlot') == 1\n"
        "    assert 'Figure' in repr(fig)\n"
        "    pio.renderers.default = 'json'\n"
        "    fig.show()\n"
    )
    done = subprocess.run([sys.executable, "-c", script], capture_output=True, text=True, timeout=300,
                          cwd=Path(__file__).resolve().parent.parent)
    assert done.returncode == 0, done.stderr
    for i in (0, 1):
        assert (tmp_path / f"fig{i}.html").stat().st_size > 10_000
