"""The scripts a page loads: not Dash's polyfill, and the one part of it Dash's code calls (README,
"Speed"). That pages work without it is checked in the browser, by tests/browser/test_page_scripts.py
and every other browser test.
"""

from __future__ import annotations

import json

import dash
import pytest
from pages_app import _app

from selfcause.core.paths import app_dir


def _client():
    import app as shell

    _app()
    return dash.get_app().server.test_client(), shell


def test_pages_load_without_dashs_polyfill_and_with_the_runtime_dash_calls():
    client, _shell = _client()
    page = client.get("/explore").get_data(as_text=True)
    assert "polyfill@" not in page
    assert "regenerator-runtime-0.14.1.js" in page
    runtime = (app_dir() / "assets" / "regenerator-runtime-0.14.1.js").read_text()
    assert "regeneratorRuntime = runtime" in runtime
    assert "MIT license" in runtime


def test_a_page_template_without_the_polyfill_tag_is_an_error_not_a_silent_change():
    import app as shell

    page = type("Page", (), {"interpolate_index": staticmethod(lambda **parts: json.dumps(parts))})()
    shell.drop_dash_polyfill(page)
    with pytest.raises(RuntimeError, match="found 0"):
        page.interpolate_index(scripts='<script src="/x.js"></script>')
