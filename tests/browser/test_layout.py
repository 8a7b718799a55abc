"""Every page on a projector and a tablet: no sideways scroll, readable figures; Enter applies; figures save.

Issue 13 ("The explorer in a classroom"): at 1280×800, 1024×768 and 768×1024 no page scrolls sideways
once its figures are drawn and every figure is at least READABLE px wide and inside the window; a
value typed in a slider's box applies on Enter (without leaving the box); every figure's mode bar
has a PNG and an SVG download, and both download a real image. On the shipped solutions (``sbr``).
"""

from __future__ import annotations

import time
from pathlib import Path

import pytest
from selenium.webdriver.common.keys import Keys

from .helpers import (
    console_errors,
    figures,
    open_page,
    open_with_figures,
    plot,
    query,
    viewport,
    wait_for,
    wait_for_figures,
)

pytestmark = pytest.mark.browser

SIZES = [(1280, 800), (1024, 768), (768, 1024)]
PAGES = {  # path: the figures it shows once drawn (Beyond's robustness figure is hidden in its first view)
    "/": 2, "/explore": 2, "/rainclouds": 1, "/lesions": 2, "/probes": 1, "/paper": 14,
    "/strategies?view=census": 2, "/strategies?view=why": 1, "/beyond": 2, "/evolve": 1, "/library": 1,
    "/lesson": 1, "/lesson/5?present=1": 1,
}
READABLE = 300
"""The narrowest a figure may be, in CSS pixels (a pair of arenas side by side on a 768 px tablet)."""
TALL = 240
"""The lowest a figure may be (the Model's robot is 250 px; each page sets its figures' heights)."""
PNG_TITLE = "Download plot as a PNG"
SVG_TITLE = "Download plot as SVG"


@pytest.mark.parametrize("size", SIZES, ids=[f"{w}x{h}" for w, h in SIZES])
@pytest.mark.parametrize("path", list(PAGES))
def test_the_page_fits_the_window_and_its_figures_are_readable(sbr, path, size):
    with viewport(sbr, *size):
        found = open_with_figures(sbr, path, at_least=PAGES[path])
        time.sleep(0.3)  # a responsive figure redraws to its box's width after the window's size is set
        found = figures(sbr)
        width = found["innerWidth"]
        assert width == size[0]
        assert found["scrollWidth"] <= width, f"{path} at {size} scrolls sideways ({found['scrollWidth']} px)"
        for fig in found["plots"]:
            assert fig["width"] >= READABLE, f"{path} at {size}: {fig['id']} is {fig['width']:.0f} px wide"
            assert fig["height"] >= TALL, f"{path} at {size}: {fig['id']} is {fig['height']:.0f} px tall"
            inside = fig["left"] >= 0 and fig["right"] <= width + 0.5
            assert inside, f"{path} at {size}: {fig['id']} is cut off"
    assert console_errors(sbr) == []


@pytest.mark.parametrize("path", list(PAGES))
def test_every_figure_has_a_png_and_an_svg_download(sbr, path):
    found = open_with_figures(sbr, path, at_least=PAGES[path])
    for fig in found["plots"]:
        assert PNG_TITLE in fig["buttons"], (path, fig["id"], fig["buttons"])
        assert SVG_TITLE in fig["buttons"], (path, fig["id"], fig["buttons"])


def _downloaded(folder: Path, name: str):
    done = folder / name
    return done if done.exists() and done.stat().st_size > 0 else None


def test_a_paper_figure_downloads_as_png_and_svg(sbr):
    folder = Path(sbr.download_path)
    open_with_figures(sbr, "/paper", at_least=PAGES["/paper"])
    for title in (PNG_TITLE, SVG_TITLE):  # the mode bar shows on hover: clicked through the DOM here
        sbr.driver.execute_script("document.querySelector('#figure-1 .modebar-btn[data-title=\"'"
                                  " + arguments[0] + '\"]').click();", title)
    png = wait_for(lambda: _downloaded(folder, "selfcause-1-arena-pf-graph.png"), timeout=30, what="the PNG")
    svg = wait_for(lambda: _downloaded(folder, "selfcause-1-arena-pf-graph.svg"), timeout=30, what="the SVG")
    assert png.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
    text = svg.read_text()
    assert text.lstrip().startswith("<svg")
    assert text.count("<path") > 50


def _slider_box(br, box_id):
    """The number box beside a slider (pages/_slider.py): the input the page reads."""
    return br.wait_for_element_by_css_selector(f"input#{box_id}")


def _type_and_enter(br, box, value):
    box.send_keys(Keys.CONTROL, "a")
    box.send_keys(Keys.DELETE)
    box.send_keys(str(value), Keys.ENTER)  # no Tab: the box keeps the focus


def _focused(br, box):
    return br.driver.execute_script("return document.activeElement === arguments[0];", box)


@pytest.mark.parametrize(("path", "slider", "key", "value", "graph"), [
    ("/?lam=0.5&s=0", "mo-lam", "lam", "0.25", "mo-psi"),
    ("/?lam=0.5&s=0", "mo-s", "s", "0.4", "mo-psi"),
    ("/explore?lam=0&interference=squared&duration=20", "ex-lam", "lam", "0.5", "ex-arena"),
    ("/lesions?solution=squared&duration=50", "le-duration", "duration", "20", "le-lesioned"),
], ids=["model-lambda", "model-s", "explore-lambda", "lesions-T"])
def test_enter_in_a_sliders_box_applies_the_value(sbr, path, slider, key, value, graph):
    open_page(sbr, path)
    wait_for(lambda: plot(sbr, graph) and plot(sbr, graph)["traces"], timeout=60, what=f"the figure {graph}")
    before = plot(sbr, graph)
    box = _slider_box(sbr, slider)
    _type_and_enter(sbr, box, value)
    wait_for(lambda: query(sbr).get(key) == value, timeout=30, what=f"{key}={value} in the URL after Enter")
    wait_for(lambda: plot(sbr, graph) and plot(sbr, graph) != before, timeout=60, what=f"a new {graph}")
    assert _focused(sbr, box), "Enter took the focus away from the box"
    assert box.get_attribute("value") == value
    assert console_errors(sbr) == []


def test_enter_applies_again_without_leaving_the_box(sbr):
    """Enter applies the typed value and the box keeps the focus: the next value typed still applies."""
    open_page(sbr, "/explore?lam=0&interference=squared&duration=20")
    wait_for(lambda: plot(sbr, "ex-arena") and plot(sbr, "ex-arena")["traces"], timeout=60, what="the arena")
    box = _slider_box(sbr, "ex-lam")
    for value in ("0.5", "0.25", "0.5"):
        _type_and_enter(sbr, box, value)
        wait_for(lambda v=value: query(sbr).get("lam") == v, timeout=30, what=f"lam={value} in the URL")
        assert _focused(sbr, box)
    assert console_errors(sbr) == []


def test_enter_in_a_text_box_applies_it(sbr):
    open_page(sbr, "/")
    wait_for(lambda: plot(sbr, "mo-psi"), what="the interference figure")
    box = sbr.wait_for_element_by_css_selector("#mo-custom")
    box.send_keys("m**2 / 2", Keys.ENTER)
    wait_for(lambda: query(sbr).get("psi") == "m**2 / 2", timeout=30, what="psi in the URL after Enter")
    assert _focused(sbr, box)


ORDER_JS = """
const top = (selector) => document.querySelector(selector).getBoundingClientRect().top;
const nav = Array.from(document.querySelectorAll('.nav-link'))
    .map(a => Math.round(a.getBoundingClientRect().top));
return {intro: top('.model-intro'), figures: top('.model-figures'), details: top('.model-details'),
        navRows: new Set(nav).size};
"""


@pytest.mark.parametrize("size", [(1280, 800), (768, 1024)], ids=["1280x800", "768x1024"])
def test_the_model_pages_figures_come_before_its_equations_on_a_narrow_screen(sbr, size):
    with viewport(sbr, *size):
        open_page(sbr, "/")
        wait_for_figures(sbr, at_least=2)
        where = sbr.driver.execute_script(ORDER_JS)
        assert where["navRows"] == 1  # the eleven links on one row (the brand above them at 768 px)
        if size[0] >= 1200:  # beside the text
            assert where["figures"] == pytest.approx(where["intro"], abs=40)
            assert where["details"] > where["intro"]
        else:  # after the introduction, before the sensors' and the network's equations
            assert where["intro"] < where["figures"] < where["details"]
