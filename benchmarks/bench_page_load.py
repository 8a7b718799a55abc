"""Every page's first load and a switch to it, in a real browser.

    python benchmarks/bench_page_load.py [--reps 3] [--url http://127.0.0.1:8050]

Starts the real app (``python app.py --no-worker``, a temporary $SELFCAUSE_HOME, the shipped
solutions) unless ``--url`` names one already running, and drives headless Chromium at 1280×800.
For each page, in the navbar's order:

* **first load**: the browser's cache cleared, the page's URL opened; from the navigation's start
  to the moment the page is *shown* (its layout rendered: the page's own content in
  ``#_pages_content``), and to the moment it is *complete* (every dcc.Graph that the layout and
  the callbacks' answers put on the page drawn, nothing loading, no Dash request in flight, for
  300 ms). The graphs are read from the answers because a graph's element exists only once
  dcc.Graph's code has loaded: before, a page whose layout brings its figures (Model) was taken for
  complete the moment its text showed. A figure drawn only as the
  reader scrolls toward it (Paper figures' beyond the first two screens, Lesions' lesioned time series:
  assets/paper_lazy.js, assets/lazy_graphs.js) is not counted until it is;
* **switch**: from another page (Model), a click on the page's navbar link; from the click to shown
  and to complete.

"First" is the first visit of this app process to the page (``--reps 1``) or, with more reps, each
rep with the cache cleared again: the server keeps what it computed (the run cache, the Paper
figures' cache), as it does for a class whose students open the same pages. Run it alone: anything
else on the machine skews it. A shared (virtual) machine's speed drifts by two times within an hour,
so the table is printed with the time of a fixed pure-Python loop before and after: compare tables
only at like speeds.
"""

from __future__ import annotations

import argparse
import statistics
import tempfile
import time
from pathlib import Path

from chromium import headless_chromium
from running_app import ROOT, running_app

PAGES = ("/", "/lesson", "/explore", "/rainclouds", "/lesions", "/probes", "/paper", "/strategies", "/beyond",
         "/evolve", "/library")

ARM_JS = """
if (!window.__benchFetch) {
  window.__benchRequests = 0;
  window.__benchGraphs = {};
  window.__benchFetch = window.fetch;
  // a dcc.Graph's id as its element's id (Dash's stringifyId for a dict id)
  const idText = (id) => typeof id !== 'object' ? String(id) : '{' + Object.keys(id).sort()
    .map((k) => JSON.stringify(k) + ':' + JSON.stringify(id[k])).join(',') + '}';
  const traces = (figure) => (figure && Array.isArray(figure.data)) ? figure.data.length : 0;
  // every dcc.Graph a layout or a callback's answer puts on the page: whether it is a lazy one, and
  // how many traces its figure has (a graph is drawn when plotly has drawn that many)
  const collect = (node, lazy) => {
    if (Array.isArray(node)) { node.forEach((n) => collect(n, lazy)); return; }
    if (!node || typeof node !== 'object') { return; }
    const props = node.props || {};
    if (node.type === 'Graph' && node.namespace === 'dash_core_components' && props.id !== undefined) {
      window.__benchGraphs[idText(props.id)] = {lazy: lazy, traces: traces(props.figure)};
    }
    const inLazy = lazy || !!props['data-lazy-seen'];
    for (const key in node) { if (key !== 'figure') { collect(node[key], inLazy); } }
  };
  const answered = (response) => {  // a callback's new figures: {id: {figure: {...}}}
    for (const id in response || {}) {
      const figure = response[id] && response[id].figure;
      if (figure && Array.isArray(figure.data)) {
        const graph = window.__benchGraphs[id] || {lazy: false};
        window.__benchGraphs[id] = {lazy: graph.lazy, traces: traces(figure)};
      }
    }
  };
  window.fetch = function () {
    const url = String(arguments[0] && arguments[0].url || arguments[0]);
    if (url.indexOf('_dash-update-component') < 0 && url.indexOf('_dash-layout') < 0) {
      return window.__benchFetch.apply(this, arguments);
    }
    window.__benchRequests += 1;  // until its answer is read, and the graphs in it noted
    return window.__benchFetch.apply(this, arguments).then(function (response) {
      response.clone().json().then(function (body) {
        if (body && body.response && body.response._pages_content) { window.__benchGraphs = {}; }
        collect(body, false);
        answered(body && body.response);
      }).catch(function () {}).finally(function () { window.__benchRequests -= 1; });
      return response;
    }, function (error) { window.__benchRequests -= 1; throw error; });
  };
}
"""
"""Installed before the page's own scripts (:func:`arm`). It counts Dash's requests in flight, and notes
every dcc.Graph in their answers with its figure's number of traces: a graph's element exists only once
dcc.Graph's code has loaded, so the page's content can be on screen, with no request out and no figure
in the document, before a single figure is drawn; and a graph first drawn empty is drawn again when
its figure comes."""
STATE_JS = """
const content = document.querySelector('#_pages_content');
const shown = !!(content && content.children.length && content.textContent.trim().length > 20
                 && !content.querySelector('._dash-loading'));
const graphs = window.__benchGraphs || {};
let drawn = true, figures = 0;
for (const id in graphs) {
  const element = document.getElementById(id);
  if (!element) { drawn = drawn && graphs[id].lazy; continue; }  // not yet mounted: its code is loading
  if (element.closest('[data-lazy-seen]:not([data-lazy-shown])') || !element.getClientRects().length) {
    continue;  // drawn only when scrolled near, or in a hidden view
  }
  const plot = element.querySelector('.js-plotly-plot');
  // drawn, and with the figure last sent (an earlier figure has another number of traces)
  if (plot && plot._fullData && plot._fullLayout && plot._fullData.length === graphs[id].traces) {
    figures += 1;
  } else {
    drawn = false;
  }
}
const loading = !!document.querySelector('[data-dash-is-loading="true"], ._dash-loading-callback');
return {now: performance.now(), shown: shown, complete: shown && drawn && !loading
        && (window.__benchRequests || 0) === 0, figures: figures};
"""


def arm(driver) -> None:
    """ARM_JS in every document this browser opens from now on, before the page's scripts (once)."""
    if not getattr(driver, "_bench_armed", False):
        driver.execute_cdp_cmd("Page.addScriptToEvaluateOnNewDocument", {"source": ARM_JS})
        driver._bench_armed = True


def _wait(driver, start_ms: float, timeout: float = 120.0) -> tuple[float, float, int]:
    """(ms to shown, ms to complete, figures) measured in the page from ``start_ms`` (performance.now)."""
    shown = complete = None
    quiet_since = None
    deadline = time.monotonic() + timeout
    while time.monotonic() < deadline:
        state = driver.execute_script(STATE_JS)
        if state["shown"] and shown is None:
            shown = state["now"] - start_ms
        if state["complete"]:
            quiet_since = quiet_since or state["now"]
            if state["now"] - quiet_since >= 300:
                complete = quiet_since - start_ms
                return shown, complete, state["figures"]
        else:
            quiet_since = None
        time.sleep(0.02)
    raise TimeoutError("the page did not finish loading")


def first_load(br, base: str, path: str) -> tuple[float, float, int]:
    driver = br.driver
    driver.get("about:blank")
    driver.execute_cdp_cmd("Network.enable", {})
    driver.execute_cdp_cmd("Network.clearBrowserCache", {})
    arm(driver)
    driver.get(base + path)
    return _wait(driver, 0.0)  # performance.now() counts from the navigation's start


def switch(br, base: str, path: str) -> tuple[float, float, int]:
    driver = br.driver
    arm(driver)
    driver.get(base + "/")
    _wait(driver, 0.0)
    link = driver.find_element("css selector", f".nav-link[href='{path}']")
    start = driver.execute_script("return performance.now();")
    link.click()
    return _wait(driver, start)


BROWSER_LOOP_JS = """
const start = performance.now();
let objects = [], total = 0;
for (let i = 0; i < 3000000; i++) {
  objects.push({i: i, s: 'n' + (i % 1000)});
  if (objects.length > 1000) { total += objects.length; objects = []; }
}
return performance.now() - start + 0 * total;
"""
"""A fixed piece of main-thread JavaScript (allocation, strings: what a page load does), the browser's
own speed beside the table: the Python loop missed slow spells that slowed every page by half."""


def browser_speed(br) -> float:
    """ms the browser's main thread takes for BROWSER_LOOP_JS, the best of three, on a blank page."""
    br.driver.get("about:blank")
    return min(br.driver.execute_script(BROWSER_LOOP_JS) for _ in range(3))


def measure(base: str, reps: int, pages=PAGES) -> list[dict]:
    rows = []
    with headless_chromium() as br:
        rows.append(browser_speed(br))
        for path in pages:
            loads = [first_load(br, base, path) for _ in range(reps)]
            switches = [switch(br, base, path) for _ in range(reps)] if path != "/" else []
            rows.append({"page": path, "figures": loads[0][2],
                         "first_shown": [r[0] for r in loads], "first_complete": [r[1] for r in loads],
                         "switch_shown": [r[0] for r in switches],
                         "switch_complete": [r[1] for r in switches]})
        rows.append(browser_speed(br))
    return rows


def machine_speed() -> float:
    """ms this machine takes for a fixed pure-Python loop (ten million additions), the best of three."""
    best = float("inf")
    for _ in range(3):
        start = time.perf_counter()
        total = 0
        for i in range(10_000_000):
            total += i
        best = min(best, time.perf_counter() - start)
    return 1000 * best


def _ms(values) -> str:
    if not values:
        return "-"
    if len(values) == 1:
        return f"{values[0]:.0f}"
    return f"{values[0]:.0f} / {statistics.median(values[1:]):.0f}"


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--reps", type=int, default=3, help="loads of each page (the first is the first)")
    parser.add_argument("--url", help="an app already running (default: start one)")
    parser.add_argument("--pages", nargs="+", choices=PAGES, default=PAGES, metavar="PATH",
                        help="only these pages (default: all, in the navbar's order)")
    args = parser.parse_args()
    before = machine_speed()
    if args.url:
        rows = measure(args.url.rstrip("/"), args.reps, args.pages)
    else:
        with tempfile.TemporaryDirectory() as home, \
                running_app(Path(home), "--no-worker", data=ROOT / "data" / "populations") as (url, _):
            rows = measure(url, args.reps, args.pages)
    print("ms, from the navigation (first load, cache cleared) or the navbar click (switch) to the page "
          "shown and to every figure drawn; with --reps > 1: first / median of the others")
    browser = (rows.pop(0), rows.pop())
    print(f"machine speed: a fixed Python loop took {before:.0f} ms before and {machine_speed():.0f} ms "
          f"after; a fixed JavaScript loop in the browser {browser[0]:.0f} ms and {browser[1]:.0f} ms "
          "(the less, the faster)")
    print()
    print("| page | figures | first load: shown | first load: complete | switch: shown | switch: complete |")
    print("|---|---|---|---|---|---|")
    for r in rows:
        print(f"| {r['page']} | {r['figures']} | {_ms(r['first_shown'])} | {_ms(r['first_complete'])} | "
              f"{_ms(r['switch_shown'])} | {_ms(r['switch_complete'])} |")


if __name__ == "__main__":
    main()
