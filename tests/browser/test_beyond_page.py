"""The Beyond page (replayed interference, neuron lesions) in headless Chromium, on the shipped solutions."""

from __future__ import annotations

import pytest
from selenium.webdriver.common.by import By

from .helpers import choose, click, console_errors, open_page, query, set_number, text, traces, wait_for

pytestmark = pytest.mark.browser


def counts(br):
    """{replay or neuron: 'n of 12'} from the counts table."""
    rows = br.driver.find_elements(By.CSS_SELECTOR, "#by-counts tbody tr")
    cells = [[c.text for c in r.find_elements(By.CSS_SELECTOR, "td")] for r in rows]
    return {c[0]: c[1] for c in cells if len(c) >= 2}


def test_replay_view_shows_intact_and_yoked_runs_and_a_counts_table(sbr):
    open_page(sbr, "/beyond?solution=squared")
    wait_for(lambda: traces(sbr, "by-intact") and traces(sbr, "by-replayed"), timeout=20, what="both arenas")
    wait_for(lambda: "yoked +6" in counts(sbr), timeout=20, what="the counts table")
    table = counts(sbr)
    assert table["intact"] == "12 of 12"
    assert table["own"] == "12 of 12"
    assert table["yoked +6"] == "0 of 12"  # the squared solution needs its interference to be its own
    assert "0 of 12" in text(sbr, "#by-replayed-title")
    assert query(sbr)["mode"] == "yoked"
    assert query(sbr)["yoked"] == "+6"
    assert console_errors(sbr) == []


def test_replay_controls_change_the_run_and_the_url(sbr):
    open_page(sbr, "/beyond?solution=squared&mode=own")
    wait_for(lambda: "12 of 12" in text(sbr, "#by-replayed-title"), timeout=20, what="the own replay")
    click(sbr, "#by-mode input[value='delayed']")
    set_number(sbr, "#by-delay", 1)
    wait_for(lambda: query(sbr).get("delay") == "1", timeout=20, what="the delay in the URL")
    wait_for(lambda: "delayed 1" in text(sbr, "#by-replayed-title"), timeout=20, what="the delayed title")
    assert query(sbr)["mode"] == "delayed"
    sbr.driver.get(sbr.driver.current_url)  # the URL reproduces the view
    wait_for(lambda: "delayed 1" in text(sbr, "#by-replayed-title"), timeout=20, what="the same view")


def test_mean_and_constant_replays_and_the_mean_reading(sbr):
    open_page(sbr, "/beyond?solution=squared&mode=mean")
    wait_for(lambda: "its mean" in text(sbr, "#by-replayed-title"), timeout=20, what="the mean replay")
    table = counts(sbr)
    assert table["mean"] == "12 of 12"  # the squared solution needs only the mean of its ψ
    assert table["removed"] == "3 of 12"
    assert text(sbr, "#by-reading").startswith("Needs only its mean: yes.")
    click(sbr, "#by-mode input[value='constant']")
    set_number(sbr, "#by-constant", 0.2)
    wait_for(lambda: query(sbr).get("constant") == "0.2", timeout=20, what="the constant in the URL")
    wait_for(lambda: "constant 0.2" in text(sbr, "#by-replayed-title"), timeout=20, what="the constant title")
    assert query(sbr)["mode"] == "constant"
    assert console_errors(sbr) == []


def test_neuron_view_lists_every_single_neuron_lesion(sbr):
    open_page(sbr, "/beyond?view=neurons&solution=squared&clamp=0")
    wait_for(lambda: len(counts(sbr)) == 11, timeout=30, what="11 rows")
    table = counts(sbr)
    assert table["intact"] == "12 of 12"
    assert table["7 (interneuron) clamped"] == "12 of 12"  # the paper's numbers: index 6 is neuron 7
    assert table["5 (interneuron) clamped"] == "0 of 12"
    assert table["2 (right input) clamped"] == "0 of 12"
    assert not sbr.driver.find_element(By.ID, "by-arenas").is_displayed()
    assert query(sbr)["clamp"] == "0"


def test_bad_url_values_show_a_message_and_fall_back(sbr):
    open_page(sbr, "/beyond?mode=echo&delay=-1&yoked=+40")
    message = sbr.wait_for_element_by_css_selector("#by-url-message .message").text
    assert "mode" in message
    assert "delay" in message
    assert "yoked" in message
    wait_for(lambda: traces(sbr, "by-replayed"), timeout=20, what="the default view")


def test_the_lesions_page_neuron_picker_clamps_a_neuron(sbr):
    """Neurons numbered 1..10 as the paper does; an older URL's neuron=6 (the index) still opens neuron 7."""
    open_page(sbr, "/lesions?solution=squared&lesions=intact&neuron=6&clamp=0&duration=20")
    wait_for(lambda: "Neuron 7 clamped to 0: 12 of 12" in text(sbr, "#le-lesioned-title"), timeout=20,
             what="neuron 7 clamped")
    assert "7 (interneuron)" in text(sbr, "#le-neuron")
    wait_for(lambda: query(sbr).get("clamp_neuron") == "7", what="the URL in the paper's numbering")
    assert "neuron" not in query(sbr)
    choose(sbr, "le-neuron", "5 (interneuron)")
    wait_for(lambda: "Neuron 5 clamped to 0: 0 of 12" in text(sbr, "#le-lesioned-title"), timeout=20,
             what="neuron 5 clamped")
    assert query(sbr)["clamp_neuron"] == "5"
    assert query(sbr)["clamp"] == "0"
    intact, lesioned = traces(sbr, "le-intact"), traces(sbr, "le-lesioned")
    assert intact["light 12"]["x"][-1] != lesioned["light 12"]["x"][-1]
    assert console_errors(sbr) == []


def test_robustness_view_draws_one_curve_per_solution_and_keeps_them_in_the_url(sbr):
    open_page(sbr, "/beyond?view=robustness&solutions=squared,sigmoid&duration=20")
    wait_for(lambda: traces(sbr, "by-robustness-graph"), timeout=20, what="the robustness curves")
    curves = traces(sbr, "by-robustness-graph")
    assert set(curves) == {"squared", "sigmoid"}
    wait_for(lambda: len(counts(sbr)) == 2, what="the table")
    cells = [[c.text for c in r.find_elements(By.CSS_SELECTOR, "td")]
             for r in sbr.driver.find_elements(By.CSS_SELECTOR, "#by-counts tbody tr")]
    squared = next(row for row in cells if row[0] == "squared")
    assert squared[1] == "0.5"
    assert squared[3] == "12"
    assert squared[4] == "0.45-0.5"
    choose(sbr, "by-solutions", "ancestor", exact=True)  # not the study's exhibit, whose name says ancestor=
    wait_for(lambda: traces(sbr, "by-robustness-graph") and len(traces(sbr, "by-robustness-graph")) == 3,
             timeout=20, what="a third curve")
    assert query(sbr)["solutions"] == "squared,sigmoid,ancestor"
    assert "lam" not in query(sbr)
    assert console_errors(sbr) == []
