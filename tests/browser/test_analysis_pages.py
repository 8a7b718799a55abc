"""The analysis pages in headless Chromium, against the shipped solutions (``sbr``, see conftest).

Each page loads without console errors, a control change changes the figure,
a lesion or a probe changes the simulated data compared with the intact run,
and every link on the Paper figures page opens its view with those values in
the controls.
"""

from __future__ import annotations

import time

import pytest
from selenium.webdriver.common.by import By

from .helpers import (
    DRAWN_JS,
    TRACES_JS,
    click,
    console_errors,
    open_page,
    query,
    scroll_through_paper,
    set_number,
    text,
    traces,
    wait_for,
)

pytestmark = pytest.mark.browser



def ytitle(br, graph_id):
    data = br.driver.execute_script(TRACES_JS, f"#{graph_id}")
    return data and data["ytitle"]


def medians(br):
    """The median of every box, left panel then right (names repeat across the panels)."""
    data = br.driver.execute_script(TRACES_JS, "#rc-graph")
    return data and [t["median"][0] for t in data["traces"] if t["type"] == "box"]


def checked(br, checklist_id, value):
    return br.driver.find_element(By.CSS_SELECTOR, f"#{checklist_id} input[value='{value}']").is_selected()


def test_the_analysis_pages_load_without_console_errors(sbr):
    open_page(sbr, "/rainclouds")
    wait_for(lambda: medians(sbr) and len(medians(sbr)) == 10, timeout=15, what="10 raincloud boxes")
    open_page(sbr, "/lesions")
    wait_for(lambda: traces(sbr, "le-intact") and traces(sbr, "le-lesioned"), timeout=15, what="both arenas")
    open_page(sbr, "/probes")
    wait_for(lambda: traces(sbr, "pr-graph"), timeout=15, what="the probe time series")
    open_page(sbr, "/paper")
    assert len(sbr.driver.find_elements(By.CSS_SELECTOR, ".paper-part")) == 14  # Figure 12: two parts
    # Figure 1 comes drawn in the layout (pages/paper.py DRAWN_AT_ONCE); the other 13 parts wait
    assert len(sbr.driver.find_elements(By.CSS_SELECTOR, "[data-paper-part]")) == 13
    assert sbr.driver.find_elements(By.CSS_SELECTOR, "#figure-1 .paper-graph")
    scroll_through_paper(sbr)
    assert len(sbr.driver.find_elements(By.CSS_SELECTOR, ".paper-graph")) == 14
    assert console_errors(sbr) == []



def test_paper_figures_are_drawn_as_they_come_near_the_screen(sbr):
    """The first screens' figures are drawn at once, the others only when scrolled to (drawing all 14 at
    load kept the browser busy for seconds)."""
    open_page(sbr, "/paper")
    wait_for(lambda: sbr.driver.execute_script(DRAWN_JS) >= 2, timeout=30, what="the first figures")
    time.sleep(1.5)  # time enough for the rest, were they requested
    first = sbr.driver.execute_script(DRAWN_JS)
    assert 2 <= first < 14
    # the places not yet near the screen hold no graph at all (an empty one cost a draw apiece)
    assert len(sbr.driver.find_elements(By.CSS_SELECTOR, ".paper-graph")) == first
    sbr.driver.execute_script("document.getElementById('figure-13').scrollIntoView();")
    wait_for(lambda: sbr.driver.execute_script(DRAWN_JS) > first, timeout=30, what="Figure 13 drawn")
    scroll_through_paper(sbr)


def test_the_psi_switch_changes_the_rainclouds(sbr):
    open_page(sbr, "/rainclouds?solutions=ancestor,squared&t0=20&t1=50&psi=0")
    wait_for(lambda: medians(sbr) and len(medians(sbr)) == 4, timeout=15, what="4 boxes")
    before = medians(sbr)
    assert ytitle(sbr, "rc-graph") == "motor activity m"
    assert before[0] < -0.8
    click(sbr, "#rc-psi input[value='1']")
    wait_for(lambda: ytitle(sbr, "rc-graph") == "interference ψ = m²", what="the ψ view")
    wait_for(lambda: medians(sbr) != before, what="new boxes")
    assert all(m >= 0 for m in medians(sbr))
    wait_for(lambda: query(sbr).get("psi") == "1", what="psi=1 in the URL")
    assert "ancestor" in text(sbr, "#rc-stats")
    assert console_errors(sbr) == []


def test_a_lesion_changes_the_trajectories_and_the_counts(sbr):
    open_page(sbr, "/lesions?solution=squared&lesions=interference-left&duration=20&threshold=0.5")
    wait_for(lambda: "6 of 12" in text(sbr, "#le-lesioned-title"), timeout=15, what="6 of 12 reached")
    assert "12 of 12" in text(sbr, "#le-intact-title")
    wait_for(lambda: traces(sbr, "le-intact") and traces(sbr, "le-lesioned"), what="both arenas drawn")
    intact, lesioned = traces(sbr, "le-intact"), traces(sbr, "le-lesioned")
    assert intact["light 12"]["x"][-1] != lesioned["light 12"]["x"][-1]  # the simulated data differ
    click(sbr, "#le-lesions input[value='interference-right']")
    wait_for(lambda: "3 of 12" in text(sbr, "#le-lesioned-title"), what="3 of 12 with both removed")
    assert query(sbr)["lesions"] == "interference-left,interference-right"
    set_number(sbr, "#le-duration", 1000)
    wait_for(lambda: query(sbr).get("duration") == "1000", timeout=15, what="T = 1000")
    wait_for(lambda: "t ≥ 500" in text(sbr, "#le-key"), what="the long-run orbit types")
    assert console_errors(sbr) == []


def test_a_probe_changes_the_response_and_the_controls_change_the_probe(sbr):
    open_page(sbr, "/probes")
    wait_for(lambda: traces(sbr, "pr-graph"), timeout=15, what="the probe figure")
    data = traces(sbr, "pr-graph")
    a, b = data["A: intact: motor left"]["y"], data["B: no left interference: motor left"]["y"]
    assert max(abs(p - q) for p, q in zip(a, b, strict=True)) > 0.3
    probe = data["A: intact: probe right"]
    onset = next(t for t, p in zip(probe["x"], probe["y"], strict=True) if p > 0)
    assert onset == pytest.approx(8, abs=0.02)
    set_number(sbr, "#pr-onset", 5)
    wait_for(lambda: query(sbr).get("probe") == "right,spike-and-plateau,5,0.5,1", what="the new probe")

    def onset_drawn():
        probe = (traces(sbr, "pr-graph") or {}).get("A: intact: probe right")
        return probe and next(t for t, p in zip(probe["x"], probe["y"], strict=True) if p > 0)

    wait_for(lambda: onset_drawn() == pytest.approx(5, abs=0.02), what="the probe drawn at t = 5")
    assert "A: intact" in text(sbr, "#pr-response")
    assert console_errors(sbr) == []


def test_bad_values_show_messages_and_never_break_the_pages(sbr):
    open_page(sbr, "/lesions?duration=5000&lesions=brain")
    warning = sbr.wait_for_element_by_css_selector("#le-url-message .message-warning")
    assert "duration: must be >= 10 and <= 1000" in warning.text
    assert "unknown 'brain'" in warning.text
    wait_for(lambda: traces(sbr, "le-lesioned"), timeout=15, what="the default view")
    set_number(sbr, "#le-threshold", -1)
    error = sbr.wait_for_element_by_css_selector("#le-message .message-error")
    assert "threshold: must be > 0" in error.text
    open_page(sbr, "/probes")
    wait_for(lambda: traces(sbr, "pr-graph"), timeout=15, what="the probe figure")
    set_number(sbr, "#pr-onset", 25)
    error = sbr.wait_for_element_by_css_selector("#pr-message .message-error")
    assert "probe onset: 25 is not before the end of the run (T = 20)" in error.text
    assert console_errors(sbr) == []


def _open_paper_link(br, number):
    open_page(br, "/paper")
    click(br, f"#pf-link-{number}")


def test_paper_links_open_their_views_with_the_values_in_the_controls(sbr):
    _open_paper_link(sbr, 9)
    wait_for(lambda: "3 of 12" in text(sbr, "#le-lesioned-title"), timeout=15, what="Figure 9's lesion view")
    assert "squared" in sbr.find_element("#le-solution").text
    assert checked(sbr, "le-lesions", "interference-left")
    assert checked(sbr, "le-lesions", "interference-right")
    assert not checked(sbr, "le-lesions", "environment-left")
    assert sbr.find_element("#le-duration").get_attribute("value") == "20"
    assert query(sbr) == {"solution": "squared", "lesions": "interference-left,interference-right",
                          "duration": "20", "threshold": "0.5", "interference": "own", "light": "1"}

    _open_paper_link(sbr, 11)
    wait_for(lambda: traces(sbr, "pr-graph"), timeout=15, what="Figure 11's probe view")
    assert "squared" in sbr.find_element("#pr-solution").text
    assert "removed" in sbr.find_element("#pr-light").text
    assert sbr.find_element("#pr-onset").get_attribute("value") == "8"
    assert checked(sbr, "pr-b", "interference-left")
    assert not checked(sbr, "pr-a", "interference-left")

    _open_paper_link(sbr, 13)
    wait_for(lambda: query(sbr).get("solution") == "sinusoidal", timeout=15, what="Figure 13's probe view")
    # the link's own URL matches at once: wait for the page's controls before reading them
    assert sbr.wait_for_element_by_css_selector("#pr-side input[value=left]").is_selected()
    assert "spike" in sbr.find_element("#pr-kind").text
    assert sbr.find_element("#pr-onset").get_attribute("value") == "28"

    _open_paper_link(sbr, 8)
    wait_for(lambda: ytitle(sbr, "rc-graph") == "interference ψ = m²", timeout=15, what="Figure 8's ψ view")
    assert sbr.find_element("#rc-psi input[value='1']").is_selected()
    assert query(sbr)["solutions"] == "ancestor,control,squared"

    _open_paper_link(sbr, 3)
    wait_for(lambda: query(sbr).get("focus") == "6", timeout=15, what="Figure 3's Explore view")
    assert "ancestor" in sbr.wait_for_element_by_css_selector("#ex-solution").text
    assert "light 6" in sbr.find_element("#ex-focus").text
    assert sbr.find_element("#ex-duration").get_attribute("value") == "30"
    wait_for(lambda: "B" in text(sbr, "#ex-orbits"), what="the orbit types on Explore")
    assert console_errors(sbr) == []
