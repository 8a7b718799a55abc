"""pages/_protocol.first_view: a page's layout brings the view its URL asks for, the figures included,
exactly as the page's callback would draw it for the same controls (called directly, no browser;
tests/browser/test_first_view.py checks the browser then asks the server once)."""

from __future__ import annotations

import json

import pytest
from dash import dcc, html, no_update
from dash._utils import to_json
from pages_app import _app, find, text_of

from pages._common import default_values
from pages._protocol import outputs, prefill

pytestmark = pytest.mark.usefixtures("store")

_app()
from pages import beyond, explore, lesions, library, probes, rainclouds  # noqa: E402  (after the app)

CASES = [  # a page, its URL, the callback and the controls it reads, a figure and words it must show
    (lesions, {"solution": "squared", "duration": "120"}, lesions.update,
     (*lesions.CONTROLS, lesions.ID.psi, lesions.ID.light), "le-intact", "le-condition", "T = 120"),
    (rainclouds, {"solutions": "squared", "t0": "50", "t1": "100"}, rainclouds.update, rainclouds.CONTROLS,
     "rc-graph", "rc-conditions", "squared"),
    (probes, {"solution": "squared", "duration": "150"}, probes.update, probes.CONTROLS, "pr-graph",
     "pr-condition", "squared"),
    (beyond, {"solution": "squared", "duration": "90"}, beyond.update,
     (*beyond.CONTROLS, beyond.ID.psi, beyond.ID.constant), "by-intact", "by-condition", "T = 90"),
    (library, {"solution": "squared"}, library.show_genome, (library.ID.solution, library.ID.notice),
     "lib-genome", "lib-details", "squared"),
]


@pytest.mark.parametrize(("page", "query", "update", "ids", "graph", "note", "words"), CASES,
                         ids=[c[0].__name__.split(".")[-1] for c in CASES])
def test_the_layout_has_the_view_the_callback_draws(page, query, update, ids, graph, note, words):
    tree = page.layout(**query)
    assert words in text_of(find(tree, note))
    shown = json.loads(to_json(find(tree, graph).figure))
    assert shown["data"]  # drawn, not the empty placeholder
    drawn = json.loads(to_json(update(*default_values(tree, ids))[next(
        name for name, out in page.SHOWN.items() if out.component_id == graph)]))
    assert shown == drawn


def test_explore_layout_has_its_first_view():
    tree = explore.layout(solution="squared", duration="70")
    assert "T = 70" in text_of(find(tree, "ex-summary"))
    arena = find(tree, "ex-arena").figure
    assert sum(1 for t in arena["data"] if str(t.get("name", "")).startswith("light ")) == 12
    assert "duration=70" in find(tree, "ex-query").data  # the address bar says what is drawn


def test_the_callbacks_do_not_run_on_load():
    """Their first call would compute and send again what the layout has."""
    from dash._callback import GLOBAL_CALLBACK_LIST

    for target in ("le-intact.figure", "rc-graph.figure", "pr-graph.figure", "by-intact.figure",
                   "lib-genome.figure", "ex-arena.figure"):
        found = [spec for spec in GLOBAL_CALLBACK_LIST if target in spec["output"]]
        assert found, target
        assert all(spec.get("prevent_initial_call") for spec in found), target


def test_prefill_sets_what_is_given_and_refuses_an_unknown_target():
    tree = html.Div([dcc.Graph(id="g", figure={}), html.Div(id="t", children="before")])
    targets = outputs(figure=("g", "figure"), text=("t", "children"))
    prefill(tree, targets, {"figure": {"data": [{"y": [1]}]}, "text": no_update})
    assert find(tree, "g").figure == {"data": [{"y": [1]}]}
    assert find(tree, "t").children == "before"  # no_update leaves the layout's
    with pytest.raises(LookupError, match="no component 'missing'"):
        prefill(tree, outputs(x=("missing", "children")), {"x": 1})
