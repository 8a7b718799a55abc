"""The running app in headless Chromium: pages load cleanly, Explore reacts, URLs and uploads work."""

from __future__ import annotations

import json

import pytest
from selenium.webdriver.common.action_chains import ActionChains
from selenium.webdriver.common.by import By

from .helpers import (
    choose,
    console_errors,
    open_explore,
    open_page,
    plot,
    query,
    set_number,
    trace,
    trajectories,
    wait_for,
)

pytestmark = pytest.mark.browser

ROBOT_JS = """
const gd = document.querySelector('#ex-arena .js-plotly-plot');
return gd && gd.layout ? (gd.layout.shapes || []).map(s => s.path) : [];
"""


FACING_JS = """
const gd = document.querySelector('#ex-arena .js-plotly-plot');
const image = gd && gd.querySelector('.layer-subplot .imagelayer image');
const plot = gd && gd.querySelector('.nsewdrag');
if (!image || !plot) { return null; }
const box = (e) => { const r = e.getBoundingClientRect(); return [r.left, r.top, r.width, r.height]; };
return {source: gd.layout.images[0].source, href: image.getAttribute('href'), image: box(image),
        plot: box(plot)};
"""


def robot_paths(br):
    """The robot's triangles on Explore's arena (layout shapes the time slider moves in the page)."""
    return br.driver.execute_script(ROBOT_JS)


DRAWN_JS = """
const drawn = (id) => {
    const gd = document.querySelector('#' + id + ' .js-plotly-plot');
    const path = gd && gd.querySelector('.shapelayer path[data-index="0"]');
    return path ? {d: path.getAttribute('d'), gd: gd} : null;
};
const robot = drawn('ex-arena'), cursor = drawn('ex-timeseries');
if (!robot || !cursor) { return null; }
const xa = cursor.gd._fullLayout.xaxis, ra = robot.gd._fullLayout.xaxis, rya = robot.gd._fullLayout.yaxis;
const first = robot.d.match(/M([-0-9.]+),([-0-9.]+)/);
const cursorX = Number(cursor.d.match(/M([-0-9.]+)/)[1]);
return {robot: robot.d, cursor: cursor.d, cursorAt: xa.p2d(cursorX - xa._offset),
        robotAt: [ra.p2d(Number(first[1]) - ra._offset), rya.p2d(Number(first[2]) - rya._offset)]};
"""


def drawn_shapes(br):
    """What the page shows of the robot on light 1 and the time cursor: the SVG paths plotly drew
    (or the time slider moved), the cursor's time and the robot triangle's first corner, read
    back through the drawn axes."""
    return br.driver.execute_script(DRAWN_JS)

def test_every_page_loads_without_console_errors(br):
    open_page(br, "/")
    br.wait_for_element_by_css_selector("math", timeout=15)
    # the formulas are drawn as MathML: a fraction stands taller than a line of text
    assert br.driver.execute_script(
        "const m = document.querySelector('math'), f = document.querySelector('mfrac');"
        "return m.namespaceURI === 'http://www.w3.org/1998/Math/MathML' && f.getBoundingClientRect().height"
        " > 1.4 * parseFloat(getComputedStyle(f).fontSize);")
    wait_for(lambda: plot(br, "mo-psi") and plot(br, "mo-robot"), what="the Model page's plots")
    open_page(br, "/explore")
    wait_for(lambda: len(trajectories(br)) == 12, what="12 trajectories")
    wait_for(lambda: plot(br, "ex-timeseries") and len(plot(br, "ex-timeseries")["traces"]) > 5,
             what="the time series")
    open_page(br, "/library")
    wait_for(lambda: plot(br, "lib-genome") and plot(br, "lib-genome")["traces"], what="the genome heatmap")
    assert "ancestor" in br.find_element("#lib-table").text
    assert console_errors(br) == []


def test_explore_opens_on_the_ancestors_12_clock_trajectories(br):
    open_page(br, "/explore")
    lines = wait_for(lambda: len(trajectories(br)) == 12 and trajectories(br), timeout=5,
                     what="12 trajectories within 5 s")
    assert [t["name"] for t in lines] == [f"light {h}" for h in range(1, 13)]
    lights = trace(br, "ex-arena", "light")
    assert lights["n"] == 12
    assert lights["y"][11] == pytest.approx(3.0)
    wait_for(lambda: query(br).get("solution") == "ancestor", what="the state in the URL")
    assert query(br)["lights"] == "clock"
    assert query(br)["lam"] == "0"
    assert console_errors(br) == []


def test_changing_lambda_or_interference_changes_the_trajectories(br):
    open_explore(br, "/explore?interference=squared&lam=0&duration=20")
    before = trace(br, "ex-arena", "light 12")["x"]
    set_number(br, "#ex-lam", 0.5)
    wait_for(lambda: trace(br, "ex-arena", "light 12")["x"] != before, what="new trajectories after λ")
    assert query(br)["lam"] == "0.5"
    after_lam = trace(br, "ex-arena", "light 12")["x"]
    choose(br, "ex-interference", "sinusoidal")
    wait_for(lambda: trace(br, "ex-arena", "light 12")["x"] != after_lam,
             what="new trajectories after the interference function")
    assert query(br)["interference"] == "sinusoidal"
    assert console_errors(br) == []


def test_clicking_the_arena_moves_the_light(br):
    open_explore(br, "/explore?duration=10")
    x0, x1 = br.driver.execute_script(
        "return document.querySelector('#ex-arena .js-plotly-plot')._fullLayout.xaxis.range")
    drag = br.wait_for_element_by_css_selector("#ex-arena .nsewdrag")  # the plot area
    ActionChains(br.driver).move_to_element_with_offset(drag, drag.size["width"] // 4, 0).click().perform()
    wait_for(lambda: len(trajectories(br)) == 1, what="one trajectory after the click")
    light = trace(br, "ex-arena", "light")
    assert light["n"] == 1
    assert light["x"][0] == pytest.approx(x0 + 0.75 * (x1 - x0), abs=0.03 * (x1 - x0))  # where it was clicked
    assert float(br.find_element("#ex-light-x").get_attribute("value")) == pytest.approx(light["x"][0])
    assert br.find_element("#ex-lights input[value=one]").is_selected()
    assert "light" in query(br)
    assert "lights" not in query(br)
    assert console_errors(br) == []


def test_a_url_with_parameters_opens_that_exact_view(br):
    open_page(br, "/explore?solution=squared&interference=sigmoid&lam=0.3&duration=20&light=1,-2&focus=1&t=5")
    wait_for(lambda: len(trajectories(br)) == 1, what="one trajectory")
    light = trace(br, "ex-arena", "light")
    assert (light["x"][0], light["y"][0]) == (1.0, -2.0)
    assert "squared" in br.find_element("#ex-solution").text
    assert "sigmoid" in br.find_element("#ex-interference").text
    assert br.find_element("#ex-lam").get_attribute("value") == "0.3"
    assert br.find_element("#ex-duration").get_attribute("value") == "20"
    assert br.find_element("#ex-time").get_attribute("value") == "5"
    wait_for(lambda: plot(br, "ex-timeseries") and plot(br, "ex-timeseries")["shapes"][0]["x0"] == 5,
             what="the time cursor at t = 5")
    assert query(br) == {"solution": "squared", "interference": "sigmoid", "lam": "0.3", "duration": "20",
                         "light": "1,-2", "focus": "1", "t": "5"}
    assert console_errors(br) == []


def test_bad_values_show_messages_and_never_break_the_page(br):
    open_page(br, "/explore?lam=1.5&duration=0")
    warning = br.wait_for_element_by_css_selector("#ex-url-message .message-warning")
    assert "lam: must be between 0 and 1" in warning.text
    assert "duration: must be > 0" in warning.text
    wait_for(lambda: len(trajectories(br)) == 12, what="the default view")
    set_number(br, "#ex-duration", 500)
    error = br.wait_for_element_by_css_selector("#ex-message .message-error")
    assert "duration: must be > 0 and <= 200, got 500" in error.text
    set_number(br, "#ex-duration", 20)
    wait_for(lambda: not br.driver.find_elements(By.CSS_SELECTOR, "#ex-message .message-error"),
             what="the message to clear")
    assert console_errors(br) == []


def test_the_time_slider_moves_the_robot_and_the_cursor(br):
    open_explore(br, "/explore?duration=20&t=0")
    start = robot_paths(br)
    assert len(start) == 12  # 12 robots (the facing triangles are an image)
    facing = wait_for(lambda: br.driver.execute_script(FACING_JS), what="the facing triangles' image")
    assert facing["href"] == facing["source"]  # drawn under the lines, over the whole plot area
    assert facing["image"] == pytest.approx(facing["plot"], abs=1.5)
    drawn = wait_for(lambda: drawn_shapes(br), what="the drawn robot and cursor")
    assert drawn["cursorAt"] == pytest.approx(0, abs=0.1)
    set_number(br, "#ex-time", 15)
    wait_for(lambda: plot(br, "ex-timeseries")["shapes"][0]["x0"] == 15, what="the cursor at t = 15")
    wait_for(lambda: robot_paths(br) != start, what="the robot to move")
    assert br.driver.execute_script(FACING_JS)["source"] == facing["source"]  # the facing triangles stay
    wait_for(lambda: query(br)["t"] == "15", what="the URL's t")
    moved = drawn_shapes(br)  # what is on screen moved too, to where the figure says
    assert moved["cursorAt"] == pytest.approx(15, abs=0.1)
    corner = [float(v) for v in robot_paths(br)[0][1:].split("L")[0].split(",")]
    assert moved["robotAt"] == pytest.approx(corner, abs=0.05)
    assert moved["robot"] != drawn["robot"]
    choose(br, "ex-focus", "light 3")  # a redraw from the server keeps the robot at the slider's time
    wait_for(lambda: "Light 3" in br.find_element("#ex-series-title").text, what="light 3's time series")
    wait_for(lambda: drawn_shapes(br)["cursorAt"] == pytest.approx(15, abs=0.1), what="the cursor kept")
    assert drawn_shapes(br)["robotAt"] == pytest.approx(corner, abs=0.05)
    br.find_element("#ex-play").click()
    wait_for(lambda: plot(br, "ex-timeseries")["shapes"][0]["x0"] != 15, what="play to advance time")
    br.find_element("#ex-play").click()
    assert query(br)["t"] != "0"
    assert console_errors(br) == []


def test_a_bad_upload_shows_its_message_and_stores_nothing(br, tmp_path, app_dirs):
    bad = tmp_path / "broken.json"
    bad.write_text(json.dumps({"format": "selfcause.genome/1", "tau": [1.0] * 10, "bias": [0.0] * 10}))
    open_page(br, "/library")
    rows = len(br.wait_for_element_by_css_selector("#lib-table").find_elements(By.CSS_SELECTOR, "tbody tr"))
    br.driver.find_element(By.CSS_SELECTOR, "#lib-upload input[type=file]").send_keys(str(bad))
    message = br.wait_for_element_by_css_selector("#lib-upload-message .message-error")
    assert "Not stored: broken.json: missing field 'weights'" in message.text
    assert len(br.find_element("#lib-table").find_elements(By.CSS_SELECTOR, "tbody tr")) == rows
    store = app_dirs["home"] / "library"
    assert not store.exists() or not list(store.glob("uploaded-*.json"))
    assert console_errors(br) == []


def test_a_good_upload_is_listed_and_can_be_explored(br, app_dirs, upload_genome_file):
    open_page(br, "/library")
    br.wait_for_element_by_css_selector("#lib-table")
    br.driver.find_element(By.CSS_SELECTOR, "#lib-upload input[type=file]").send_keys(str(upload_genome_file))
    message = br.wait_for_element_by_css_selector("#lib-upload-message .message-info")
    new_id = message.text.split(" as ")[-1].rstrip(".")
    assert new_id.startswith("uploaded-")
    assert (app_dirs["home"] / "library" / f"{new_id}.json").is_file()
    wait_for(lambda: new_id in br.find_element("#lib-table").text, what="the new row")
    row = next(r for r in br.find_element("#lib-table").find_elements(By.CSS_SELECTOR, "tbody tr")
               if new_id in r.text)
    row.find_element(By.CSS_SELECTOR, ".explore-link").click()
    wait_for(lambda: query(br).get("solution") == new_id, what="Explore with the upload")
    wait_for(lambda: len(trajectories(br)) == 12, what="its 12 trajectories")
    assert console_errors(br) == []


@pytest.mark.parametrize(("name", "size", "words"), [
    ("genome.txt", 200, "genome.txt is not a .json file"),  # the browser used to drop it silently
    ("huge.json", 6_000_000, "file too large"),  # over the 5 MB limit, under the request cap
    ("enormous.json", 30_000_000, "file too large"),  # over the request cap: refused unread
])
def test_an_upload_refused_for_its_name_or_size_says_so(br, tmp_path, app_dirs, name, size, words):
    path = tmp_path / name
    path.write_bytes(b" " * size)
    store = app_dirs["home"] / "library"
    before = sorted(store.glob("uploaded-*.json"))
    open_page(br, "/library")
    br.wait_for_element_by_css_selector("#lib-table")
    br.driver.find_element(By.CSS_SELECTOR, "#lib-upload input[type=file]").send_keys(str(path))
    message = br.wait_for_element_by_css_selector("#lib-upload-message .message-error", timeout=60)
    assert "Not stored" in message.text
    assert words in message.text
    assert sorted(store.glob("uploaded-*.json")) == before  # nothing stored
