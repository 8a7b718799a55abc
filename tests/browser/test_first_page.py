"""A first load draws its page from the layout's answer, without the router's round trip, and works as
one the router drew: the page's callbacks, its title, the navbar and the browser's back button.
(The server's side is tests/test_first_page.py.)"""

from __future__ import annotations

from selenium.webdriver.common.by import By

from .helpers import click, console_errors, open_with_figures, text, wait_for, wait_for_figures

REQUESTS_JS = """
window.__outputs = [];
window.__answered = [];
const fetch0 = window.fetch;
window.fetch = function (input, init) {
  const answer = fetch0.apply(this, arguments);
  if (String(input && input.url || input).indexOf('_dash-update-component') >= 0) {
    try { window.__outputs.push(JSON.parse(init.body).output); } catch (e) { window.__outputs.push('?'); }
    answer.then(r => r.clone().json()).then(j => window.__answered.push(Object.keys(j.response || {})),
                                             () => window.__answered.push('?'));
  }
  return answer;
};
"""
"""Recorded from the document's start (before Dash's scripts): every callback request's outputs, and the
components each answer changes."""


def _router_calls(br) -> int:
    outputs = br.driver.execute_script("return window.__outputs")
    return sum("_pages_content.children" in str(o) for o in outputs)


def test_a_first_load_needs_no_router_call_and_the_page_then_works_as_ever(sbr):
    driver = sbr.driver
    hook = driver.execute_cdp_cmd("Page.addScriptToEvaluateOnNewDocument", {"source": REQUESTS_JS})
    try:
        open_with_figures(sbr, "/library?solution=squared", at_least=1)
        assert _router_calls(sbr) == 0
        assert driver.title == "selfcause: Library"
        assert "squared" in text(sbr, "#lib-details")  # the page's own first callback ran
        rows = driver.find_elements(By.CSS_SELECTOR, "#lib-table tr.selected")
        assert [r.get_attribute("data-solution") for r in rows] == ["squared"]  # marked by the layout
        answered = driver.execute_script("return window.__answered")
        assert any("lib-genome" in ids for ids in answered)
        assert not any("lib-table" in ids for ids in answered)  # the first call leaves the table be
        assert driver.execute_script("return typeof regeneratorRuntime.mark") == "function"
        assert driver.execute_script("return typeof window._babelPolyfill") == "undefined"

        driver.find_element(By.CSS_SELECTOR, ".nav-link[href='/rainclouds']").click()
        wait_for(lambda: driver.find_elements(By.CSS_SELECTOR, "#rc-graph"), what="Rainclouds")
        wait_for_figures(sbr)
        assert _router_calls(sbr) == 1  # a switch is the router's, as before
        wait_for(lambda: driver.title == "selfcause: Rainclouds", what="the Rainclouds title")

        driver.back()
        wait_for(lambda: "squared" in text(sbr, "#lib-details"), what="Library again, squared shown")
        assert driver.current_url.endswith("/library?solution=squared")
        wait_for(lambda: driver.title == "selfcause: Library", what="the Library title")
        assert console_errors(sbr) == []
    finally:
        driver.execute_cdp_cmd("Page.removeScriptToEvaluateOnNewDocument", {"identifier": hook["identifier"]})


def test_picking_another_solution_marks_its_row(sbr):
    """The first call leaves the layout's table as it is; a later pick draws it again, the new row marked."""
    open_with_figures(sbr, "/library?solution=squared")
    click(sbr, "#lib-solution")
    option = wait_for(lambda: next((o for o in sbr.driver.find_elements(By.CSS_SELECTOR, "[role=option]")
                                    if o.text.strip() == "ancestor"), None), what="the ancestor option")
    sbr.driver.execute_script("arguments[0].click();", option)  # its list may open under the search box
    def marked():
        rows = sbr.driver.find_elements(By.CSS_SELECTOR, "#lib-table tr.selected")
        return [r.get_attribute("data-solution") for r in rows] == ["ancestor"]

    wait_for(marked, what="the ancestor's row marked")
    assert console_errors(sbr) == []
