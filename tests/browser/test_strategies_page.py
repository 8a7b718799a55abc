"""The Strategies page in headless Chromium, on the shipped census (``sbr``, see conftest)."""

from __future__ import annotations

import pytest
from selenium.webdriver.common.by import By

from selfcause.census import read_census
from selfcause.paths import shipped_census_dir as default_census_dir

from .helpers import console_errors, open_page, query, wait_for

pytestmark = pytest.mark.browser

BARS_JS = """
const gd = document.querySelector('#st-counts .js-plotly-plot');
if (!gd || !gd._fullData || !gd._fullData.length) { return null; }
return gd._fullData.map(t => ({name: t.name, y: Array.from(t.y).map(Number), x: Array.from(t.x)}));
"""
POINTS_JS = """
const gd = document.querySelector('#st-scatter .js-plotly-plot');
if (!gd || !gd._fullData) { return null; }
return gd._fullData.reduce((n, t) => n + (t.x ? t.x.length : 0), 0);
"""


def table_conditions(br):
    cells = br.driver.find_elements(By.CSS_SELECTOR, "#st-table td[data-dash-column='condition']")
    return [c.text for c in cells]


def table_labels(br):
    return [
        c.text for c in br.driver.find_elements(By.CSS_SELECTOR, "#st-table td[data-dash-column='labels']")
    ]


def test_the_page_shows_the_shipped_census_counts_scatter_and_table(sbr):
    frame = read_census(default_census_dir() / "census.csv")
    open_page(sbr, "/strategies")
    bars = wait_for(lambda: sbr.driver.execute_script(BARS_JS), timeout=20, what="the label-count bars")
    # one bar trace per condition; each bar is the number of that condition's rows earning the label
    for trace in bars:
        condition = trace["name"].split(" (N = ")[0]
        part = frame[frame["condition"] == condition]
        assert trace["name"] == f"{condition} (N = {len(part)})"
        for label, count in zip(trace["x"], trace["y"], strict=True):
            assert count == sum(label in str(text).split(";") for text in part["labels"])
    wait_for(lambda: sbr.driver.execute_script(POINTS_JS) == len(frame), what="one point per run")
    wait_for(lambda: len(table_conditions(sbr)) == min(25, len(frame)), what="the table's first page")
    assert console_errors(sbr) == []


def test_a_label_filter_and_conditions_come_from_and_go_to_the_url(sbr):
    frame = read_census(default_census_dir() / "census.csv")
    label = next(
        lab
        for lab in ("needs-interference-left", "needs-interference-right", "two-orbit-types")
        if frame["labels"].str.contains(lab).any()
    )
    earning = frame[frame["labels"].map(lambda t: label in t.split(";"))]
    open_page(sbr, f"/strategies?label={label}")
    wait_for(lambda: len(table_labels(sbr)) == min(25, len(earning)), what="only the runs earning the label")
    assert all(label in text.split() for text in table_labels(sbr))
    condition = earning["condition"].iloc[0]
    # untick every other condition: the URL lists what is left
    for box in sbr.driver.find_elements(By.CSS_SELECTOR, "#st-conditions input"):
        if box.get_attribute("value") != condition and box.is_selected():
            sbr.driver.execute_script("arguments[0].click();", box)
    wait_for(lambda: query(sbr).get("conditions") == condition, what="conditions in the URL")
    wait_for(lambda: set(table_conditions(sbr)) == {condition}, what="only that condition in the table")
    assert query(sbr)["label"] == label


def test_a_bad_url_value_gets_a_message_and_the_default(sbr):
    open_page(sbr, "/strategies?side=sideways&label=nonsense")
    message = sbr.wait_for_element_by_css_selector("#st-url-message .message").text
    assert "side" in message
    assert "label" in message
    wait_for(lambda: sbr.driver.execute_script(BARS_JS), what="the page still drawn")


def test_a_click_on_a_table_row_opens_that_run_on_explore_in_its_own_condition(sbr):
    frame = read_census(default_census_dir() / "census.csv")
    open_page(sbr, "/strategies")
    wait_for(lambda: table_conditions(sbr), what="the table")
    cell = sbr.driver.find_elements(By.CSS_SELECTOR, "#st-table td[data-dash-column='seed']")[0]
    sbr.driver.execute_script("arguments[0].scrollIntoView({block: 'center'});", cell)
    cell.click()
    wait_for(lambda: "/explore" in sbr.driver.current_url, timeout=15, what="Explore")
    q = query(sbr)
    row = frame.iloc[int(q["solution"].rsplit(".", 1)[1])]
    assert q["solution"].startswith("census.shipped.")
    assert (q["interference"], float(q["lam"])) == (row["interference"], float(row["lam"]))
    shown = sbr.wait_for_element_by_css_selector("#ex-solution").text
    wait_for(
        lambda: row["run"] in sbr.driver.find_element(By.CSS_SELECTOR, "#ex-solution").text,
        what=f"the run's name in the solution picker (shown: {shown!r})",
    )
