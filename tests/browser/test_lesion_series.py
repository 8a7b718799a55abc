"""Issue 13 on the analysis pages, in headless Chromium against the shipped solutions (``sbr``).

Lesions opens at the solution's own evolution T, shows the picked light's time series intact and
lesioned (the light in the URL), and marks the sigmoid's threshold |m| = p with the share of time
below it; Rainclouds' own-ψ view says under which function each ψ was made.
"""

from __future__ import annotations

import pytest

from .helpers import choose, click, console_errors, open_page, query, text, wait_for

pytestmark = pytest.mark.browser

FIGURE_JS = """
const gd = document.querySelector(arguments[0] + ' .js-plotly-plot');
if (!gd || !gd._fullData || !gd._fullData.length) { return null; }
const list = (v) => (v && v.length !== undefined) ? Array.from(v).map(Number) : [];
return {
    traces: gd._fullData.map(t => ({name: t.name, yaxis: t.yaxis || null, y: list(t.y)})),
    shapes: (gd.layout.shapes || []).map(s => ({y0: s.y0, yref: s.yref})),
    titles: (gd.layout.annotations || []).map(a => a.text),
};
"""


def figure(br, graph_id):
    return br.driver.execute_script(FIGURE_JS, f"#{graph_id}")


def left_psi(br, graph_id, axis="y"):
    """The left sensor's ψ in a Lesions time series (None until drawn)."""
    data = figure(br, graph_id)
    if not data:
        return None
    psi = (t["y"] for t in data["traces"] if t["name"] == "ψ (interference)" and t["yaxis"] == axis)
    return next(psi, None)


def right_psi(br, graph_id):
    """The right sensor's ψ (the second row) in a Lesions time series (None until drawn)."""
    return left_psi(br, graph_id, axis="y2")


def test_lesions_open_at_the_evolution_t_and_show_the_picked_lights_series(sbr):
    open_page(sbr, "/lesions?solution=squared&lesions=interference-left")
    wait_for(lambda: "6 of 12" in text(sbr, "#le-lesioned-title"), timeout=20,
             what="squared at its evolution T = 20: 6 of 12 lights without left interference")
    wait_for(lambda: query(sbr).get("duration") == "20" and query(sbr).get("light") == "1",
             what="duration=20 and light=1 in the URL")
    before = left_psi(sbr, "le-series-intact")
    choose(sbr, "le-light", "clock light 5")
    wait_for(lambda: query(sbr).get("light") == "5", what="light=5 in the URL")
    wait_for(lambda: text(sbr, "#le-series-title") == "Time series of clock light 5, 0 ≤ t ≤ 20",
             what="the series title of light 5")
    wait_for(lambda: left_psi(sbr, "le-series-intact") not in (None, before), what="light 5's series")
    scroll_to(sbr, "#le-series-lesioned")  # drawn as the reader comes near it
    wait_for(lambda: left_psi(sbr, "le-series-lesioned"), what="the lesioned series")
    intact, lesioned = left_psi(sbr, "le-series-intact"), left_psi(sbr, "le-series-lesioned")
    assert max(intact) > 0.1
    assert max(abs(v) for v in lesioned) == 0
    assert text(sbr, "#le-series-lesioned-title") == "No left interference: light 5"
    assert console_errors(sbr) == []


def scroll_to(br, selector):
    br.driver.execute_script("document.querySelector(arguments[0]).scrollIntoView({block: 'center'});",
                             selector)


def test_the_lesioned_series_is_drawn_as_the_reader_scrolls_toward_it_and_then_follows_the_controls(sbr):
    """At 1280x800 it starts 1.8 screens down: a first load draws the arenas and the intact series only."""
    open_page(sbr, "/lesions?solution=squared&lesions=interference-left&light=2")
    wait_for(lambda: left_psi(sbr, "le-series-intact"), timeout=20, what="the intact series")
    assert figure(sbr, "le-series-lesioned") is None
    top = sbr.driver.execute_script("return document.querySelector('#le-series-lesioned')"
                                    ".getBoundingClientRect().top / window.innerHeight")
    assert top > 1.5  # more than half a screen below the first one
    scroll_to(sbr, "#le-series-lesioned")
    wait_for(lambda: left_psi(sbr, "le-series-lesioned"), what="the lesioned series, once near")
    assert max(abs(v) for v in left_psi(sbr, "le-series-lesioned")) == 0  # no left interference
    assert max(abs(v) for v in right_psi(sbr, "le-series-lesioned")) > 0.1
    click(sbr, "#le-lesions input[value='interference-right']")  # seen once: it follows the controls
    wait_for(lambda: "interference-right" in query(sbr).get("lesions", ""), what="both lesions in the URL")
    wait_for(lambda: max(abs(v) for v in right_psi(sbr, "le-series-lesioned") or [1]) == 0,
             what="the lesioned series without right interference")
    assert console_errors(sbr) == []


def test_a_sigmoid_solution_shows_its_threshold_and_the_share_below_it(sbr):
    open_page(sbr, "/lesions?solution=sigmoid&lesions=interference-left&light=3")
    wait_for(lambda: figure(sbr, "le-series-intact") and len(figure(sbr, "le-series-intact")["shapes"]) == 3,
             timeout=20, what="the cursor and the two threshold lines")
    shapes = figure(sbr, "le-series-intact")["shapes"][1:]
    assert sorted(s["y0"] for s in shapes) == [-0.5, 0.5]
    assert {s["yref"] for s in shapes} == {"y3"}
    assert query(sbr).get("duration") == "10"  # the sigmoid solution's evolution T
    words = text(sbr, "#le-shares")
    assert "Intact: light 3, |m_L| < 0.5 for" in words
    assert "of 0 ≤ t ≤ 10" in words
    choose(sbr, "le-solution", "squared")
    wait_for(lambda: query(sbr).get("solution") == "squared" and query(sbr).get("duration") == "20",
             timeout=20, what="picking squared sets T to its evolution T, 20")
    wait_for(lambda: text(sbr, "#le-shares") == "", what="no threshold under the squared interference")


def test_the_own_psi_view_of_the_rainclouds_names_each_function(sbr):
    open_page(sbr, "/rainclouds?solutions=control,sigmoid&t0=20&t1=50&psi=0")
    wait_for(lambda: figure(sbr, "rc-graph") and len(figure(sbr, "rc-graph")["shapes"]) == 4, timeout=20,
             what="± p across the sigmoid's clouds in both panels")
    assert "sigmoid (sigmoid): |m_L| < 0.5 for" in text(sbr, "#rc-shares")
    click(sbr, "#rc-psi input[value='own']")
    wait_for(lambda: query(sbr).get("psi") == "own", what="psi=own in the URL")
    def first_title():
        return ((figure(sbr, "rc-graph") or {}).get("titles") or [""])[0]

    wait_for(lambda: first_title().startswith("ψ(m<sub>L</sub>) under"), what="the own-ψ panel titles")
    assert figure(sbr, "rc-graph")["shapes"] == []  # the threshold is |m|, drawn in the motor view only
    assert console_errors(sbr) == []
