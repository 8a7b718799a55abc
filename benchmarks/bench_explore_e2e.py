"""Explore in a real browser: from a control's change to the figures redrawn, per kind of change.

    python benchmarks/bench_explore_e2e.py [--reps 20] [--url http://127.0.0.1:8050] [--quiet-ms 300]

Starts the real app (``python app.py --no-worker``, a temporary $SELFCAUSE_HOME, the shipped
solutions) unless ``--url`` names one already running, and drives headless Chromium (1280×800)
on Explore with the 12 clock lights at T = 50 (``/explore?lights=clock&duration=50``). Each kind of
change is made as a user makes it (a value typed and committed with Enter and Tab, an option picked
from a dropdown), alternating between two values so that every change is real: λ, the
interference function, the focused light, the time cursor t, the duration T and the solution;
then λ typed to values it has not had (a new simulation each time).

Measured in the page: the change starts at the timestamp of the first input event after the
benchmark arms its listeners (the key or pointer press that commits the change) and ends at the
last ``plotly_afterplot`` or change of a drawn path (the time cursor moves shapes without a
replot) of the two graphs (arena and time series), once they have been quiet for ``--quiet-ms``
with no ``_dash-update-component`` request in flight. "server ms" is the summed duration of the
``_dash-update-component`` requests the change made (from the page's resource timings: the
server's work plus loopback), "requests" their number. Every kind is changed twice
first, unmeasured (Numba compiles, first-time code paths, the browser's caches). Repeats alternate
between two values, so from the third the server's run cache holds the simulation (and what the
figures draw of it); the last kind's λ values are new each time, so its runs are simulated. Run it alone:
anything else on the machine skews it. The last line times the same fixed work in the page and in
Python before and after the changes: the machine's speed varies, and the table's figures with it.
"""

from __future__ import annotations

import argparse
import math
import os
import statistics
import tempfile
import time
from pathlib import Path

from chromium import WINDOW, headless_chromium
from running_app import running_app

PAGE = "/explore?lights=clock&duration=50"
GRAPHS = ("ex-arena", "ex-timeseries")

# (kind of change, how it is made, the control's selector, the two values it alternates between)
CHANGES = (
    ("λ (typed)", "type", "#ex-lam input[type=number]", ("0.5", "0.3")),
    ("interference (dropdown)", "pick", "#ex-interference", ("sinusoidal", "squared")),
    ("focused light", "pick", "#ex-focus", ("light 3", "light 9")),
    ("time cursor t", "type", "#ex-time input[type=number]", ("20", "35")),
    ("duration T", "type", "#ex-duration", ("40", "50")),
    ("solution", "pick", "#ex-solution", ("squared", "ancestor")),
    # last, so that it leaves the other kinds' runs as their warm-up left them
    ("λ (typed, new values)", "type", "#ex-lam input[type=number]", "new"),
)
NEW_LAMS = tuple(f"{k / 100:.2f}" for k in (*range(60, 100), *range(1, 30), *range(31, 50), *range(51, 60)))
"""λ values the last kind types, none twice and neither of the λ kind's two: each change is a new
run (simulated, nothing cached), as when a class moves λ through values it has not seen yet."""


def values_of(values, reps: int) -> tuple[list, list]:
    """The values a kind of change is set to while warming up, and then while measured."""
    if values == "new":
        return list(NEW_LAMS[:2]), list(NEW_LAMS[2:2 + reps])
    return list(values), [values[rep % 2] for rep in range(reps)]

# Listeners, installed once per page: afterplot events of the graphs, the first input event after
# arming (its timeStamp is on the performance.now() clock), and the Dash requests in flight.
HOOK_JS = """
const ids = arguments[0];
const log = window.__bench || (window.__bench = {events: [], t0: null, trigger: null, armed: false,
                                                 inflight: 0, lastResponse: 0});
for (const id of ids) {
    const gd = document.querySelector('#' + id + ' .js-plotly-plot');
    if (!gd || !gd.on || !gd._fullData) { return false; }
    if (!gd.__benchHooked) {
        gd.on('plotly_afterplot', () => log.events.push([id, performance.now()]));
        // the time cursor moves shapes' SVG paths itself (assets/shapes.js), with no plotly event
        new MutationObserver(() => log.events.push([id, performance.now()])).observe(
            gd, {subtree: true, attributes: true, attributeFilter: ['d']});
        gd.__benchHooked = true;
    }
}
if (!log.listening) {
    for (const type of ['keydown', 'pointerdown', 'mousedown', 'focusout']) {
        window.addEventListener(type, (event) => {
            if (log.armed && log.t0 === null) { log.t0 = event.timeStamp; log.trigger = type; }
        }, true);
    }
    const fetch = window.fetch;
    window.fetch = function (...args) {
        const url = String((args[0] && args[0].url) || args[0]);
        const promise = fetch.apply(this, args);
        if (url.includes('_dash-update-component')) {
            log.inflight += 1;
            promise.finally(() => { log.inflight -= 1; log.lastResponse = performance.now(); });
        }
        return promise;
    };
    performance.setResourceTimingBufferSize(5000);
    log.listening = true;
}
return true;
"""

ARM_JS = """
const log = window.__bench;
log.events = []; log.t0 = null; log.trigger = null; log.armed = true;
performance.clearResourceTimings();
"""

# A typed value, committed as a user commits it (the whole value, then Enter, then leaving the box),
# in one go: typing key by key would let the slider's box commit each prefix ("2", then "20").
TYPE_JS = """
const box = arguments[0], value = arguments[1], log = window.__bench;
box.focus();
const setValue = Object.getOwnPropertyDescriptor(HTMLInputElement.prototype, 'value').set;
log.t0 = performance.now(); log.trigger = 'input';
setValue.call(box, value);
box.dispatchEvent(new Event('input', {bubbles: true}));
box.dispatchEvent(new KeyboardEvent('keydown', {key: 'Enter', code: 'Enter', keyCode: 13, bubbles: true}));
box.blur();
"""

STATUS_JS = """
const log = window.__bench;
const now = performance.now();
if (log.t0 === null) { return {t0: null, now: now, early: log.events.length}; }
const after = log.events.filter(e => e[1] >= log.t0);
const requests = performance.getEntriesByType('resource')
    .filter(r => r.name.includes('_dash-update-component') && r.startTime >= log.t0);
return {t0: log.t0, now: now, trigger: log.trigger, n: after.length,
        early: log.events.length - after.length,
        last: after.length ? after[after.length - 1][1] : null,
        graphs: Array.from(new Set(after.map(e => e[0]))),
        inflight: log.inflight, lastResponse: log.lastResponse,
        server: requests.reduce((sum, r) => sum + r.duration, 0), requests: requests.length};
"""

DRAWN_JS = """
const gd = document.querySelector('#ex-arena .js-plotly-plot');
return !!(gd && gd._fullData && gd._fullData.filter(
    t => t.mode === 'lines' && (t.name || '').startsWith('light ')).length === 12);
"""


def _until(condition, timeout: float, what: str):
    deadline = time.monotonic() + timeout
    while True:
        value = condition()
        if value:
            return value
        if time.monotonic() > deadline:
            raise SystemExit(f"timed out after {timeout:g} s waiting for {what}")
        time.sleep(0.02)


def _option(driver, label: str):
    """The open dropdown's option with this text (exactly, else the first that contains it)."""
    from selenium.webdriver.common.by import By

    options = driver.find_elements(By.CSS_SELECTOR, "[role=option]")
    exact = [o for o in options if o.text.strip() == label]
    return (exact or [o for o in options if label in o.text] or [None])[0]


def change(driver, how: str, selector: str, value: str, quiet_ms: float, timeout: float) -> dict:
    """Make one change as a user does; return the page's measurement once the graphs are quiet."""
    from selenium.webdriver.common.by import By

    _until(lambda: driver.execute_script(HOOK_JS, list(GRAPHS)), timeout, "the graphs")
    control = driver.find_element(By.CSS_SELECTOR, selector)
    if how == "type":
        driver.execute_script(ARM_JS + "window.__bench.armed = false;")
        driver.execute_script(TYPE_JS, control, value)
    else:
        from selenium.common.exceptions import ElementClickInterceptedException

        control.click()
        for search in driver.find_elements(By.CSS_SELECTOR, "input.dash-dropdown-search"):
            if search.is_displayed():  # a searchable list: narrow it down as a user would
                search.send_keys(value)
        option = _until(lambda: _option(driver, value), timeout, f"the option {value!r}")

        def picked():
            driver.execute_script("arguments[0].scrollIntoView({block: 'center'});", option)
            driver.execute_script(ARM_JS)
            try:
                option.click()
            except ElementClickInterceptedException:  # the list still opening, or under the search box
                return False
            return True

        _until(picked, timeout, f"the option {value!r} to take a click")

    def quiet():
        status = driver.execute_script(STATUS_JS)
        if status["t0"] is None or not status["n"] or status["inflight"]:
            return None
        settled = max(status["last"], status["lastResponse"])
        return status if status["now"] - settled >= quiet_ms else None

    status = _until(quiet, timeout, f"the graphs to redraw after {selector} = {value}")
    status["ms"] = status["last"] - status["t0"]
    return status


REFERENCE_JS = """
let x = 0;
const start = performance.now();
for (let i = 1; i < 20000000; i++) { x += Math.sqrt(i) % 3; }
return [performance.now() - start, x];
"""


def reference_ms(driver=None) -> float:
    """The same fixed work each time, in ms (median of 5): in the browser's page with a driver,
    else in this Python. It says how fast the machine is right now: on this shared 2-core machine
    it varies by tens of percent from one hour to the next, and every figure of the table with it."""
    times = []
    for _ in range(5):
        if driver is not None:
            times.append(driver.execute_script(REFERENCE_JS)[0])
        else:
            start = time.perf_counter()
            sum(i * i % 7 for i in range(1_000_000))
            times.append(1e3 * (time.perf_counter() - start))
    return statistics.median(times)


def p90(values: list[float]) -> float:
    ordered = sorted(values)
    return ordered[max(0, math.ceil(0.9 * len(ordered)) - 1)]


def measure(url: str, reps: int, quiet_ms: float, timeout: float) -> tuple[list, dict]:
    """Each kind of change's measurements, and the machine's reference times before and after."""
    with headless_chromium() as br:
        driver = br.driver
        driver.get(url + PAGE)
        _until(lambda: driver.execute_script(DRAWN_JS), 120, "Explore's 12 trajectories")
        reference = {"browser": reference_ms(driver), "python": reference_ms()}
        for _kind, how, selector, values in CHANGES:  # warm-up: each kind to both values
            for value in values_of(values, reps)[0]:
                change(driver, how, selector, value, quiet_ms, timeout)
        results = []
        for kind, how, selector, values in CHANGES:
            warm, measured = values_of(values, reps)
            runs = [change(driver, how, selector, value, quiet_ms, timeout) for value in measured]
            if measured[-1] != warm[-1]:  # back to where the warm-up left it, for the next kind
                change(driver, how, selector, warm[-1], quiet_ms, timeout)
            results.append((kind, runs))
        reference = {"browser": (reference["browser"], reference_ms(driver)),
                     "python": (reference["python"], reference_ms())}
    return results, reference


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--reps", type=int, default=20)
    parser.add_argument("--url", help="an app already running (default: start one)")
    parser.add_argument("--quiet-ms", type=float, default=300.0)
    parser.add_argument("--timeout", type=float, default=60.0, help="seconds one change may take")
    args = parser.parse_args()
    if not 1 <= args.reps <= len(NEW_LAMS) - 2:
        parser.error(f"--reps: 1 to {len(NEW_LAMS) - 2}")
    if args.url:
        url = args.url.rstrip("/")
        results, reference = measure(url, args.reps, args.quiet_ms, args.timeout)
    else:
        with (tempfile.TemporaryDirectory() as folder,
              running_app(Path(folder), "--no-worker", startup=180) as (url, _app)):
            results, reference = measure(url, args.reps, args.quiet_ms, args.timeout)
    print(f"Explore in headless Chromium {WINDOW[0]}×{WINDOW[1]}, {url}{PAGE}: change to figures redrawn "
          f"(quiet {args.quiet_ms:g} ms); load average {os.getloadavg()[0]:.2f}")
    print(f"{'kind of change':<24} {'median ms':>9} {'p90 ms':>8} {'n':>4} {'server ms':>9} {'requests':>8}")
    early = 0
    for kind, runs in results:
        ms = [r["ms"] for r in runs]
        server = statistics.median(r["server"] for r in runs)
        requests = statistics.median(r["requests"] for r in runs)
        early += sum(r["early"] for r in runs)
        print(f"{kind:<24} {statistics.median(ms):9.0f} {p90(ms):8.0f} {len(ms):4d} {server:9.0f} "
              f"{requests:8g}")
    if early:
        print(f"note: {early} redraws came before a change's first input event (not counted)")
    (b0, b1), (p0, p1) = reference["browser"], reference["python"]
    print(f"machine reference (the same fixed work, before and after): browser {b0:.0f} and {b1:.0f} ms, "
          f"Python {p0:.0f} and {p1:.0f} ms; larger means a slower machine, and slower figures above")


if __name__ == "__main__":
    main()
