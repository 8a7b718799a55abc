"""The pages' layouts and callbacks, called directly (no browser).

A page module needs an app before it is imported, so the shell's create_app()
is built once here (it loads pages/ the way the running app does).
"""

from __future__ import annotations

import base64
import json
import re
from pathlib import Path

import numpy as np
import pytest
from conftest import served_genome as random_genome  # the served solutions
from dash import Patch, no_update
from pages_app import _app, find, text_of

ROOT = Path(__file__).resolve().parent.parent

pytestmark = pytest.mark.usefixtures("store")  # every test: its own shipped folder and user store

explore, library_page, model, state = _app()

CLOCK = ["ancestor", "none", 0.0, 20.0, "clock", 1.5, 1.5, 12]


def upload_contents(data: bytes) -> str:
    return "data:application/json;base64," + base64.b64encode(data).decode()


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
    assert find(page, "ex-focus").value == 1 and find(page, "ex-time").value == 5.0


@pytest.mark.parametrize("query, fragment", [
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
    assert fragment in shown and "using" in shown
    defaults, _ = state.from_query({})
    got, _ = state.from_query(query)
    assert got == defaults


def test_state_round_trips_through_the_url():
    wanted = state.ExploreState("squared", "sinusoidal", 0.25, 30.0, "one", (-1.5, 2.0), 1, 3.5)
    query = wanted.to_query()
    parsed = dict(pair.split("=") for pair in query.lstrip("?").split("&"))
    got, problems = state.from_query(parsed)
    assert problems == [] and got == wanted


def test_update_view_draws_12_trajectories_and_their_time_series():
    out = explore.update_view(*CLOCK, 10.0)
    arena, series, msg = out["arena"], out["series"], out["message"]
    assert msg is None
    assert sum(1 for t in arena.data if t.type == "scatter" and t.mode == "lines") == 12
    assert series.layout.xaxis.title.text == "time (model units)"
    assert [o["value"] for o in out["focus_options"]] == list(range(1, 13)) and out["focus"] == 12
    assert out["time_max"] == 20.0  # the time slider's max
    assert out["query"].startswith("?solution=ancestor&interference=none&lam=0&duration=20&lights=clock")
    assert "Light 12 at (0, 3)" in text_of(out["series_title"])
    assert out["view"]["n_traces"] == len(arena.data)


def test_changing_lambda_or_the_function_changes_the_trajectories():
    def first_line(*values):
        arena = explore.update_view(*values, 0.0)["arena"]
        return np.asarray(next(t for t in arena.data if t.name == "light 1").x)

    base = first_line(*CLOCK)
    with_lam = first_line("ancestor", "squared", 0.5, 20.0, "clock", 1.5, 1.5, 12)
    with_sine = first_line("ancestor", "sinusoidal", 0.5, 20.0, "clock", 1.5, 1.5, 12)
    assert not np.allclose(base, with_lam) and not np.allclose(with_lam, with_sine)


@pytest.mark.parametrize("values, fragment", [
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
    out = explore.update_view(*values, 0.0)
    assert out["arena"] is no_update and out["series"] is no_update
    assert fragment in text_of(out["message"])
    assert "message-error" in out["message"].className


def test_an_unexpected_error_is_a_message_not_an_exception(monkeypatch):
    def boom(*args, **kwargs):
        raise RuntimeError("kaput")

    monkeypatch.setattr(explore.figures, "arena_figure", boom)
    out = explore.update_view(*CLOCK, 0.0)
    assert "Internal error (RuntimeError: kaput)" in text_of(out["message"])


def test_one_light_and_the_arena_click():
    x, y, mode = explore.place_light({"points": [{"x": 1.234, "y": -2.0, "curveNumber": 0}]})
    assert (x, y, mode) == (1.23, -2.0, "one")
    out = explore.update_view("ancestor", "none", 0.0, 20.0, mode, x, y, 12, 0.0)
    lights = next(t for t in out["arena"].data if t.name == "light")
    assert list(lights.x) == [1.23] and list(lights.y) == [-2.0]
    assert out["focus"] == 1  # focus falls back to the only light
    assert explore.place_light({"points": [{"x": float("nan"), "y": 0}]}) == (no_update,) * 3
    assert explore.place_light(None) == (no_update,) * 3


def test_picking_a_solution_sets_its_evolution_condition():
    assert explore.use_solution_condition("squared") == ("squared", 0.5)
    assert explore.use_solution_condition("nope") == (no_update, no_update)


def test_the_time_slider_patches_robot_and_cursor():
    out = explore.update_view(*CLOCK, 0.0)
    arena, series, query = explore.move_cursor(7.5, out["view"])
    assert isinstance(arena, Patch) and isinstance(series, Patch)
    assert "t=7.5" in query
    assert explore.move_cursor(3.0, None) == (no_update,) * 3


def test_download_gives_every_sample_as_csv_or_parquet(monkeypatch):
    monkeypatch.setattr(explore.dash, "ctx", type("Ctx", (), {"triggered_id": "ex-download-csv"})())
    data, msg = explore.download(1, None, "ancestor", "none", 0.0, 2.0, "clock", 0, 0, 12)
    assert msg is no_update and data["filename"] == "selfcause-ancestor-none-lam0-T2.csv"
    header, *rows = data["content"].strip().splitlines()
    assert header.split(",")[:6] == ["light", "light_x", "light_y", "t", "x", "y"]
    assert len(rows) == 12 * 201
    monkeypatch.setattr(explore.dash, "ctx", type("Ctx", (), {"triggered_id": "ex-download-parquet"})())
    data, _ = explore.download(None, 1, "ancestor", "none", 0.0, 2.0, "one", 1, 1, 1)
    assert data["filename"].endswith(".parquet") and data["base64"] is True
    _, msg = explore.download(1, None, "ancestor", "none", 7.0, 2.0, "clock", 0, 0, 12)
    assert "lam: must be between 0 and 1" in text_of(msg)


def test_upload_on_explore_stores_and_selects(store):
    genome_text = json.dumps(random_genome(5).to_json_dict()).encode()
    options, value, msg = explore.upload(upload_contents(genome_text), "mine.json")
    assert value.startswith("uploaded-") and value in [o["value"] for o in options]
    assert "Stored mine.json" in text_of(msg)
    options, value, msg = explore.upload(upload_contents(b'{"format": "selfcause.genome/1"}'), "bad.json")
    assert value is no_update and "bad.json: missing field 'tau'" in text_of(msg)


# --- Library -------------------------------------------------------------------------


def test_library_lists_every_solution_with_links():
    page = library_page.layout()
    table = text_of(find(page, "lib-table"))
    assert "ancestor" in table and "squared, λ = 0.5, T = 20" in table and "2.000" in table
    assert find(page, "lib-solution").value == "ancestor"
    note = library_page.layout(solution="nope")
    assert "no such solution" in text_of(note)


def test_show_genome_and_download():
    out = library_page.show_genome("squared")
    fig, details, msg = out["figure"], out["details"], out["message"]
    href, query = out["explore_href"], out["query"]
    assert fig.data[0].type == "heatmap" and msg is None
    assert href == "/explore?solution=squared&interference=squared&lam=0.5" and query == "?solution=squared"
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
    assert out["table"] is no_update and out["value"] is no_update
    text = text_of(out["message"])
    assert text.startswith("Not stored: bad.json: weights[0]") and "input neuron" in text
    assert not store.exists() or not list(store.glob("*-*.json"))
    assert "no file content" in text_of(library_page.upload("garbage", "x.json")["message"])


def test_a_good_upload_persists(store):
    text = json.dumps(random_genome(6).to_json_dict()).encode()
    out = library_page.upload(upload_contents(text), "keep.json")
    value = out["value"]
    assert (store / f"{value}.json").is_file() and "keep" in text_of(out["table"])
    again = library_page.layout()  # a fresh page load reads the store from disk
    assert value in text_of(find(again, "lib-table"))


# --- Model ---------------------------------------------------------------------------


def test_model_page_has_equations_and_a_live_psi_plot():
    page = model.layout()
    markdown = [c for c in page.children[-1].children[0].children if type(c).__name__ == "Markdown"]
    assert len(markdown) == 3 and all(m.mathjax for m in markdown)
    assert find(page, "mo-explore").href == "/explore"
    assert any("\\tau_i" in m.children for m in markdown)
    out = model.update_psi(0.3, 0.1)
    fig, msg, query = out["figure"], out["message"], out["query"]
    assert msg is None and query == "?lam=0.3&s=0.1"
    squared = next(t for t in fig.data if t.name == "squared")
    assert np.allclose(squared.y, 0.3 * np.asarray(squared.x) ** 2 + 0.7 * 0.1)
    out = model.update_psi(None, 0.1)
    fig, msg = out["figure"], out["message"]
    assert fig is no_update and "between 0 and 1" in text_of(msg)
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
    assert "could not be shown" in text_of(page) and "Permission denied" in text_of(page)


@pytest.mark.parametrize("page, query, words", [
    ("explore", {"duration": "1e-9"}, "duration"),
    ("probes", {"duration": "1e-9"}, "duration"),
    ("rainclouds", {"t0": "0", "t1": "1e-9"}, "t1"),
])
def test_a_duration_shorter_than_one_step_is_refused_by_the_url_check(page, query, words):
    """It used to pass the URL check and fail later, in the simulation."""
    from pages import _analysis_state as ast

    parse = {"explore": state.from_query, "probes": ast.probes_from_query,
             "rainclouds": ast.rainclouds_from_query}[page]
    _, problems = parse(query)
    assert problems and any(words in p and "0.01" in p for p in problems), problems
