"""The lesson in headless Chromium: → steps through it at a projector's and a tablet's size, each step
its own URL with a drawn figure and no sideways scroll; presenter mode fits the screen; each step
opens its full page; and `selfcause lesson --out` draws its figures from file:// with no network."""

from __future__ import annotations

import subprocess
import time
from urllib.parse import urlparse

import pytest
from selenium.webdriver.common.keys import Keys

from selfcause.lesson.steps import build_step, step_count

from .helpers import console_errors, figures, open_page, viewport, wait_for, wait_for_figures

pytestmark = pytest.mark.browser

STEP_JS = """
const gd = document.querySelector('#ls-graph .js-plotly-plot');
return {path: location.pathname, title: (document.querySelector('.lesson-text h2') || {}).textContent,
        traces: gd && gd._fullData ? gd._fullData.length : 0,
        height: gd ? Math.round(gd.getBoundingClientRect().height) : 0,
        scrollWidth: document.documentElement.scrollWidth, innerWidth: window.innerWidth,
        scrollHeight: document.documentElement.scrollHeight, innerHeight: window.innerHeight};
"""


def state(br):
    return br.driver.execute_script(STEP_JS)


def press(br, key):
    br.driver.find_element("css selector", "body").send_keys(key)


@pytest.mark.parametrize("size", [(1280, 720), (768, 1024)], ids=["1280x720", "768x1024"])
def test_arrow_keys_step_through_the_lesson_each_step_its_url_and_figure(sbr, size):
    with viewport(sbr, *size):
        open_page(sbr, "/lesson")
        seen = []
        for number in range(1, step_count() + 1):
            wait_for(lambda n=number: state(sbr)["path"] in (f"/lesson/{n}", "/lesson" if n == 1 else "-")
                     and state(sbr)["title"] == build_step(n).title, timeout=60, what=f"step {number}")
            wait_for(lambda: state(sbr)["traces"] > 0, timeout=90, what=f"step {number}'s figure")
            now = state(sbr)
            assert now["scrollWidth"] <= now["innerWidth"], f"step {number} scrolls sideways at {size}"
            if build_step(number).height:  # the five-panel step: the room it asks for, at either size
                assert now["height"] == build_step(number).height, f"step {number} at {size}"
            seen.append(now["title"])
            press(sbr, Keys.ARROW_RIGHT)
        assert len(set(seen)) == step_count() >= 8
        press(sbr, Keys.ARROW_LEFT)
        wait_for(lambda: state(sbr)["path"] == f"/lesson/{step_count() - 1}", what="→ then ← one step back")
    assert console_errors(sbr) == []


@pytest.mark.parametrize("size", [(1280, 720), (1920, 1080)], ids=["1280x720", "1920x1080"])
def test_presenter_mode_shows_each_step_on_one_screen(sbr, size):
    with viewport(sbr, *size):
        for number in range(1, step_count() + 1):
            open_page(sbr, f"/lesson/{number}?present=1")
            wait_for(lambda: state(sbr)["traces"] > 0, timeout=90, what=f"step {number}'s figure")
            sbr.driver.execute_script("document.querySelector('.lesson-guess').open = true;")  # revealed
            time.sleep(0.3)
            now = state(sbr)
            assert now["scrollHeight"] <= now["innerHeight"] + 2, f"step {number} scrolls at {size}"
            assert now["scrollWidth"] <= now["innerWidth"]
            size_px = sbr.driver.execute_script(
                "return parseFloat(getComputedStyle(document.querySelector('.lesson-text p')).fontSize)")
            assert size_px >= 20  # large type
            found = figures(sbr)
            assert found["plots"][0]["height"] >= 300


def test_a_step_opens_its_full_page_in_the_same_state(sbr):
    for number in range(1, step_count() + 1):
        step = build_step(number)
        open_page(sbr, f"/lesson/{number}")
        link = wait_for(lambda: sbr.driver.find_element("css selector", "#ls-open"), what="the link")
        href = urlparse(link.get_attribute("href"))
        assert href.path + (f"?{href.query}" if href.query else "") == step.href
    open_page(sbr, build_step(7).href)  # Beyond's mean replay, as the replay step says
    wait_for_figures(sbr, at_least=2)
    assert "mode=mean" in sbr.driver.current_url


def test_a_bad_step_in_the_url_says_so_and_shows_the_first(sbr):
    open_page(sbr, "/lesson/99")
    wait_for(lambda: "step: expected 1.." in sbr.driver.find_element("css selector", "#ls-message").text,
             what="the message")
    assert state(sbr)["title"] == build_step(1).title


def test_the_lesson_file_draws_its_figures_offline_from_file(sbr, tmp_path):
    out = tmp_path / "lesson.html"
    done = subprocess.run(["selfcause", "lesson", "--out", str(out)], capture_output=True, text=True,
                          timeout=600)
    assert done.returncode == 0, done.stderr
    assert f"({step_count()} steps" in done.stderr
    text = out.read_text()
    assert "http://" not in text.split("<script>", 1)[0]  # nothing fetched before plotly.js, which is inside
    driver = sbr.driver
    driver.execute_cdp_cmd("Network.enable", {})
    offline = {"offline": True, "latency": 0, "downloadThroughput": -1, "uploadThroughput": -1}
    driver.execute_cdp_cmd("Network.emulateNetworkConditions", offline)
    try:
        driver.get(out.as_uri())
        drawn = 0
        for number in range(1, step_count() + 1):
            wait_for(lambda n=number: driver.execute_script(
                f"const d = document.getElementById('plot-{n}');"
                "return d && d._fullData ? d._fullData.length : 0;") > 0, timeout=30, what=f"figure {number}")
            drawn += 1
            driver.find_element("css selector", "body").send_keys(Keys.ARROW_RIGHT)
        assert drawn >= 6
        guesses = driver.execute_script("return document.querySelectorAll('section details').length")
        assert guesses == step_count()
    finally:
        driver.execute_cdp_cmd("Network.emulateNetworkConditions", {**offline, "offline": False})
