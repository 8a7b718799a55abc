"""The app's own plotly.js: only the traces selfcause draws, served where dcc.Graph asks for plotly.js.

A first page load parses and runs plotly.js before it draws a figure; the full bundle (4.8 MB, maps, 3D,
WebGL) took most of a second of it (README, "Speed"). The pages and the lesson's handout draw with
assets/plotly-selfcause-*.min.js instead (recipe: assets/plotly-build/). That every figure's traces are
in it is checked in the browser, by tests/browser/test_plotly_bundle.py.
"""

from __future__ import annotations

import json
import re

import dash
from pages_app import _app

from selfcause.core.paths import PLOTLY_BUNDLE, app_dir, plotly_bundle

BUILD = app_dir() / "assets" / "plotly-build"


def _client():
    import app as shell

    _app()
    return dash.get_app().server.test_client(), shell


def _bundle_version() -> str:
    head = plotly_bundle().read_text(encoding="utf-8")[:400]
    found = re.search(r"plotly\.js v(\d+\.\d+\.\d+) \(selfcause bundle: ([a-z, ]+)\)", head)
    assert found, head
    return found.group(1)


def test_dcc_graphs_request_for_plotly_js_gets_the_apps_bundle_and_no_page_loads_it_eagerly():
    client, shell = _client()
    with client.get("/" + shell.PLOTLY_JS_PATH) as served:  # a file response: closed when read
        assert served.status_code == 200
        assert served.mimetype == "text/javascript"
        assert served.get_data() == plotly_bundle().read_bytes()
    page = client.get("/explore").get_data(as_text=True)
    assert PLOTLY_BUNDLE not in page  # fetched once a figure appears, not before the page is shown
    assert "plotly-build" not in page  # the recipe is not served as a script
    assert ".cjs" not in page


def test_the_bundle_is_the_plotly_js_its_recipe_pins_and_plotly_py_writes_figures_for():
    from plotly.offline import get_plotlyjs_version

    version = _bundle_version()
    assert f"plotly-selfcause-{version}.min.js" == PLOTLY_BUNDLE
    recipe = json.loads((BUILD / "package.json").read_text())
    assert recipe["dependencies"]["plotly.js"] == version
    lock = json.loads((BUILD / "package-lock.json").read_text())
    assert lock["packages"]["node_modules/plotly.js"]["version"] == version
    # plotly.py's figures are written for its own plotly.js; a major version apart, attributes differ
    assert version.split(".")[0] == get_plotlyjs_version().split(".")[0]


def test_the_recipe_registers_the_traces_the_banner_names():
    entry = (BUILD / "entry.cjs").read_text()
    registered = set(re.findall(r"require\('plotly\.js/lib/([a-z]+)'\)", entry)) - {"core"}
    head = plotly_bundle().read_text(encoding="utf-8")[:400]
    banner = set(re.search(r"selfcause bundle: ([a-z, ]+)\)", head).group(1).split(", "))
    assert {"scatter", *registered} == banner == {"scatter", "bar", "box", "heatmap"}


def test_the_handout_carries_the_apps_bundle_not_the_full_one():
    from plotly.offline import get_plotlyjs

    from selfcause.lesson.handout import lesson_html

    text = lesson_html()
    assert plotly_bundle().read_text(encoding="utf-8") in text
    assert get_plotlyjs()[:5000] not in text
    assert len(text.encode()) < 3_000_000  # the bundle (1.2 MB) and the lesson's figures
