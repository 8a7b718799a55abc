"""What the browser tests do to a page and read from it: open, type, choose, click, wait, read the plots.

``br`` is the session's dash.testing Browser with ``br.base`` the app's URL (the ``br`` and ``sbr``
fixtures in conftest.py).
"""

from __future__ import annotations

import time
from urllib.parse import parse_qs, urlparse

from dash.testing.wait import until
from selenium.webdriver.common.by import By
from selenium.webdriver.common.keys import Keys

PLOT_JS = """
const gd = document.querySelector(arguments[0] + ' .js-plotly-plot');
if (!gd || !gd._fullData) { return null; }
const list = (v) => (v && v.length !== undefined) ? Array.from(v).slice(0, 400).map(Number) : [];
return {
    traces: gd._fullData.map(t => ({name: t.name, type: t.type, mode: t.mode || null,
                                     n: (t.x && t.x.length) || 0, x: list(t.x), y: list(t.y)})),
    shapes: (gd.layout.shapes || []).map(s => ({x0: s.x0})),
};
"""

TRACES_JS = """
const gd = document.querySelector(arguments[0] + ' .js-plotly-plot');
if (!gd || !gd._fullData || !gd._fullData.length) { return null; }
const list = (v) => (v && v.length !== undefined) ? Array.from(v).slice(0, 3000).map(Number) : [];
return {
    traces: gd._fullData.map(t => ({name: t.name, type: t.type, x: list(t.x), y: list(t.y),
                                     median: list(t.median)})),
    ytitle: gd._fullLayout.yaxis && gd._fullLayout.yaxis.title ? gd._fullLayout.yaxis.title.text : null,
};
"""


def plot(br, graph_id):
    """The graph's traces (their first 400 points) and shapes, or None before it is drawn."""
    return br.driver.execute_script(PLOT_JS, f"#{graph_id}")


def trace(br, graph_id, name):
    data = plot(br, graph_id)
    if not data:
        return None
    return next((t for t in data["traces"] if t["name"] == name), None)


def trajectories(br):
    """The Explore arena's trajectory lines ('light 1', 'light 2', ...)."""
    data = plot(br, "ex-arena")
    if not data:
        return []
    return [t for t in data["traces"] if t["mode"] == "lines" and t["name"].startswith("light ")]


def traces(br, graph_id):
    """The graph's traces by name, their first 3000 points (None until it has data)."""
    data = br.driver.execute_script(TRACES_JS, f"#{graph_id}")
    return None if not data else {t["name"]: t for t in data["traces"]}


def console_errors(br):
    return [e for e in br.get_logs() if e.get("level") == "SEVERE"]


def wait_for(condition, timeout=10, what="condition"):
    return until(condition, timeout=timeout, msg=f"timed out waiting for {what}")


def open_page(br, path):
    br.driver.get(br.base + path)
    br.wait_for_element_by_css_selector("#_pages_content", timeout=15)


def open_explore(br, path):
    """Open Explore at this URL (path and query) and wait for its 12 trajectories."""
    open_page(br, path)
    wait_for(lambda: len(trajectories(br)) == 12, what="12 trajectories")


def set_number(br, selector, value):
    box = br.wait_for_element_by_css_selector(selector)
    box.send_keys(Keys.CONTROL, "a")
    box.send_keys(Keys.DELETE)
    box.send_keys(str(value), Keys.ENTER, Keys.TAB)  # Dash 4 sliders commit a typed value on blur


def choose(br, dropdown_id, label, exact=False):
    """Pick the dropdown's first option whose text holds ``label`` (is ``label``, with exact)."""
    br.wait_for_element_by_css_selector(f"#{dropdown_id}").click()
    option = wait_for(lambda: next((o for o in br.driver.find_elements(By.CSS_SELECTOR, "[role=option]")
                                    if (o.text.strip() == label if exact else label in o.text)), None),
                      what=f"option {label!r}")
    option.click()


def click(br, selector):
    element = br.wait_for_element_by_css_selector(selector)
    br.driver.execute_script("arguments[0].scrollIntoView({block: 'center'}); arguments[0].click();", element)


def text(br, selector):
    """The element's text; "" when there is none, or when the page redraws it while it is read
    (a stale element: the waits that call this then read it again)."""
    from selenium.common.exceptions import StaleElementReferenceException

    try:
        found = br.driver.find_elements(By.CSS_SELECTOR, selector)
        return found[0].text if found else ""
    except StaleElementReferenceException:
        return ""


def query(br):
    """The current URL's query parameters (the last value of each)."""
    return {k: v[-1] for k, v in parse_qs(urlparse(br.driver.current_url).query).items()}


WINDOW = (1280, 800)
"""The session browser's viewport (benchmarks/chromium.py): :func:`viewport` puts it back."""


class viewport:  # lower case: used as ``with viewport(br, 768, 1024):``
    """The browser's viewport this many CSS pixels wide and tall for the with block, then 1280×800 again."""

    def __init__(self, br, width: int, height: int):
        self.br, self.size = br, (width, height)

    @staticmethod
    def set(br, width: int, height: int):
        br.driver.execute_cdp_cmd("Emulation.setDeviceMetricsOverride",
                                  {"width": width, "height": height, "deviceScaleFactor": 1, "mobile": False})

    def __enter__(self):
        self.set(self.br, *self.size)
        return self.br

    def __exit__(self, *exc):
        self.set(self.br, *WINDOW)


FIGURES_JS = """
const shown = (el) => el.offsetParent !== null && el.getBoundingClientRect().width > 0;
const plots = Array.from(document.querySelectorAll('.js-plotly-plot')).filter(shown);
return {
    loading: document.querySelectorAll('[data-dash-is-loading="true"]').length,
    plots: plots.map(gd => {
        const r = gd.getBoundingClientRect();
        const buttons = Array.from(gd.querySelectorAll('.modebar-btn'))
            .map(b => b.getAttribute('data-title'));
        return {id: (gd.closest('[id]') || {}).id || '', drawn: !!(gd._fullLayout && gd._fullData),
                left: r.left, right: r.right, width: r.width, height: r.height, buttons: buttons};
    }),
    scrollWidth: document.documentElement.scrollWidth,
    innerWidth: window.innerWidth,
};
"""


def figures(br):
    """The shown figures (id, drawn, box, mode bar button titles), the page's scrollWidth and innerWidth."""
    return br.driver.execute_script(FIGURES_JS)


def wait_for_figures(br, timeout=60, at_least=1):
    """Wait until the page shows ``at_least`` figures, all drawn, and nothing loading; return figures()."""
    def ready():
        found = figures(br)
        plots = found["plots"]
        done = len(plots) >= at_least and all(p["drawn"] for p in plots) and not found["loading"]
        return found if done else None
    return wait_for(ready, timeout=timeout, what=f"{at_least}+ drawn figures")


DRAWN_JS = """
return Array.from(document.querySelectorAll('.paper-graph .js-plotly-plot'))
    .filter(gd => gd._fullData && gd._fullData.length > 0).length;
"""
"""How many of Paper figures' 14 graphs are drawn (each is put in its place when near the screen)."""


def scroll_through_paper(br):
    """Scroll the Paper page card by card; every figure is drawn once it comes near the screen."""
    for card in br.driver.find_elements(By.CSS_SELECTOR, ".paper-card"):
        br.driver.execute_script("arguments[0].scrollIntoView();", card)
        time.sleep(0.05)
    wait_for(lambda: br.driver.execute_script(DRAWN_JS) == 14, timeout=30, what="every paper figure drawn")


def open_with_figures(br, path, at_least=1):
    """open_page, then wait_for_figures; Paper figures scrolled through first (they are drawn lazily)."""
    open_page(br, path)
    if path.startswith("/paper"):
        scroll_through_paper(br)
    return wait_for_figures(br, at_least=at_least)
