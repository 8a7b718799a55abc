"""Every figure of every page draws with the app's plotly.js (tests/test_plotly_bundle.py says why).

plotly.js draws a trace whose type it has no module for as a scatter, silently; so each page's
figures are compared trace by trace: the type a figure asks for is the type plotly.js drew. On the
shipped solutions (``sbr``), each page in its default view and in its other views.
"""

from __future__ import annotations

import pytest

from selfcause.lesson.steps import step_count

from .helpers import console_errors, open_with_figures, viewport
from .test_layout import PAGES

pytestmark = pytest.mark.browser

VIEWS = {**PAGES, **{f"/lesson/{n}": 1 for n in range(1, step_count() + 1)},
         "/beyond?view=robustness&solutions=squared": 1}  # (Beyond's neuron view is a table)

DRAWN_AS_ASKED_JS = """
const plots = Array.from(document.querySelectorAll('#_pages_content .js-plotly-plot'))
  .filter(gd => gd._fullData && gd.data);
return {version: window.Plotly.version, traces: Object.keys(window.Plotly.PlotSchema.get().traces).sort(),
        drawn: plots.flatMap(gd => gd.data.map((t, i) => [t.type || 'scatter',
                                                         (gd._fullData[i] || {}).type]))};
"""


@pytest.mark.parametrize("path", list(VIEWS))
def test_every_trace_is_drawn_as_the_type_it_asks_for_by_the_apps_own_plotly(sbr, path):
    open_with_figures(sbr, path, at_least=VIEWS[path])
    found = sbr.driver.execute_script(DRAWN_AS_ASKED_JS)
    assert found["traces"] == ["bar", "box", "heatmap", "scatter"]  # the app's bundle, not the full one
    assert found["version"] == "4.1.1"
    assert found["drawn"] or path == "/evolve", path  # Evolve's curve is empty until a run is picked
    wrong = [(asked, drawn) for asked, drawn in found["drawn"] if asked != drawn]
    assert wrong == [], f"{path}: plotly.js has no module for {sorted({a for a, _ in wrong})}"
    assert console_errors(sbr) == []


BUILTINS_JS = """
return {parseFloat: String(parseFloat('\\u180E-0')), parseInt: String(parseInt('\\u180E1')),
        numberParseFloat: String(Number.parseFloat('\\u180E2')), trim: '\\u180E'.trim().length,
        trimStart: '\\u180Ea'.trimStart().length, trimEnd: 'a\\u180E'.trimEnd().length};
"""


def test_plotly_draws_with_the_browsers_own_parse_and_trim_not_the_polyfills(sbr):
    """Dash's polyfill replaced them and they were 20-180 times slower (app.drop_dash_polyfill says why);
    the browser's own count U+180E as no white space, which tells them apart."""
    open_with_figures(sbr, "/rainclouds")
    assert sbr.driver.execute_script(BUILTINS_JS) == {"parseFloat": "NaN", "parseInt": "NaN",
                                                      "numberParseFloat": "NaN", "trim": 1, "trimStart": 2,
                                                      "trimEnd": 2}
    assert console_errors(sbr) == []


NAMES_JS = """
const gd = document.querySelector('#rc-graph .js-plotly-plot') || document.querySelector('#rc-graph');
const box = gd.getBoundingClientRect();
const names = Array.from(gd.querySelectorAll('.xtick text, .x2tick text'))
  .map(t => t.getBoundingClientRect());
return {redrawn: '_redrawFromAutoMarginCount' in gd._fullLayout, names: names.length,
        outside: names.filter(r => r.bottom > box.bottom + 0.5 || r.right > box.right + 0.5
                                   || r.left < box.left - 0.5).length};
"""


@pytest.mark.parametrize("psi", ["0", "1", "own"])
def test_rainclouds_draw_once_on_a_wide_page_and_keep_every_name_on_a_tablet(sbr, psi):
    """Automargin is on for the solutions' names only, and the bottom margin holds them level at 1280 px:
    no second draw there; at 768 px they turn and the margin grows to keep them in the figure."""
    path = f"/rainclouds?psi={psi}"
    open_with_figures(sbr, path)
    wide = sbr.driver.execute_script(NAMES_JS)
    assert wide == {"redrawn": False, "names": 10, "outside": 0}
    with viewport(sbr, 768, 1024):
        open_with_figures(sbr, path)
        narrow = sbr.driver.execute_script(NAMES_JS)
    assert narrow["names"] == 10
    assert narrow["outside"] == 0
    assert console_errors(sbr) == []
