"""A first page load gets its page with the layout, and its page without Dash's polyfill.

Dash would render a page in a second round trip (the router callback, once the layout's dcc.Location has
learnt the browser's path); the app answers ``_dash-layout`` with the page in it instead (README,
"Speed"). The browser side, that the router is then not called and the page works, is checked by
tests/browser/test_first_page.py.
"""

from __future__ import annotations

import json
from urllib.parse import quote

import dash
import pytest
from pages_app import _app

from selfcause.core.paths import app_dir


def _client():
    import app as shell

    _app()
    return dash.get_app().server.test_client(), shell


def _layout(page: str | None) -> dict:
    """The ``_dash-layout`` answer for a page asked for as the app's script asks (None: no header)."""
    client, shell = _client()
    headers = {} if page is None else {shell.PAGE_HEADER: quote(page, safe="")}
    answer = client.get("/_dash-layout", headers=headers)
    assert answer.status_code == 200
    return answer.get_json()


def _component(tree, component_id: str):
    """The JSON of the component with this id in a serialised layout, or None."""
    if isinstance(tree, list):
        return next((c for c in (_component(t, component_id) for t in tree) if c is not None), None)
    if not isinstance(tree, dict):
        return None
    props = tree.get("props", {})
    if props.get("id") == component_id:
        return tree
    return _component(props.get("children"), component_id)


def test_the_layout_holds_the_page_asked_for_and_its_location_and_title():
    layout = _layout("/explore?solution=squared&lam=0.4")
    location = _component(layout, "_pages_location")["props"]
    assert (location["pathname"], location["search"]) == ("/explore", "?solution=squared&lam=0.4")
    assert "href" not in location  # dcc.Location fills these two in itself
    assert "hash" not in location
    assert _component(layout, "_pages_store")["props"]["data"] == {"title": "selfcause: Explore"}
    content = _component(layout, "_pages_content")
    assert _component(content, "ex-arena") is not None
    assert _component(content, "ex-solution")["props"]["value"] == "squared"  # the query is read
    assert _component(content, "ex-lam")["props"]["value"] == 0.4


def test_a_path_template_gives_the_layout_its_variable():
    content = _component(_layout("/lesson/3"), "_pages_content")
    assert _component(content, "ls-step")["props"]["data"] == 3


@pytest.mark.parametrize("page", [None, "/no-such-page", "explore", "//elsewhere.example/explore",
                                  "/explore#top"])
def test_without_a_page_it_can_place_the_layout_is_dashs_empty_container(page):
    """The router then renders the page (or its 404) as Dash does."""
    layout = _layout(page)
    assert _component(layout, "_pages_content")["props"].get("children") is None
    assert "pathname" not in _component(layout, "_pages_location")["props"]


def test_a_page_whose_layout_fails_is_left_to_the_router(monkeypatch):
    page = next(p for p in dash.page_registry.values() if p["path"] == "/probes")

    def broken(**_query):
        raise RuntimeError("boom")

    monkeypatch.setitem(page, "layout", broken)
    assert _component(_layout("/probes"), "_pages_content")["props"].get("children") is None


def test_the_layout_of_other_requests_is_dashs_empty_container():
    import app as shell

    app = dash.get_app()
    with app.server.test_request_context("/explore"):
        container = shell.first_page_container(app)
    assert container is dash.page_container


def test_pages_load_without_dashs_polyfill_and_with_the_runtime_dash_calls():
    client, shell = _client()
    page = client.get("/explore").get_data(as_text=True)
    assert "polyfill@" not in page
    assert "regenerator-runtime-0.14.1.js" in page
    assert shell.PAGE_HEADER in page  # the script that names the page to _dash-layout
    runtime = (app_dir() / "assets" / "regenerator-runtime-0.14.1.js").read_text()
    assert "regeneratorRuntime = runtime" in runtime
    assert "MIT license" in runtime


def test_a_page_template_without_the_polyfill_tag_is_an_error_not_a_silent_change():
    import app as shell

    page = type("Page", (), {"interpolate_index": staticmethod(lambda **parts: json.dumps(parts))})()
    shell.drop_dash_polyfill(page)
    with pytest.raises(RuntimeError, match="found 0"):
        page.interpolate_index(scripts='<script src="/x.js"></script>')
