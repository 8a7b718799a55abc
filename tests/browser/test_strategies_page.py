"""The Strategies page in headless Chromium, on the shipped census (``sbr``, see conftest): the paper's
claims against the main census, the study selector, filters of plain numbers that drive the charts,
the table and the URL, and a click through to Explore."""

from __future__ import annotations

import pytest
from selenium.webdriver.common.by import By
from selenium.webdriver.common.keys import Keys

from selfcause.census import LABELS, read_census
from selfcause.census.report import claim_verdicts, main_rows
from selfcause.core.paths import shipped_census_dir as default_census_dir

from .helpers import choose, console_errors, open_page, query, viewport, wait_for

pytestmark = pytest.mark.browser

GRID_JS = """
const gd = document.querySelector('#st-counts .js-plotly-plot');
if (!gd || !gd._fullData || !gd._fullData.length) { return null; }
const t = gd._fullData[0];
return {x: Array.from(t.x), y: Array.from(t.y), text: t.text.map(r => Array.from(r))};
"""
POINTS_JS = """
const gd = document.querySelector('#st-scatter .js-plotly-plot');
if (!gd || !gd._fullData) { return null; }
return gd._fullData.reduce((n, t) => n + (t.x ? t.x.length : 0), 0);
"""


def column(br, name):
    cells = br.driver.find_elements(By.CSS_SELECTOR, f"#st-table td[data-dash-column='{name}']")
    return [c.text for c in cells]


def counts_of(rows):
    return {(c, lab): f"{sum(lab in str(t).split(';') for t in part['labels'])}/{len(part)}"
            for c, part in rows.groupby("condition") for lab in LABELS}


def grid_counts(grid):
    return {(x.replace("<br>", ""), y): grid["text"][i][j] for i, y in enumerate(grid["y"])
            for j, x in enumerate(grid["x"])}


def test_the_page_starts_with_the_papers_claims_against_the_main_census(sbr):
    main = main_rows(read_census(default_census_dir() / "census.csv"))
    open_page(sbr, "/strategies")
    wait_for(lambda: sbr.driver.find_elements(By.CSS_SELECTOR, ".st-claims tbody tr"), what="the claims")
    rows = [[td.text for td in tr.find_elements(By.CSS_SELECTOR, "td")]
            for tr in sbr.driver.find_elements(By.CSS_SELECTOR, ".st-claims tbody tr")]
    expected = claim_verdicts(main)
    assert [r[0] for r in rows] == [c["words"] for c in expected]
    assert [r[1] for r in rows] == [f"{c['k']} of {c['n']}" for c in expected]
    assert [r[3] for r in rows] == ["reproduced" if c["k"] else "not reproduced" for c in expected]
    assert console_errors(sbr) == []


def test_the_census_view_counts_the_main_census_as_the_readme_does(sbr):
    main = main_rows(read_census(default_census_dir() / "census.csv"))
    open_page(sbr, "/strategies?view=census")
    grid = wait_for(lambda: sbr.driver.execute_script(GRID_JS), timeout=30, what="the label grid")
    assert grid_counts(grid) == counts_of(main)
    wait_for(lambda: sbr.driver.execute_script(POINTS_JS) == len(main), what="one point per run")
    wait_for(lambda: len(column(sbr, "condition")) == min(20, len(main)), what="the table's first page")
    assert console_errors(sbr) == []


def test_a_plain_number_filter_drives_the_charts_the_table_and_the_url(sbr):
    frame = read_census(default_census_dir() / "census.csv")
    main = main_rows(frame)
    open_page(sbr, "/strategies?view=census")
    wait_for(lambda: sbr.driver.execute_script(GRID_JS), timeout=30, what="the label grid")
    box = sbr.driver.find_element(By.CSS_SELECTOR, "#st-seed")
    box.send_keys("17", Keys.ENTER)
    wait_for(lambda: query(sbr).get("seed") == "17", what="seed=17 in the URL")
    seventeen = main[main["seed"] == 17]
    wait_for(lambda: set(column(sbr, "seed")) == {"17"}, what="only seed 17 in the table")
    assert len(column(sbr, "seed")) == len(seventeen)
    wait_for(lambda: sbr.driver.execute_script(POINTS_JS) == len(seventeen), what="the scatter filtered")
    assert grid_counts(sbr.driver.execute_script(GRID_JS)) == counts_of(seventeen)
    sbr.driver.get(sbr.driver.current_url)  # the URL reproduces the view
    wait_for(lambda: set(column(sbr, "seed")) == {"17"}, what="the same rows after a reload")


def test_the_study_selector_shows_the_mutation_study_by_mutation(sbr):
    frame = read_census(default_census_dir() / "census.csv")
    open_page(sbr, "/strategies?view=census&group=mutation")
    grid = wait_for(lambda: sbr.driver.execute_script(GRID_JS), timeout=30, what="the label grid")
    assert [x.replace("<br>", "") for x in grid["x"]] == ["mutation 0.01", "mutation 0.02", "mutation 0.04"]
    sigmoid = frame[(frame["condition"] == "sigmoid") & (frame["ancestor"] == "ancestor")]
    assert sum(int(t.split("/")[1]) for t in grid["text"][0]) == len(sigmoid)
    assert query(sbr)["group"] == "mutation"


def test_a_label_filter_and_conditions_come_from_and_go_to_the_url(sbr):
    main = main_rows(read_census(default_census_dir() / "census.csv"))
    label = "needs-interference-left"
    earning = main[main["labels"].map(lambda t: label in t.split(";"))]
    open_page(sbr, f"/strategies?view=census&label={label}")
    wait_for(lambda: len(column(sbr, "labels")) == min(20, len(earning)), what="only the runs earning it")
    assert all(label in text.split() for text in column(sbr, "labels"))
    condition = earning["condition"].iloc[0]
    for box in sbr.driver.find_elements(By.CSS_SELECTOR, "#st-conditions input"):
        if box.get_attribute("value") != condition and box.is_selected():
            sbr.driver.execute_script("arguments[0].click();", box)
    wait_for(lambda: query(sbr).get("conditions") == condition, what="conditions in the URL")
    wait_for(lambda: set(column(sbr, "condition")) == {condition}, what="only that condition in the table")
    assert query(sbr)["label"] == label


def test_a_bad_url_value_gets_a_message_and_the_default(sbr):
    open_page(sbr, "/strategies?view=census&side=sideways&seed=x")
    message = sbr.wait_for_element_by_css_selector("#st-url-message .message").text
    assert "side" in message
    assert "seed" in message
    wait_for(lambda: sbr.driver.execute_script(GRID_JS), what="the page still drawn")


def test_a_click_on_a_table_row_opens_that_run_on_explore_in_its_own_condition(sbr):
    frame = read_census(default_census_dir() / "census.csv")
    open_page(sbr, "/strategies?view=census")
    wait_for(lambda: column(sbr, "condition"), what="the table")
    cell = sbr.driver.find_elements(By.CSS_SELECTOR, "#st-table td[data-dash-column='seed']")[0]
    sbr.driver.execute_script("arguments[0].scrollIntoView({block: 'center'});", cell)
    cell.click()
    wait_for(lambda: "/explore" in sbr.driver.current_url, timeout=15, what="Explore")
    q = query(sbr)
    row = frame.iloc[int(q["solution"].rsplit(".", 1)[1])]
    assert q["solution"].startswith("census.shipped.")
    assert (q["interference"], float(q["lam"])) == (row["interference"], float(row["lam"]))
    wait_for(lambda: row["run"] in sbr.driver.find_element(By.CSS_SELECTOR, "#ex-solution").text,
             what="the run's name in the solution picker")


WHY_POINTS_JS = """
const gd = document.querySelector('#st-why .js-plotly-plot');
if (!gd || !gd._fullData || !gd._fullData.length) { return null; }
return gd._fullData.reduce((n, t) => n + (t.x ? t.x.length : 0), 0);
"""


def _study():
    from selfcause.core.paths import shipped_studies_dir
    from selfcause.study.design import load_design

    folder = shipped_studies_dir() / "why-not-avoid"
    frame = read_census(folder / "study.csv")
    return load_design(folder / "study.toml"), frame, read_census(default_census_dir() / "census.csv")


def test_the_why_view_states_each_hypothesis_verdict_and_lists_a_cells_runs(sbr):
    from selfcause.census.findings import verdicts

    design, frame, census = _study()
    expected = verdicts(design, frame, census)
    open_page(sbr, "/strategies?view=why")
    wait_for(lambda: sbr.driver.execute_script(WHY_POINTS_JS), timeout=60, what="the study's figure")
    items = wait_for(lambda: sbr.driver.find_elements(By.CSS_SELECTOR, ".st-verdicts li"),
                     what="the verdicts")
    assert [li.text.split(":")[0] for li in items] == [v["key"] for v in expected]
    for li, v in zip(items, expected, strict=True):
        assert v["verdict"] in li.text
    assert query(sbr)["view"] == "why"
    key, part = next(iter(frame.groupby("cell_key", sort=False)))
    assert len(part) <= 20, "the first cell's runs fit on the table's first page"
    choose(sbr, "st-why-cell", f"{part['cell'].iloc[0]} ({part['condition'].iloc[0]})")

    def seeds():
        cells = sbr.driver.find_elements(By.CSS_SELECTOR, "#st-why-table td[data-dash-column='seed']")
        return sorted(int(c.text) for c in cells)

    wait_for(lambda: seeds() == sorted(part["seed"].astype(int)), timeout=20, what=f"the runs of cell {key}")
    assert console_errors(sbr) == []


def test_the_claims_table_fits_a_tablet_without_scrolling_in_its_box(sbr):
    """Its headings wrap at 768 px, so the last column ("closest run") is not cut off behind a scroll."""
    with viewport(sbr, 768, 1024):
        open_page(sbr, "/strategies")
        wait_for(lambda: sbr.driver.find_elements("css selector", ".st-claims td"), what="the claims table")
        inside, shown = sbr.driver.execute_script(
            "const box = document.querySelector('.st-claims').parentElement;"
            "return [box.scrollWidth, box.clientWidth];")
        assert inside <= shown, f"the claims table is {inside} px wide in a {shown} px box"
