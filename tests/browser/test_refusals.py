"""Refused values, in headless Chromium on the shipped solutions: a value typed outside a slider's range
is refused with a message (never clamped), the figure and the URL stay as they were, and a reload of
that URL shows the very same figure."""

from __future__ import annotations

import pytest

from .helpers import console_errors, open_page, plot, query, set_number, text, wait_for

pytestmark = pytest.mark.browser

HANDLE_JS = """
const thumb = document.querySelector('#' + arguments[0] + '-slider [role=slider]');
return thumb ? Number(thumb.getAttribute('aria-valuenow')) : null;
"""


def handle(br, box_id):
    """Where the slider beside number box ``box_id`` stands (its aria-valuenow)."""
    return br.driver.execute_script(HANDLE_JS, box_id)


def drawn(br, graph_id):
    """The graph's traces once it has some."""
    return wait_for(lambda: (plot(br, graph_id) or {}).get("traces") and plot(br, graph_id), timeout=90,
                    what=f"the figure {graph_id}")


def settled(br, graph_id, key):
    """The figure and the URL once the page has written its state (``key`` in the URL)."""
    figure = drawn(br, graph_id)
    wait_for(lambda: key in query(br), timeout=30, what=f"{key} in the URL")
    return figure, query(br)


def reload(br):
    """The page loaded again from the URL in the address bar."""
    br.driver.refresh()
    br.wait_for_element_by_css_selector("#_pages_content", timeout=15)


SLIDERS = [
    ("/explore?interference=squared&lam=0.5&duration=20", "ex-lam", "ex-arena", "#ex-message", "lam",
     0.5, {"1.5": "lam: must be between 0 and 1, got 1.5", "-0.2": "lam: must be between 0 and 1, got -0.2",
           "2": "lam: must be between 0 and 1, got 2"}),
    ("/?lam=0.5&s=0", "mo-lam", "mo-psi", "#mo-message", "lam", 0.5,
     {"1.5": "lam: must be >= 0 and <= 1, got 1.5"}),
    ("/?lam=0.5&s=0.2", "mo-s", "mo-psi", "#mo-message", "s", 0.2,
     {"-0.2": "s: must be >= 0 and <= 1, got -0.2"}),
    ("/lesions?solution=squared&duration=20", "le-duration", "le-lesioned", "#le-message", "duration", 20,
     {"5": "duration: must be >= 10 and <= 1000, got 5",
      "2000": "duration: must be >= 10 and <= 1000, got 2000"}),
    ("/rainclouds?solutions=ancestor,squared&interference=squared&lam=0.5", "rc-lam", "rc-graph",
     "#rc-message", "lam", 0.5, {"1.5": "lam: must be between 0 and 1, got 1.5"}),
    ("/beyond?view=replay&solution=squared&interference=squared&lam=0.5", "by-lam", "by-replayed",
     "#by-message", "lam", 0.5, {"-0.2": "must be between 0 and 1, got -0.2"}),
]


@pytest.mark.parametrize(("path", "box", "graph", "where", "key", "value", "refused"), SLIDERS,
                         ids=["explore-lambda", "model-lambda", "model-s", "lesions-T", "rainclouds-lambda",
                              "beyond-lambda"])
def test_a_value_typed_outside_a_sliders_range_is_refused_not_clamped(sbr, path, box, graph, where, key,
                                                                      value, refused):
    open_page(sbr, path)
    figure, url = settled(sbr, graph, key)
    for typed, words in refused.items():
        set_number(sbr, f"#{box}", typed)
        wait_for(lambda w=words: w in text(sbr, where), timeout=30, what=f"the message {words!r}")
        assert "message-error" in sbr.find_element(f"{where} .message").get_attribute("class")
        assert query(sbr) == url  # the URL still says what is shown
        assert handle(sbr, box) == pytest.approx(value)  # the slider did not move to the nearest end
        assert plot(sbr, graph) == figure  # nor did the figure change
    reload(sbr)
    assert drawn(sbr, graph) == figure  # the URL reloaded: the very same figure
    assert query(sbr) == url
    assert console_errors(sbr) == []


def test_a_time_typed_beyond_the_run_is_refused_and_the_robot_stays(sbr):
    open_page(sbr, "/explore?interference=squared&lam=0.5&duration=20&t=5")
    settled(sbr, "ex-timeseries", "t")
    set_number(sbr, "#ex-time", 25)
    wait_for(lambda: "t: must be between 0 and 20, got 25" in text(sbr, "#ex-time-message"),
             what="the time's message")
    assert query(sbr)["t"] == "5"
    assert handle(sbr, "ex-time") == pytest.approx(5)
    assert plot(sbr, "ex-timeseries")["shapes"][0]["x0"] == 5  # the cursor stayed
    set_number(sbr, "#ex-time", 12)
    wait_for(lambda: query(sbr).get("t") == "12", what="t = 12 in the URL")
    assert text(sbr, "#ex-time-message") == ""
    assert handle(sbr, "ex-time") == pytest.approx(12)  # a good value moves the slider too
    assert console_errors(sbr) == []


@pytest.mark.parametrize(("path", "graph", "typed"), [
    ("/beyond?view=replay&solution=squared&interference=custom&psi=abs(m)**2&lam=0.5&mode=delayed&delay=1"
     "&sides=left", "by-replayed", [("#by-psi", "m.real", "#by-message", "attribute access is not allowed")]),
    ("/lesions?solution=squared&interference=custom&psi=abs(m)**2&lam=0.3&duration=20", "le-lesioned",
     [("#le-lam", "1.5", "#le-message", "lam: must be between 0 and 1, got 1.5"),
      ("#le-psi", "m.real", "#le-message", "attribute access is not allowed")]),
    ("/explore?interference=squared&lam=0.5&duration=20", "ex-arena",
     [("#ex-duration", "500", "#ex-message", "duration: must be > 0 and <= 200, got 500")]),
    ("/probes?solution=squared&duration=20", "pr-graph",
     [("#pr-onset", "25", "#pr-message", "is not before the end of the run")]),
    ("/rainclouds?solutions=ancestor,squared&t0=20&t1=50", "rc-graph",
     [("#rc-t1", "10", "#rc-message", "must be before the end")]),
], ids=["beyond-psi", "lesions-psi-and-lambda", "explore-duration", "probes-onset", "rainclouds-window"])
def test_after_a_refused_value_the_url_still_reloads_the_figure_shown(sbr, path, graph, typed):
    open_page(sbr, path)
    figure, url = settled(sbr, graph, "solution" if "solutions=" not in path else "solutions")
    for selector, value, where, words in typed:
        set_number(sbr, selector, value)
        wait_for(lambda w=words, at=where: w in text(sbr, at), timeout=30, what=f"the message {words!r}")
        assert query(sbr) == url
    reload(sbr)
    assert drawn(sbr, graph) == figure
    assert query(sbr) == url
    assert console_errors(sbr) == []
