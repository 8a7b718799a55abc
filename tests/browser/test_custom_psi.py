"""A user's ψ(m) in the browser: Model, Explore, Lesions and Evolve take it, and the URL keeps it."""

from __future__ import annotations

import pytest
from selenium.webdriver.common.keys import Keys

from .helpers import choose, console_errors, open_page, plot, query, text, traces, trajectories, wait_for

pytestmark = pytest.mark.browser

PSI = "0.5*(1 + tanh(20*(abs(m) - 0.3)))"


def type_text(br, selector, value):
    box = br.wait_for_element_by_css_selector(selector)
    box.send_keys(Keys.CONTROL, "a")
    box.send_keys(Keys.DELETE)
    box.send_keys(value, Keys.ENTER)


def test_the_model_page_plots_a_typed_psi_and_refuses_a_bad_one(br):
    open_page(br, "/")
    wait_for(lambda: plot(br, "mo-psi"), what="the interference plot")
    type_text(br, "#mo-custom", PSI)
    wait_for(lambda: query(br).get("psi") == PSI, what="psi in the URL")
    wait_for(lambda: any(t["name"] == "yours" for t in plot(br, "mo-psi")["traces"]), what="the green curve")
    type_text(br, "#mo-custom", "__import__('os')")
    wait_for(lambda: "__import__" in text(br, "#mo-message"), what="the refusal")
    assert "psi:" in text(br, "#mo-message")
    assert console_errors(br) == []


def test_explore_runs_a_custom_psi_from_the_url(br):
    from urllib.parse import quote

    open_page(br, f"/explore?solution=squared&interference=custom&psi={quote(PSI)}&lam=0.5&duration=20")
    wait_for(lambda: len(trajectories(br)) == 12, timeout=20, what="12 trajectories")
    first = trajectories(br)
    assert query(br)["interference"] == "custom"
    assert query(br)["psi"] == PSI
    type_text(br, "#ex-psi", "abs(m)**2")
    wait_for(lambda: query(br).get("psi") == "abs(m)**2", timeout=20, what="the new psi in the URL")
    wait_for(lambda: trajectories(br) != first, timeout=20, what="other trajectories")
    type_text(br, "#ex-psi", "m.real")
    wait_for(lambda: "attribute" in text(br, "#ex-message"), timeout=20, what="the refusal")
    assert console_errors(br) == []


def test_lesions_runs_in_a_custom_psi(br):
    from urllib.parse import quote

    open_page(br, f"/lesions?solution=squared&interference=custom&psi={quote(PSI)}&lam=0.5&duration=20")
    wait_for(lambda: traces(br, "le-intact") and "custom" in text(br, "#le-condition"), timeout=20,
             what="the runs in the custom condition")
    assert query(br)["psi"] == PSI


def test_evolve_queues_a_custom_psi_and_refuses_a_bad_one(br):
    open_page(br, "/evolve")
    choose(br, "evo-interference", "custom")
    type_text(br, "#evo-psi", "lambda: 1")
    br.find_element("#evo-submit").click()
    wait_for(lambda: "lambda" in br.find_element("#evo-submit-message").text, what="the refusal")
    assert "Not queued" in br.find_element("#evo-submit-message").text
    type_text(br, "#evo-psi", PSI)
    br.find_element("#evo-submit").click()
    wait_for(lambda: "Queued job-" in br.find_element("#evo-submit-message").text, what="the job id")
    wait_for(lambda: "custom" in br.find_element("#evo-table").text, what="the job in the queue")
    assert console_errors(br) == []
