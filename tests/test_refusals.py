"""Refused values on every page, without a browser: nothing typed is clamped, and a refused value leaves
the figure and the URL as they were (the URL always says what is shown; tests/browser/test_refusals.py
types the values in Chromium and reloads)."""

from __future__ import annotations

from pathlib import Path

import dash
import pytest
from dash import dcc, no_update
from pages_app import _app, text_of

ROOT = Path(__file__).resolve().parent.parent

_app()
from pages import beyond, explore, lesions, model, probes, rainclouds  # noqa: E402


@pytest.fixture(autouse=True)
def shipped(tmp_path, monkeypatch):
    """The repository's shipped solutions, and a user store of this test's own."""
    monkeypatch.setenv("SELFCAUSE_DATA", str(ROOT / "data" / "populations"))
    monkeypatch.setenv("SELFCAUSE_HOME", str(tmp_path / "home"))


def components(tree):
    """Every component of a layout tree."""
    yield tree
    children = getattr(tree, "children", None)
    for child in children if isinstance(children, (list, tuple)) else [children]:
        if hasattr(child, "to_plotly_json"):
            yield from components(child)


LAYOUTS = {"/": {}, "/explore": {}, "/rainclouds": {"interference": "squared"}, "/lesions": {},
           "/probes": {}, "/beyond": {"interference": "squared"}, "/evolve": {}, "/library": {}}


@pytest.mark.parametrize("path", sorted(LAYOUTS))
def test_no_box_on_a_page_hands_its_callback_another_value_than_the_one_typed(path):
    """A Dash 4 slider's own number box clamps (1.5 typed in λ's box arrives as 1), and a number box
    with min or max hands its callback None for a value outside them: the pages use neither, so the
    callback sees what was typed and refuses it by name."""
    page = next(p for p in dash.page_registry.values() if p["path"] == path)
    tree = page["layout"](**LAYOUTS[path])
    found = list(components(tree))
    sliders = [c for c in found if isinstance(c, dcc.Slider)]
    for slider in sliders:
        assert slider.allow_direct_input is False, slider.id
        box = next(c for c in found if getattr(c, "id", None) == slider.id.removesuffix("-slider"))
        assert isinstance(box, dcc.Input), slider.id
        assert box.type == "number", slider.id
    for box in (c for c in found if isinstance(c, dcc.Input) and c.type == "number"):
        assert getattr(box, "min", None) is None, box.id
        assert getattr(box, "max", None) is None, box.id
    if path in ("/", "/explore", "/rainclouds", "/lesions", "/beyond"):
        assert sliders


def _explore():
    out = explore.view_outputs("squared", "squared", 1.5, 20.0, "clock", 1.5, 1.5, 12, 0.0)
    return out, ("arena", "series"), "lam: must be between 0 and 1, got 1.5"


def _rainclouds():
    out = rainclouds.update(["ancestor", "squared"], 20, 10, 0, "own", 0.5)
    return out, ("figure", "table"), "the start 20 must be before the end 10"


def _lesions():
    out = lesions.update("squared", ["interference-left"], 20, 0.5, "custom", 0.5, psi="m.real")
    return out, ("intact", "lesioned", "series_intact"), "attribute access is not allowed"


def _probes():
    out = probes.update("squared", "off", "right", "spike", 25, 0.5, 1, [], ["interference-left"], 20, "own",
                        0.5)
    return out, ("figure", "table"), "probe onset: 25 is not before the end of the run (T = 20)"


def _beyond():
    out = beyond.update("replay", "squared", "custom", 0.5, 20, "delayed", ["left"], "+6", 1, "mean",
                        psi="m.real")
    return out, ("intact", "replayed", "table", "arenas_style", "replay_hidden"), "attribute access"


def _model():
    out = model.update_psi(1.5, 0.0)
    return out, ("figure",), "lam: must be >= 0 and <= 1, got 1.5"


@pytest.mark.parametrize("case", [_explore, _rainclouds, _lesions, _probes, _beyond, _model],
                         ids=["explore", "rainclouds", "lesions", "probes", "beyond", "model"])
def test_a_refused_value_leaves_the_figure_and_the_url_as_they_were(case):
    out, figures, words = case()
    assert words in text_of(out["message"])
    assert "message-error" in out["message"].className
    assert out["query"] is no_update  # the URL still says what the page shows
    for name in figures:
        assert out[name] is no_update, name


def test_the_model_page_writes_the_state_it_shows_into_the_url():
    """Its first callback does not run, so the layout writes the URL: a refused λ is replaced by the one
    plotted (the address bar then reloads what is shown)."""
    page = model.layout(lam="2", s="0.1")
    store = next(c for c in components(page) if getattr(c, "id", None) == model.URL.store)
    assert store.data == "?lam=0.5&s=0.1"
    assert "lam=2" in text_of(page)
    assert "using 0.5" in text_of(page)
