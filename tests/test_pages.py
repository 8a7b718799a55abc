"""The pages' layouts and callbacks, called directly (no browser).

A page module needs an app before it is imported, so the shell's create_app()
is built once here (it loads pages/ the way the running app does).
"""

from __future__ import annotations

import json
import re
from functools import partial
from pathlib import Path

import numpy as np
import pytest
from conftest import served_genome as random_genome  # the served solutions
from dash import Patch, no_update
from pages_app import _app, find, text_of, upload_contents, with_figures

ROOT = Path(__file__).resolve().parent.parent

pytestmark = pytest.mark.usefixtures("store")  # every test: its own shipped folder and user store

explore, library_page, model, state = _app()


def update_view(*values):
    """Explore's main callback, its figures as Figures."""
    return with_figures(explore.view_outputs(*values), "arena", "series")


CLOCK = ["ancestor", "none", 0.0, 20.0, "clock", 1.5, 1.5, 12]


# --- Explore -------------------------------------------------------------------------


def test_explore_layout_defaults_to_the_ancestor_on_the_clock():
    page = explore.layout()
    assert find(page, "ex-solution").value == "ancestor"
    assert find(page, "ex-lights").value == "clock"
    assert find(page, "ex-duration").value == 50.0
    assert text_of(find(page, "ex-url-message")) == ""


def test_explore_layout_reads_the_url():
    page = explore.layout(solution="squared", interference="sigmoid", lam="0.3", duration="20",
                          light="1,-2", focus="1", t="5")
    assert find(page, "ex-solution").value == "squared"
    assert find(page, "ex-interference").value == "sigmoid"
    assert find(page, "ex-lam").value == 0.3
    assert find(page, "ex-duration").value == 20.0
    assert find(page, "ex-lights").value == "one"
    assert (find(page, "ex-light-x").value, find(page, "ex-light-y").value) == (1.0, -2.0)
    assert find(page, "ex-focus").value == 1
    assert find(page, "ex-time").value == 5.0


@pytest.mark.parametrize(("query", "fragment"), [
    ({"lam": "1.5"}, "lam: must be between 0 and 1"),
    ({"duration": "0"}, "duration: must be > 0 and <= 200"),
    ({"duration": "5000"}, "duration: must be > 0 and <= 200"),
    ({"light": "nan,1"}, "light x: expected a finite number"),
    ({"light": "3"}, "light: expected x,y"),
    ({"interference": "cubic"}, "unknown kind 'cubic'"),
    ({"solution": "nope"}, "no solution called 'nope'"),
    ({"focus": "13"}, "no such light"),
    ({"t": "-1"}, "outside 0..50"),
])
def test_bad_url_values_show_a_message_and_fall_back(query, fragment):
    page = explore.layout(**query)
    shown = text_of(find(page, "ex-url-message"))
    assert fragment in shown
    assert "using" in shown
    defaults, _ = state.from_query({})
    got, _ = state.from_query(query)
    assert got == defaults


def test_state_round_trips_through_the_url():
    wanted = state.ExploreState("squared", "sinusoidal", 0.25, 30.0, "one", (-1.5, 2.0), 1, 3.5)
    query = wanted.to_query()
    parsed = dict(pair.split("=") for pair in query.lstrip("?").split("&"))
    got, problems = state.from_query(parsed)
    assert problems == []
    assert got == wanted


def test_the_callback_sends_what_only_shows_the_view_by_set_props(monkeypatch):
    """Seven values that only show what the view is go by dash.set_props (no loading state, no
    rerender when unchanged); the callback returns the rest, the same as view_outputs gives."""
    import plotly.utils

    sent = {}
    monkeypatch.setattr(explore.dash, "set_props",
                        lambda component, props: sent.setdefault(component, {}).update(props))
    as_json = partial(json.dumps, cls=plotly.utils.PlotlyJSONEncoder, sort_keys=True)
    out = explore.update_view(*CLOCK, 10.0)
    full = explore.view_outputs(*CLOCK, 10.0)
    assert set(out) == set(explore.VIEW)
    assert not set(out) & set(explore.SHOWN)
    assert as_json(out) == as_json({k: v for k, v in full.items() if k in explore.VIEW})
    assert len(explore.SHOWN) == 7
    for name, (component, prop) in explore.SHOWN.items():
        assert as_json(sent[component][prop]) == as_json(full[name]), name
    # a change that shows the same (a new focus) sends none of those that did not change
    sent.clear()
    explore.update_view(*CLOCK[:-1], 3, 10.0, "", *_no_extras(), full["view"])
    assert set(sent) == {explore.ID.series_title}


def test_update_view_draws_12_trajectories_and_their_time_series():
    out = update_view(*CLOCK, 10.0)
    arena, series, msg = out["arena"], out["series"], out["message"]
    assert msg is None
    assert sum(1 for t in arena.data if t.type == "scatter" and t.mode == "lines") == 12
    assert series.layout.xaxis.title.text == "time (model units)"
    assert [o["value"] for o in out["focus_options"]] == list(range(1, 13))
    assert out["focus"] is no_update  # already light 12: a control is set only when it must change
    assert out["time"] is no_update
    assert out["time_max"] == 20.0  # the time slider's max
    assert out["query"].startswith("?solution=ancestor&interference=none&lam=0&duration=20&lights=clock")
    assert "Light 12 at (0, 3)" in text_of(out["series_title"])
    robots = arena.layout.shapes
    assert [r.fillcolor for r in robots] == [explore.figures.light_colour(h) for h in range(1, 13)]
    assert {r.layer for r in robots} == {"above"}  # the robot on each light, moved in the page by t
    assert len(explore.figures.facing_paths(arena)) == 12  # the facing triangles: one image
    poses = out["poses"]
    assert poses["lights"] == 12
    assert poses["n"] == 401
    assert poses["dt"] == pytest.approx(0.05)


def test_changing_lambda_or_the_function_changes_the_trajectories():
    def first_line(*values):
        arena = update_view(*values, 0.0)["arena"]
        return np.asarray(next(t for t in arena.data if t.name == "light 1").x)

    def same(a, b):
        return a.shape == b.shape and np.allclose(a, b)

    base = first_line(*CLOCK)
    with_lam = first_line("ancestor", "squared", 0.5, 20.0, "clock", 1.5, 1.5, 12)
    with_sine = first_line("ancestor", "sinusoidal", 0.5, 20.0, "clock", 1.5, 1.5, 12)
    assert same(base, first_line(*CLOCK))
    assert not same(base, with_lam)
    assert not same(with_lam, with_sine)


@pytest.mark.parametrize(("values", "fragment"), [
    (["ancestor", "none", 1.5, 20.0, "clock", 0, 0, 12], "lam: must be between 0 and 1"),
    (["ancestor", "none", None, 20.0, "clock", 0, 0, 12], "lam: enter a number"),
    (["ancestor", "none", 0.0, 0, "clock", 0, 0, 12], "duration: must be > 0"),
    (["ancestor", "none", 0.0, 201, "clock", 0, 0, 12], "duration: must be > 0 and <= 200"),
    (["ancestor", "none", 0.0, None, "clock", 0, 0, 12], "duration: enter a number"),
    (["ancestor", "none", 0.0, 20.0, "one", float("nan"), 0, 1], "light x: expected a finite number"),
    (["ancestor", "none", 0.0, 20.0, "one", None, 0, 1], "light: enter both x and y"),
    (["ancestor", "none", 0.0, 20.0, "one", 50, 0, 1], "light x: must be between -20 and 20"),
    (["ancestor", "cubic", 0.0, 20.0, "clock", 0, 0, 12], "unknown kind 'cubic'"),
    (["gone", "none", 0.0, 20.0, "clock", 0, 0, 12], "no solution called 'gone'"),
    ([None, "none", 0.0, 20.0, "clock", 0, 0, 12], "solution: pick one"),
])
def test_bad_values_are_refused_with_a_visible_message(values, fragment):
    out = update_view(*values, 0.0)
    assert out["arena"] is no_update
    assert out["series"] is no_update
    assert fragment in text_of(out["message"])
    assert "message-error" in out["message"].className


def test_an_unexpected_error_is_a_message_not_an_exception(monkeypatch):
    def boom(*args, **kwargs):
        raise RuntimeError("kaput")

    monkeypatch.setattr(explore.figures, "arena_figure", boom)
    out = update_view(*CLOCK, 0.0)
    assert "Internal error (RuntimeError: kaput)" in text_of(out["message"])


def test_one_light():
    out = update_view("ancestor", "none", 0.0, 20.0, "one", 1.23, -2.0, 12, 0.0)
    lights = next(t for t in out["arena"].data if t.name == "light")
    assert list(lights.x) == [1.23]
    assert list(lights.y) == [-2.0]
    assert out["focus"] == 1  # focus falls back to the only light
    assert [o["value"] for o in out["focus_options"]] == [1]


def _triggered_by(monkeypatch, component_id):
    monkeypatch.setattr(explore, "_triggered", lambda: component_id)


def test_picking_a_solution_sets_its_evolution_condition_in_the_same_request(monkeypatch):
    _triggered_by(monkeypatch, "ex-solution")
    out = update_view("squared", "none", 0.0, 20.0, "clock", 1.5, 1.5, 12, 0.0)
    assert (out["interference"], out["lam"]) == ("squared", 0.5)
    assert out["query"].startswith("?solution=squared&interference=squared&lam=0.5")
    out = update_view("nope", "none", 0.0, 20.0, "clock", 1.5, 1.5, 12, 0.0)
    assert out["interference"] is no_update
    assert "no solution called 'nope'" in text_of(out["message"])


def test_a_focus_change_patches_only_the_arena_line_widths(monkeypatch):
    first = update_view(*CLOCK, 5.0)
    _triggered_by(monkeypatch, "ex-focus")
    values = list(CLOCK)
    values[7] = 3
    out = update_view(*values, 5.0, "", *_no_extras(), first["view"])
    assert isinstance(out["arena"], Patch)
    operations = out["arena"].to_plotly_json()["operations"]
    sets = {tuple(op["location"]): op["params"]["value"] for op in operations}
    full = update_view(*values, 5.0)["arena"]
    for i, t in enumerate(full.data):
        if t.type == "scatter" and t.mode == "lines":  # the Patch gives the lines the full figure's widths
            assert sets[("data", i, "line", "width")] == t.line.width
    assert sets[("data", 2, "line", "width")] == 3.5  # light 3's trajectory is trace 2
    robots = [sets[("layout", "shapes", i)] for i in range(12)]  # and the robot where the slider is
    assert robots == [s.to_plotly_json() for s in full.layout.shapes[:12]]
    assert not any(op[:2] == ("layout", "images") for op in sets)  # the facing triangles stay
    assert out["poses"] is no_update  # the same run: the page keeps its poses
    assert out["orbits"] is no_update
    assert "Light 3 at" in text_of(out["series_title"])


def _no_extras():
    """The lesion, probe and replay controls (explore.EXTRA_CONTROLS) with nothing chosen."""
    return [[], "none", "mean", 0, "none", "right", 8, 0.5, 1, "none", ["left", "right"], 0.5]


def _no_probe():
    """The lesion and probe controls with nothing chosen (the replay controls follow)."""
    return _no_extras()[:9]


def test_lesions_and_probes_change_the_run_and_are_in_the_url():
    intact = update_view(*CLOCK, 0.0, "", *_no_extras())
    blind = update_view(*CLOCK, 0.0, "", ["environment-left"], "none", "mean", 0, "none", "right",
                                8, 0.5, 1)
    assert blind["message"] is None
    left_env = next(t for t in blind["series"].data if t.name == "s (environment)" and t.yaxis == "y")
    assert np.all(np.asarray(left_env.y) == 0)  # the left sensor is blind to the light
    before = next(t for t in intact["arena"].data if t.name == "light 12").x
    after = next(t for t in blind["arena"].data if t.name == "light 12").x
    assert not np.allclose(before, after)
    assert "lesions=environment-left" in blind["query"]
    assert "left sensor blind to the light" in text_of(blind["summary"])
    probed = update_view(*CLOCK, 0.0, "", [], "3", "0", 5, "square", "left", 2, 1, 1)
    # the URL and the words number neurons as the paper does: index 3 is neuron 4
    assert "clamp_neuron=4&clamp=0&clamp_from=5&probe=left,square,2,1,1" in probed["query"]
    assert "neuron 4 clamped to 0 from t = 5" in text_of(probed["summary"])
    got, problems = state.from_query(dict(p.split("=") for p in probed["query"][1:].split("&")))
    assert problems == []
    assert got.extras.neuron == 3
    assert got.extras.probe.kind == "square"
    assert intact["query"] == update_view(*CLOCK, 0.0)["query"]  # no extras: the old URL


@pytest.mark.parametrize(("extras", "fragment"), [
    (["blind"], "lesion: unknown 'blind'"),
    ([[], "12", "mean", 0], "neuron: expected a neuron index 0..9 (the files' numbering"),
    ([[], "none", "mean", 0, "square", "left", 30, 1, 1], "probe onset: 30 is not before the end"),
    ([[], "none", "mean", 0, "square", "left", 2, 0, 1], "probe duration: must be > 0"),
])
def test_bad_lesions_and_probes_are_refused_with_a_message(extras, fragment):
    extras = extras + _no_extras()[len(extras):]
    out = update_view(*CLOCK, 0.0, "", *extras)
    assert out["arena"] is no_update
    assert fragment in text_of(out["message"])


def test_url_lesions_and_probe_restore_the_controls():
    page = explore.layout(lesions="environment-left", probe="right,spike,4,0.5,1", neuron="9", clamp="mean",
                          clamp_from="2")
    assert find(page, "ex-lesions").value == ["environment-left"]
    assert find(page, "ex-probe-kind").value == "spike"
    assert find(page, "ex-probe-onset").value == 4
    assert find(page, "ex-neuron").value == "9"
    assert find(page, "ex-clamp-from").value == 2
    assert find(page, "ex-extras").open is True
    assert explore.layout().children
    assert find(explore.layout(), "ex-extras").open is False
    _, problems = state.from_query({"probe": "up,spike,1,1,1", "lesions": "blind"})
    assert len(problems) == 2


def test_a_replay_of_psi_changes_the_run_and_is_in_the_url():
    """Explore's replay of ψ: the mean replay holds each light's own mean ψ for the whole run."""
    squared = ["squared", "squared", 0.5, 20.0, "clock", 1.5, 1.5, 12]
    intact = update_view(*squared, 0.0, "", *_no_extras())
    mean = update_view(*squared, 0.0, "", *_no_probe(), "mean", ["left"], None)
    assert mean["message"] is None
    assert "replay=mean&replay_sides=left" in mean["query"]
    assert "ψ replaced by its mean (left side)" in text_of(mean["summary"])
    psi = [t for t in mean["series"].data if t.name == "ψ (interference)"]
    assert np.ptp(np.asarray(psi[0].y, dtype=float)) == 0  # the left ψ: one constant
    assert np.ptp(np.asarray(psi[1].y, dtype=float)) > 0.01  # the right ψ still follows its motor
    before = next(t for t in intact["arena"].data if t.name == "light 12").x
    after = next(t for t in mean["arena"].data if t.name == "light 12").x
    assert not np.allclose(before, after)
    got, problems = state.from_query(dict(p.split("=") for p in mean["query"][1:].split("&")))
    assert problems == []
    assert got.extras.replays()[0].text() == "left,mean"
    constant = update_view(*squared, 0.0, "", *_no_probe(), "constant", ["left", "right"], 0.25)
    assert "replay=constant%3A0.25" in constant["query"]
    page = explore.layout(replay="delayed:0.3", replay_sides="right")
    assert find(page, "ex-replay-mode").value == "delayed"
    assert find(page, "ex-replay-value").value == 0.3
    assert find(page, "ex-replay-sides").value == ["right"]


@pytest.mark.parametrize(("replay", "fragment"), [
    (["constant", ["left"], 1.5], "replay value: a constant ψ lies in [0, 1]"),
    (["mean", [], None], "replay sides: replay at least one side"),
    (["echo", ["left"], None], "replay: expected none or one of"),
])
def test_bad_replays_are_refused_with_a_message(replay, fragment):
    out = update_view(*CLOCK, 0.0, "", *_no_probe(), *replay)
    assert out["arena"] is no_update
    assert fragment in text_of(out["message"])


def test_every_f_names_its_lights_and_t():
    out = update_view(*CLOCK, 0.0)
    assert re.search(r"evolved: F = \d\.\d{3} \(12 clock lights, T = 10\)", out["solution_info"])
    assert re.match(r"This run: mean F = \d+\.\d{3} over 12 clock lights, T = 20", text_of(out["summary"]))
    one = update_view("ancestor", "none", 0.0, 20.0, "one", 1, 1, 1, 0.0)
    assert "over 1 light, T = 20" in text_of(one["summary"])


def test_the_arena_keeps_its_axes_and_hovers_the_robot_position():
    short = ["ancestor", "none", 0.0, 0.5]  # the robot moves at most 1 length unit: all within the view
    clock = update_view(*short, "clock", 1.5, 1.5, 12, 0.0)["arena"]
    one = update_view(*short, "one", 1.2, 0.8, 1, 0.0)["arena"]
    assert list(clock.layout.xaxis.range) == list(one.layout.xaxis.range) == [-6, 6]
    assert list(clock.layout.yaxis.range) == [-6, 6]
    line = next(t for t in one.data if t.name == "light 1")
    assert "robot at (%{x:.2f}, %{y:.2f})" in line.hovertemplate
    assert len(line.customdata) == len(line.x)
    far = update_view(*short, "one", 15, 0, 1, 0.0)["arena"]
    assert far.layout.xaxis.range[1] >= 15.6  # a far light: the view grows to hold it


def test_download_gives_every_sample_as_csv_or_parquet(monkeypatch):
    monkeypatch.setattr(explore.dash, "ctx", type("Ctx", (), {"triggered_id": "ex-download-csv"})())
    data, msg = explore.download(1, None, "ancestor", "none", 0.0, 2.0, "clock", 0, 0, 12)
    assert msg is no_update
    assert data["filename"] == "explore-ancestor-none-lam0-T2-clock.csv"
    header, *rows = data["content"].strip().splitlines()
    assert header.split(",")[:6] == ["light", "light_x", "light_y", "t", "x", "y"]
    assert len(rows) == 12 * 201
    monkeypatch.setattr(explore.dash, "ctx", type("Ctx", (), {"triggered_id": "ex-download-parquet"})())
    data, _ = explore.download(None, 1, "ancestor", "none", 0.0, 2.0, "one", 1, 1, 1)
    assert data["filename"].endswith(".parquet")
    assert data["base64"] is True
    assert data["filename"] == "explore-ancestor-none-lam0-T2-light1_1.parquet"
    monkeypatch.setattr(explore.dash, "ctx", type("Ctx", (), {"triggered_id": "ex-download-csv"})())
    data, _ = explore.download(1, None, "ancestor", "custom", 0.5, 2.0, "one", -1.5, 2, 1, "m*m",
                               ["environment-left"], "3", "mean", 1, "spike", "right", 1, 0.5, 1)
    assert re.fullmatch(r"explore-ancestor-custom-[0-9a-f]{8}-lam0.5-T2-light-1.5_2-environment-left-"
                        r"neuron4meanfrom1-probe-right-spike-1-0.5-1\.csv", data["filename"])  # the paper's 4
    _, msg = explore.download(1, None, "ancestor", "none", 7.0, 2.0, "clock", 0, 0, 12)
    assert "lam: must be between 0 and 1" in text_of(msg)


def test_upload_on_explore_stores_and_selects(store):
    genome_text = json.dumps(random_genome(5).to_json_dict()).encode()
    options, value, msg, contents = explore.upload(upload_contents(genome_text), "mine.json")
    assert value.startswith("uploaded-")
    assert value in [o["value"] for o in options]
    assert "Stored mine.json (1 genome" in text_of(msg)
    assert contents is None  # emptied: the same file dropped again is seen again
    options, again, msg, _ = explore.upload(upload_contents(genome_text), "mine again.json")
    assert again == value  # the same genome: the entry it is already in, nothing stored
    assert "mine again.json is already in the library as" in text_of(msg)
    assert "nothing stored" in text_of(msg)
    assert [o["value"] for o in options].count(value) == 1
    options, value, msg, _ = explore.upload(upload_contents(b'{"format": "selfcause.genome/1"}'), "bad.json")
    assert value is no_update
    assert "bad.json: missing field 'tau'" in text_of(msg)


# --- Library -------------------------------------------------------------------------


def test_library_lists_every_solution_with_links():
    page = library_page.layout()
    table = text_of(find(page, "lib-table"))
    assert "ancestor" in table
    assert "squared, λ = 0.5, T = 20" in table
    assert "2.000" in table
    assert find(page, "lib-solution").value == "ancestor"
    note = library_page.layout(solution="nope")
    assert "no such solution" in text_of(note)


def test_show_genome_and_download():
    out = library_page.show_genome("squared")
    fig, details, msg = out["figure"], out["details"], out["message"]
    href, query = out["explore_href"], out["query"]
    assert fig.data[0].type == "heatmap"
    assert msg is None
    assert href == "/explore?solution=squared&interference=squared&lam=0.5"
    assert query == "?solution=squared"
    assert "squared, λ = 0.5, T = 20" in text_of(details)
    data, _ = library_page.download_genome(1, "squared")
    assert data["filename"] == "squared.json"  # a shipped population downloads whole
    assert json.loads(data["content"])["format"] == "selfcause.population/1"
    msg = library_page.show_genome("nope")["message"]
    assert "no solution called 'nope'" in text_of(msg)


def test_a_bad_upload_names_the_problem_and_stores_nothing(store):
    bad = json.dumps({"format": "selfcause.genome/1", "tau": [1] * 10, "bias": [0] * 10,
                      "weights": [[9] * 10] * 10}).encode()
    out = library_page.upload(upload_contents(bad), "bad.json")
    assert out["table"] is no_update
    assert out["value"] is no_update
    text = text_of(out["message"])
    assert text.startswith("Not stored: bad.json: weights[0]")
    assert "input neuron" in text
    assert not store.exists() or not list(store.glob("*-*.json"))
    assert "no file content" in text_of(library_page.upload("garbage", "x.json")["message"])


def test_a_good_upload_persists(store):
    text = json.dumps(random_genome(6).to_json_dict()).encode()
    out = library_page.upload(upload_contents(text), "keep.json")
    value = out["value"]
    assert (store / f"{value}.json").is_file()
    assert "keep" in text_of(out["table"])
    again = library_page.layout()  # a fresh page load reads the store from disk
    assert value in text_of(find(again, "lib-table"))


# --- Model ---------------------------------------------------------------------------


def test_model_page_has_equations_and_a_live_psi_plot():
    page = model.layout()
    grid = page.children[-1]
    blocks = {c.className: c for c in grid.children}  # introduction, figures, then the equations
    assert list(blocks) == ["model-text model-intro", "model-text model-details", "model-figures"]
    markdown = [c for name in ("model-text model-intro", "model-text model-details")
                for c in blocks[name].children if type(c).__name__ == "Markdown"]
    assert len(markdown) == 3
    # the formulas come as MathML, made on the server: no MathJax, and no TeX left for it
    assert not any(getattr(m, "mathjax", False) for m in markdown)
    assert all(m.dangerously_allow_html for m in markdown)
    assert not any("$" in m.children for m in markdown)
    assert sum(m.children.count("<math ") for m in markdown) >= 40
    assert any("<mi>&#x003C4;</mi>" in m.children for m in markdown)  # τ of τ_i
    assert find(page, "mo-explore").href == "/explore"
    out = model.update_psi(0.3, 0.1)
    fig, msg, query = out["figure"], out["message"], out["query"]
    assert msg is None
    assert query == "?lam=0.3&s=0.1"
    squared = next(t for t in fig.data if t.name == "squared")
    assert np.allclose(squared.y, 0.3 * np.asarray(squared.x) ** 2 + 0.7 * 0.1)
    out = model.update_psi(None, 0.1)
    fig, msg = out["figure"], out["message"]
    assert fig is no_update
    assert "between 0 and 1" in text_of(msg)
    assert "must be a number between 0 and 1" in text_of(model.layout(lam="2"))


# --- shape of the project ------------------------------------------------------------


def test_pages_never_reach_into_the_kernels():
    for path in (ROOT / "pages").glob("*.py"):
        source = path.read_text()
        assert not re.search(r"selfcause\.kernels|from selfcause import .*kernels", source), path.name


def test_a_layout_that_fails_shows_a_message(monkeypatch):
    def broken(*args, **kwargs):
        raise PermissionError(13, "Permission denied", "/srv/var/library")

    monkeypatch.setattr(state, "from_query", broken)
    page = explore.layout(lam="0.5")
    assert "could not be shown" in text_of(page)
    assert "Permission denied" in text_of(page)


@pytest.mark.parametrize(("page", "query", "words"), [
    ("explore", {"duration": "1e-9"}, "duration"),
    ("probes", {"duration": "1e-9"}, "duration"),
    ("rainclouds", {"t0": "0", "t1": "1e-9"}, "t1"),
])
def test_a_duration_shorter_than_one_step_is_refused_by_the_url_check(page, query, words):
    """It used to pass the URL check and fail later, in the simulation."""
    from pages._probes_state import probes_from_query
    from pages._rainclouds_state import rainclouds_from_query

    parse = {"explore": state.from_query, "probes": probes_from_query,
             "rainclouds": rainclouds_from_query}[page]
    _, problems = parse(query)
    assert problems
    assert any(words in p and "0.01" in p for p in problems), problems


def test_outputs_whose_content_did_not_change_are_not_resent():
    """A λ change resends the figures, the run's orbits and poses, not the controls it leaves alone."""
    first = update_view(*CLOCK, 5.0, "", *_no_extras(), None)
    values = list(CLOCK)
    values[2] = 0.5
    out = update_view(*values, 5.0, "", *_no_extras(), first["view"])
    for name in ("focus_options", "time_max", "time_marks", "series_title", "solution_info", "key"):
        assert out[name] is no_update, name
    assert out["poses"] is not no_update
    assert out["orbits"] is not no_update
    assert out["arena"].data
    values[3] = 30.0  # a new duration: the time slider's end and marks, and the key, follow
    longer = update_view(*values, 5.0, "", *_no_extras(), out["view"])
    assert longer["time_max"] == 30.0
    assert longer["time_marks"] is not no_update
    assert "every 0.75 time units" in "".join(longer["key"])
    assert longer["focus_options"] is no_update
    values[3] = 4.0  # shorter than the slider's time: the slider is moved to the run's end
    shorter = update_view(*values, 5.0, "", *_no_extras(), longer["view"])
    assert shorter["time"] == 4.0
