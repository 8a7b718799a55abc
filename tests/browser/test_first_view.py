"""A page comes with its first view: the figures of the state its URL asks for are in the answer that
brings the page (pages/_protocol.first_view), so a first load or a switch asks the server once, and
what is drawn is the URL's state."""

from __future__ import annotations

import pytest
from selenium.webdriver.common.by import By

from .helpers import console_errors, open_page, plot, text, wait_for, wait_for_figures

ANSWERS_JS = """
window.__answered = [];
const fetch0 = window.fetch;
window.fetch = function (input, init) {
  const answer = fetch0.apply(this, arguments);
  if (String(input && input.url || input).indexOf('_dash-update-component') >= 0) {
    answer.then(r => r.clone().json()).then(j => window.__answered.push(Object.keys(j.response || {})),
                                             () => window.__answered.push(['?']));
  }
  return answer;
};
"""
"""Recorded from the document's start (before Dash's scripts): the components each callback's answer
changes, one list per answer."""

PAGES = [  # a URL, a figure it draws, and what that figure must show of the URL's state
    ("/library?solution=squared", "lib-genome", "#lib-details", "squared"),
    ("/explore?solution=squared&duration=70", "ex-arena", "#ex-summary", "T = 70"),
    ("/rainclouds?solutions=squared&t0=50&t1=100", "rc-graph", "#rc-conditions", "squared"),
    ("/lesions?solution=squared&duration=120", "le-intact", "#le-condition", "T = 120"),
    ("/probes?solution=squared&duration=150", "pr-graph", "#pr-condition", "squared"),
    ("/beyond?solution=squared&duration=90", "by-intact", "#by-condition", "T = 90"),
]


@pytest.fixture
def answers(sbr):
    hook = sbr.driver.execute_cdp_cmd("Page.addScriptToEvaluateOnNewDocument", {"source": ANSWERS_JS})
    yield lambda: sbr.driver.execute_script("return window.__answered")
    sbr.driver.execute_cdp_cmd("Page.removeScriptToEvaluateOnNewDocument", {"identifier": hook["identifier"]})


@pytest.mark.parametrize(("url", "graph", "note", "words"), PAGES, ids=[p[0].split("?")[0] for p in PAGES])
def test_a_first_load_asks_once_and_draws_the_urls_state(sbr, answers, url, graph, note, words):
    open_page(sbr, url)
    wait_for_figures(sbr)
    wait_for(lambda: (plot(sbr, graph) or {}).get("traces"), what=f"{graph} drawn with its traces")
    assert words in text(sbr, note)
    assert answers() == [["_pages_content", "_pages_store"]]  # the router's answer, and nothing after it
    assert console_errors(sbr) == []


def test_a_switch_asks_once_and_a_change_asks_again(sbr, answers):
    open_page(sbr, "/")
    wait_for_figures(sbr)
    before = len(answers())
    sbr.driver.find_element(By.CSS_SELECTOR, ".nav-link[href='/lesions']").click()
    wait_for(lambda: sbr.driver.find_elements(By.CSS_SELECTOR, "#le-intact .js-plotly-plot"), what="Lesions")
    wait_for_figures(sbr, at_least=3)
    assert answers()[before:] == [["_pages_content", "_pages_store"]]
    # the page's own callback still answers a change of its controls
    box = sbr.driver.find_element(By.CSS_SELECTOR, "#le-threshold")
    box.clear()
    box.send_keys("0.8\n")
    wait_for(lambda: "below 0.8" in text(sbr, "#le-condition"), what="the new threshold shown")
    assert any("le-intact" in ids for ids in answers()[before + 1:])
    assert console_errors(sbr) == []
