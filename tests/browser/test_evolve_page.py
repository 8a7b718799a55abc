"""The Evolve page in headless Chromium, with the app's own background worker running the job."""

from __future__ import annotations

import time

import pytest

from .helpers import click, console_errors, open_page, plot, set_number, text, trajectories, wait_for

pytestmark = pytest.mark.browser


def curve_length(br):
    data = plot(br, "evo-curve")
    if not data:
        return 0
    best = next((t for t in data["traces"] if t["name"] == "best"), None)
    return best["n"] if best else 0


def best_lines(br):
    """The 12 clock-light trajectories of the job's best genome, as drawn beside its curve."""
    data = plot(br, "evo-best")
    if not data:
        return []
    return [t for t in data["traces"] if t["mode"] == "lines" and (t["name"] or "").startswith("light ")]


def test_a_run_submitted_on_the_page_grows_its_curve_and_lands_in_the_library(br):
    open_page(br, "/evolve")
    set_number(br, "#evo-duration", 5)
    set_number(br, "#evo-generations", 1000)
    br.find_element("#evo-submit").click()
    wait_for(lambda: "Queued job-" in br.find_element("#evo-submit-message").text, what="the job id")
    job_id = br.find_element("#evo-submit-message").text.split()[1].rstrip(".")
    wait_for(lambda: 0 < curve_length(br) < 1000, timeout=60, what="a part-grown curve")
    wait_for(lambda: len(best_lines(br)) == 12 and "current best genome" in text(br, "#evo-best-caption"),
             timeout=30, what="the running best genome's 12 trajectories")
    before = curve_length(br)
    br.driver.get("about:blank")  # the tab is closed; the worker goes on
    time.sleep(1.0)
    open_page(br, "/evolve?job=" + job_id)
    wait_for(lambda: curve_length(br) >= before, what="the curve again after reopening the page")
    seen = [before]
    deadline = time.monotonic() + 120
    while "done" not in br.find_element("#evo-job-details").text:
        n = curve_length(br)
        if n and (not seen or n != seen[-1]):
            seen.append(n)
        assert time.monotonic() < deadline, f"the job did not finish; curve lengths seen {seen}"
        time.sleep(0.2)
    assert any(0 < n < 1000 for n in seen), seen  # we watched it part-way
    assert seen == sorted(seen)  # it only grew
    wait_for(lambda: curve_length(br) == 1000, what="the whole curve")
    explore = br.find_element("#evo-explore")
    wait_for(lambda: explore.is_displayed(), what="the Explore link")
    assert console_errors(br) == []

    open_page(br, "/library")
    wait_for(lambda: job_id in br.find_element("#lib-table").text, what="the evolved solution in the library")

    open_page(br, "/evolve?job=" + job_id)
    link = wait_for(lambda: br.find_element("#evo-explore") if br.find_element("#evo-explore").is_displayed()
                    else None, what="the Explore link")
    link.click()
    wait_for(lambda: len(trajectories(br)) == 12, what="the evolved solution's 12 trajectories")
    assert "solution=evolved-" in br.driver.current_url
    assert "interference=sigmoid" in br.driver.current_url
    assert console_errors(br) == []


def test_bad_values_are_refused_on_the_page(br):
    open_page(br, "/evolve")
    set_number(br, "#evo-lam", 1.5)
    br.find_element("#evo-submit").click()
    wait_for(lambda: "Not queued" in br.find_element("#evo-submit-message").text, what="the refusal")
    assert "lam" in br.find_element("#evo-submit-message").text
    assert console_errors(br) == []


def test_each_bad_number_typed_is_named_with_its_range(br):
    """What the browser hands the page is what was typed (no min or max on the boxes), so each bad
    field gets its own line: generations 0 is not 'give a whole number', T -3 not 'give a number'."""
    open_page(br, "/evolve")
    set_number(br, "#evo-generations", 0)
    set_number(br, "#evo-duration", -3)
    set_number(br, "#evo-seed", 2.5)
    br.find_element("#evo-submit").click()
    wait_for(lambda: "Not queued" in text(br, "#evo-submit-message"), what="the refusal")
    lines = text(br, "#evo-submit-message").splitlines()
    assert lines == ["Not queued: duration: must be > 0 and <= 10000, got -3",
                     "Not queued: generations: must be a whole number from 1 to 1,000,000, got 0",
                     "Not queued: seed: must be a whole number >= 0, got 2.5"]
    assert console_errors(br) == []


def test_an_empty_chart_says_what_will_appear_and_a_finished_run_can_be_continued(br):
    open_page(br, "/evolve?job=job-9999")
    wait_for(lambda: "appear here when a run starts" in text(br, "#evo-curve"), what="the empty chart's note")
    open_page(br, "/evolve")
    set_number(br, "#evo-duration", 2)
    set_number(br, "#evo-generations", 30)
    set_number(br, "#evo-size", 10)
    br.find_element("#evo-submit").click()
    wait_for(lambda: "Queued job-" in text(br, "#evo-submit-message"), what="the job id")
    job_id = text(br, "#evo-submit-message").split()[1].rstrip(".")
    wait_for(lambda: "done: generation 30 of 30" in text(br, "#evo-job-details"), timeout=120,
             what="the run done")
    box = br.find_element("#evo-continue-box")
    wait_for(box.is_displayed, what="the continue controls")
    assert not br.find_element("#evo-cancel").is_displayed()  # a finished job offers no Cancel
    wait_for(lambda: len(best_lines(br)) == 12 and "final best genome" in text(br, "#evo-best-caption"),
             what="the final best genome's runs")
    set_number(br, "#evo-more", 20)
    click(br, "#evo-extend")
    wait_for(lambda: f"{job_id} continues to 50 generations" in text(br, "#evo-job-message"),
             what="the continue message")
    wait_for(lambda: "done: generation 50 of 50" in text(br, "#evo-job-details"), timeout=120,
             what="the continued run done")
    assert "continued 1×" in text(br, "#evo-job-details")
    wait_for(lambda: curve_length(br) == 50, what="the whole curve of 50 generations")
    open_page(br, "/evolve")
    br.find_element("#evo-start").click()
    wait_for(lambda: any(f"{job_id} sigmoid λ=0.5 (50 generations) (evolved, 10 genomes)" in o.text
                         for o in br.driver.find_elements("css selector", "[role=option]")),
             what="the continued run's population in the start picker")
    assert console_errors(br) == []
