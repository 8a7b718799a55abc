"""What a projector or a tablet shows, in headless Chromium on the shipped solutions: a long solution
name whole in its picker, and every light of the Lesions table without a sideways scroll."""

from __future__ import annotations

import pytest

from .helpers import console_errors, open_page, plot, viewport, wait_for

pytestmark = pytest.mark.browser

SIZES = [(1280, 800), (768, 1024)]
LONG = "sigmoid needs-interference-left (seed 7, mutation 0.01)"

SHOWN_VALUE_JS = """
const value = document.querySelector('#' + arguments[0] + ' .dash-dropdown-value');
return value && {text: value.innerText, scroll: value.scrollWidth, client: value.clientWidth,
                 right: value.getBoundingClientRect().right, inner: window.innerWidth};
"""

LIGHTS_JS = """
const box = document.getElementById('le-table');
const heads = Array.from(box.querySelectorAll('thead th')).filter(th => /\\d/.test(th.innerText));
return {lights: heads.map(th => Number(th.innerText.replace(/\\D/g, ''))),
        right: Math.max(...heads.map(th => th.getBoundingClientRect().right)),
        scroll: box.scrollWidth, client: box.clientWidth, inner: window.innerWidth};
"""


@pytest.mark.parametrize("size", SIZES, ids=["1280x800", "768x1024"])
@pytest.mark.parametrize(("path", "picker"), [
    ("/explore?solution=sigmoid-needs-interference-left&interference=sigmoid&lam=0.5&duration=10",
     "ex-solution"),
    ("/lesions?solution=sigmoid-needs-interference-left&duration=10", "le-solution"),
], ids=["explore", "lesions"])
def test_a_long_solution_name_is_shown_whole_in_its_picker(sbr, size, path, picker):
    with viewport(sbr, *size):
        open_page(sbr, path)
        shown = wait_for(lambda: sbr.driver.execute_script(SHOWN_VALUE_JS, picker), what="the picker's value")
        assert shown["text"] == LONG
        assert shown["scroll"] <= shown["client"]  # nothing cut to "sigmoid needs-interf…"
        assert shown["right"] <= shown["inner"]
    assert console_errors(sbr) == []


@pytest.mark.parametrize("size", SIZES, ids=["1280x800", "768x1024"])
def test_every_light_of_the_lesions_table_shows_without_a_sideways_scroll(sbr, size):
    with viewport(sbr, *size):
        open_page(sbr, "/lesions?solution=squared&duration=20")
        wait_for(lambda: (plot(sbr, "le-lesioned") or {}).get("traces"), timeout=60, what="the arena")
        found = wait_for(lambda: sbr.driver.execute_script(LIGHTS_JS) if sbr.driver.execute_script(
            "return !!document.querySelector('#le-table thead')") else None, what="the lights table")
        assert sorted(found["lights"]) == list(range(1, 13))
        assert found["scroll"] <= found["client"]  # the box needs no scrolling to show lights 11 and 12
        assert found["right"] <= found["inner"]
    assert console_errors(sbr) == []
