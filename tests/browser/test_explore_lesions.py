"""Explore in headless Chromium: lesions and probes change the run and live in the URL; the arena
keeps its axes when the lights change and its hover gives the robot's position; F is labelled."""

from __future__ import annotations

import numpy as np
import pytest
from selenium.webdriver.common.action_chains import ActionChains
from selenium.webdriver.common.by import By

from .helpers import (
    choose,
    click,
    console_errors,
    open_explore,
    open_page,
    query,
    text,
    trajectories,
    wait_for,
)

pytestmark = pytest.mark.browser

LEFT_JS = """
const gd = document.querySelector('#ex-timeseries .js-plotly-plot');
if (!gd || !gd._fullData) { return null; }
const t = gd._fullData.find(t => t.name === arguments[0] && t.yaxis === 'y');
return t ? [Array.from(t.x).map(Number), Array.from(t.y).map(Number)] : null;
"""

RANGES_JS = """
const gd = document.querySelector('#ex-arena .js-plotly-plot');
return gd && gd._fullLayout ? [gd._fullLayout.xaxis.range, gd._fullLayout.yaxis.range] : null;
"""


def left_environment(br, name="s (environment)"):
    """The left sensor's trace of this name in the time series (its values), or None."""
    found = br.driver.execute_script(LEFT_JS, name)
    return found[1] if found else None


def left_trace(br, name):
    return br.driver.execute_script(LEFT_JS, name)


def line_12(br):
    return next(t for t in trajectories(br) if t["name"] == "light 12")


def test_a_mean_replay_holds_the_left_psi_constant_and_lives_in_the_url(br):
    open_explore(br, "/explore?solution=squared&interference=squared&lam=0.5&duration=20")
    wait_for(lambda: left_trace(br, "ψ (interference)"), what="the left ψ")
    assert np.ptp(left_trace(br, "ψ (interference)")[1]) > 0.01
    before = line_12(br)["x"]
    click(br, "#ex-extras summary")
    choose(br, "ex-replay-mode", "its mean over the trial")
    wait_for(lambda: query(br).get("replay") == "mean", timeout=20, what="the replay in the URL")
    wait_for(lambda: np.ptp(left_trace(br, "ψ (interference)")[1]) == 0, timeout=20,
             what="the left ψ to be one constant")
    assert line_12(br)["x"] != before
    assert "ψ replaced by its mean (both sides)" in text(br, "#ex-summary")
    br.driver.get(br.driver.current_url)  # the URL reproduces the view
    wait_for(lambda: (left_trace(br, "ψ (interference)")
                      and np.ptp(left_trace(br, "ψ (interference)")[1]) == 0),
             timeout=20, what="the same view after a reload")
    assert console_errors(br) == []


def test_a_lesion_blinds_the_left_sensor_changes_the_paths_and_survives_a_reload(br):
    open_explore(br, "/explore?duration=20")
    wait_for(lambda: left_environment(br) and max(left_environment(br)) > 0, what="the left sensor's light")
    before = line_12(br)["x"]
    click(br, "#ex-extras summary")
    click(br, "#ex-lesions input[value='environment-left']")
    wait_for(lambda: left_environment(br) and max(map(abs, left_environment(br))) == 0, timeout=20,
             what="the left sensor's environmental stimulation to go to zero")
    wait_for(lambda: line_12(br)["x"] != before, what="the trajectories to change")
    wait_for(lambda: query(br).get("lesions") == "environment-left", what="the lesion in the URL")
    assert "left sensor blind to the light" in text(br, "#ex-summary")
    br.driver.refresh()
    wait_for(lambda: len(trajectories(br)) == 12, timeout=20, what="the reloaded view")
    wait_for(lambda: left_environment(br) and max(map(abs, left_environment(br))) == 0, timeout=20,
             what="the reloaded run, still lesioned")
    box = br.driver.find_element(By.CSS_SELECTOR, "#ex-lesions input[value='environment-left']")
    assert box.is_selected()
    assert console_errors(br) == []


def test_a_probe_from_the_url_shows_in_the_left_sensor_from_its_onset(br):
    open_page(br, "/explore?duration=20")
    wait_for(lambda: left_trace(br, "s′ (mixed input)"), timeout=20, what="the time series")
    plain_times, plain = left_trace(br, "s′ (mixed input)")
    open_page(br, "/explore?duration=20&probe=left,square,5,2,1")
    wait_for(lambda: "square probe on the left sensor at t = 5" in text(br, "#ex-summary"), timeout=20,
             what="the probe in the summary")
    wait_for(lambda: left_trace(br, "s′ (mixed input)") and left_trace(br, "s′ (mixed input)")[1] != plain,
             what="the probed trace")
    times, probed = left_trace(br, "s′ (mixed input)")
    # each line is thinned for drawing (its own points, within a fraction of a pixel of every
    # sample): the plain run is read at the probed line's points along its own polyline
    plain_at = np.interp(times, plain_times, plain)
    during = [(a, b) for t, a, b in zip(times, plain_at, probed, strict=True) if 5.1 < t < 6.9]
    before = [(a, b) for t, a, b in zip(times, plain_at, probed, strict=True) if t < 5 - 0.05]
    assert during
    assert before
    assert all(abs(a - b) < 0.01 for a, b in before)  # nothing before the onset
    assert all(b > a + 0.5 for a, b in during)  # the square probe, A = 1, while it lasts
    assert query(br)["probe"] == "left,square,5,2,1"
    assert br.driver.find_element(By.CSS_SELECTOR, "#ex-extras").get_attribute("open") is not None


def test_the_arena_keeps_its_axes_and_hovers_the_robot_position(br):
    open_explore(br, "/explore?duration=0.5")
    clock = br.driver.execute_script(RANGES_JS)
    click(br, "#ex-lights input[value='one']")
    wait_for(lambda: len(trajectories(br)) == 1, what="one light")
    assert br.driver.execute_script(RANGES_JS)[0] == clock[0]  # the x axis stays put
    area = br.driver.find_element(By.CSS_SELECTOR, "#ex-arena .nsewdrag")
    ActionChains(br.driver).move_to_element(area).move_by_offset(0, 0).perform()  # the start, (0, 0)
    label = wait_for(lambda: [e.text for e in br.driver.find_elements(By.CSS_SELECTOR,
                                                                       "#ex-arena .hovertext")],
                     what="a hover label")
    assert any("robot at (" in t and "t = 0." in t for t in label), label


MARK_JS = """
const gd = document.querySelector('#ex-arena .js-plotly-plot');
window.__arenaCalc = gd.calcdata;
return gd._fullData.filter(t => t.mode === 'lines').map(t => t.line.width);
"""

RESTYLED_JS = """
const gd = document.querySelector('#ex-arena .js-plotly-plot');
return {same: gd.calcdata === window.__arenaCalc,
        widths: gd._fullData.filter(t => t.mode === 'lines').map(t => t.line.width)};
"""


def test_a_new_focus_restyles_the_arena_without_redrawing_its_lines(br):
    """Picking another light only thickens its line: the arena's data is kept (plotly computes
    nothing again: its calcdata is the same object), so the change costs a restyle, not a redraw."""
    open_explore(br, "/explore?duration=20&focus=12")
    widths = br.driver.execute_script(MARK_JS)
    assert widths.index(max(widths)) == 11
    choose(br, "ex-focus", "light 3")
    wait_for(lambda: "Light 3" in text(br, "#ex-series-title"), what="light 3's time series")
    after = wait_for(lambda: (lambda r: r if r["widths"].index(max(r["widths"])) == 2 else None)(
        br.driver.execute_script(RESTYLED_JS)), what="light 3's line thick")
    assert after["same"]
    assert sorted(after["widths"]) == sorted(widths)
    choose(br, "ex-interference", "sinusoidal")  # a new run is a new drawing
    wait_for(lambda: not br.driver.execute_script(RESTYLED_JS)["same"], what="the arena redrawn")
    assert console_errors(br) == []


def test_every_f_says_its_lights_and_t(br):
    open_explore(br, "/explore?duration=20")
    wait_for(lambda: "evolved: F =" in text(br, "#ex-solution-info"), what="the evolved F")
    assert "(12 clock lights, T = 10)" in text(br, "#ex-solution-info")
    assert "This run: mean F =" in text(br, "#ex-summary")
    assert "over 12 clock lights, T = 20" in text(
        br, "#ex-summary")
