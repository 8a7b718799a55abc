"""Pages work without Dash's polyfill (tests/test_page_scripts.py: it is not loaded): the page's
callbacks, its title, the navbar and the browser's back button; and Library's first callback leaves
the table its layout drew."""

from __future__ import annotations

from selenium.webdriver.common.by import By

from .helpers import click, console_errors, open_with_figures, text, wait_for, wait_for_figures

REQUESTS_JS = """
window.__answered = [];
const fetch0 = window.fetch;
window.fetch = function (input, init) {
  const answer = fetch0.apply(this, arguments);
  if (String(input && input.url || input).indexOf('_dash-update-component') >= 0) {
    answer.then(r => r.clone().json()).then(j => window.__answered.push(Object.keys(j.response || {})),
                                             () => window.__answered.push('?'));
  }
  return answer;
};
"""
"""Recorded from the document's start (before Dash's scripts): the components each callback's answer
changes."""


def test_a_first_load_works_without_the_polyfill_and_library_draws_its_table_once(sbr):
    driver = sbr.driver
    hook = driver.execute_cdp_cmd("Page.addScriptToEvaluateOnNewDocument", {"source": REQUESTS_JS})
    try:
        open_with_figures(sbr, "/library?solution=squared", at_least=1)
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
