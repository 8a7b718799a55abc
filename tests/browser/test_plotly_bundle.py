"""Every figure of every page draws with the app's plotly.js (tests/test_plotly_bundle.py says why).

plotly.js draws a trace whose type it has no module for as a scatter, silently; so each page's
figures are compared trace by trace: the type a figure asks for is the type plotly.js drew. On the
shipped solutions (``sbr``), each page in its default view and in its other views.
"""

from __future__ import annotations

import pytest

from selfcause.lesson.steps import step_count

from .helpers import console_errors, open_with_figures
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
