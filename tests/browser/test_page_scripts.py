"""Pages work without Dash's polyfill (tests/test_page_scripts.py: it is not loaded): the page's
first view, its title, the navbar and the browser's back button; and Library marks the row of the
solution it shows."""

from __future__ import annotations

from selenium.webdriver.common.by import By

from .helpers import click, console_errors, open_with_figures, text, wait_for, wait_for_figures


def test_a_first_load_works_without_the_polyfill(sbr):
    driver = sbr.driver
    open_with_figures(sbr, "/library?solution=squared", at_least=1)
    assert driver.title == "selfcause: Library"
    assert "squared" in text(sbr, "#lib-details")
    rows = driver.find_elements(By.CSS_SELECTOR, "#lib-table tr.selected")
    assert [r.get_attribute("data-solution") for r in rows] == ["squared"]  # marked by the layout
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


def test_picking_another_solution_marks_its_row(sbr):
    """The layout marks the row of the solution it shows; a later pick draws the table again, the new row
    marked."""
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
