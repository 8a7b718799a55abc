"""The lesson as one standalone HTML file: plotly.js inside, no server, no network (a student keeps it).

    >>> from selfcause.lesson.handout import lesson_html
    >>> Path("lesson.html").write_text(lesson_html())

The same steps as the Lesson page (:mod:`selfcause.lesson.steps`): each a section with its sentences, its
guess (an HTML ``details`` element: the answer shows on a click, with or without scripts) and its
figure; ← and → step through them, and without scripts every step is shown one after another.
plotly.js is written once; each figure's data as compact JSON.
"""

from __future__ import annotations

import html

from selfcause.lesson.steps import build_step, step_count

STYLE = """
body { font-family: Arial, Helvetica, sans-serif; font-size: 18px; line-height: 1.45; color: #111;
  margin: 0; }
header { background: #13294b; color: #fff; padding: 0.5rem 1rem; display: flex; flex-wrap: wrap; gap: 0.8rem;
  align-items: center; }
header h1 { font-size: 1.3rem; margin: 0; flex: 1; }
header button { font-size: 1rem; padding: 0.25rem 0.8rem; }
main { padding: 0.5rem 1rem 2rem; }
section { display: grid; grid-template-columns: minmax(18rem, 2fr) 3fr; gap: 1rem; align-items: start;
  border-bottom: 1px solid #bbb; padding: 0.5rem 0 1rem; }
.js section { display: none; border: 0; }
.js section.current { display: grid; }
section h2 { font-size: 1.5rem; margin: 0.3rem 0; }
details { margin: 0.7rem 0; padding: 0.5rem 0.7rem; background: #f4f5f7; border-left: 5px solid #0b5cad; }
summary { cursor: pointer; }
.figure { width: 100%; height: 480px; min-width: 0; }
.hint, .source { color: #444; font-size: 0.9rem; }
@media (max-width: 1000px) { section, .js section.current { grid-template-columns: minmax(0, 1fr); } }
"""

SCRIPT = """
document.documentElement.classList.add('js');
(function () {
  var sections = Array.prototype.slice.call(document.querySelectorAll('section'));
  var drawn = {};
  function draw(i) {
    if (drawn[i]) { Plotly.Plots.resize(sections[i].querySelector('.figure')); return; }
    var div = sections[i].querySelector('.figure');
    var fig = JSON.parse(document.getElementById('figure-' + (i + 1)).textContent);
    fig.layout.autosize = true; delete fig.layout.width;
    Plotly.newPlot(div, fig.data, fig.layout, {responsive: true, displaylogo: false});
    drawn[i] = true;
  }
  function show(i) {
    i = Math.max(0, Math.min(sections.length - 1, i));
    sections.forEach(function (s, j) { s.classList.toggle('current', j === i); });
    document.getElementById('count').textContent = 'Step ' + (i + 1) + ' of ' + sections.length;
    if (location.hash !== '#step-' + (i + 1)) { history.replaceState(null, '', '#step-' + (i + 1)); }
    draw(i);
    current = i;
  }
  var current = Math.max(0, (parseInt((location.hash.match(/step-(\\d+)/) || [])[1], 10) || 1) - 1);
  document.getElementById('prev').onclick = function () { show(current - 1); };
  document.getElementById('next').onclick = function () { show(current + 1); };
  document.addEventListener('keydown', function (e) {
    if (e.key === 'ArrowLeft') { show(current - 1); }
    if (e.key === 'ArrowRight') { show(current + 1); }
  });
  show(current);
}());
"""


def _figure_json(figure) -> str:
    """The figure's data and layout as compact JSON, safe inside a script element."""
    text = figure.to_json(pretty=False, remove_uids=True, engine="json")
    return text.replace("</", "<\\/")


def lesson_html(base_url: str = "http://127.0.0.1:8050") -> str:
    """The whole lesson, one HTML document; each step names the explorer's page it comes from."""
    from selfcause.core.paths import plotly_bundle
    from selfcause.core.version import __version__

    parts = []
    for number in range(1, step_count() + 1):
        s = build_step(number)
        paragraphs = "".join(f"<p>{html.escape(p)}</p>" for p in s.text)
        answer = "".join(f"<p>{html.escape(a)}</p>" for a in s.answer)
        size = f' style="height: {int(s.height)}px"' if s.height else ""  # a step that needs more room
        parts.append(
            f'<section id="step-{number}"><div>'
            f"<h2>{number}. {html.escape(s.title)}</h2>{paragraphs}"
            f"<details><summary><strong>Guess first:</strong> {html.escape(s.question)} "
            f'<span class="hint">(click to reveal)</span></summary>{answer}</details>'
            f'<p class="source">In the explorer: {html.escape(s.link)}, '
            f"<code>{html.escape(base_url + s.href)}</code></p></div>"
            f'<div class="figure" id="plot-{number}"{size}></div>'
            f'<script type="application/json" id="figure-{number}">{_figure_json(s.figure)}</script>'
            f"</section>")
    return (
        "<!DOCTYPE html>\n<html lang=\"en\"><head><meta charset=\"utf-8\">"
        "<meta name=\"viewport\" content=\"width=device-width, initial-scale=1\">"
        f"<title>selfcause: a lesson</title><style>{STYLE}</style>"
        f"<script>{plotly_bundle().read_text(encoding='utf-8')}</script></head><body>"
        "<header><h1>Self-caused stimulation: a lesson (Garner &amp; Egbert 2022)</h1>"
        '<button id="prev">← back</button><span id="count"></span><button id="next">next →</button>'
        "</header><main>" + "".join(parts) +
        f'<p class="hint">Made by selfcause {html.escape(__version__)} from its shipped solutions, census '
        "and study; the figures are live plotly figures, drawn in this file without a network.</p>"
        f"</main><script>{SCRIPT}</script></body></html>\n"
    )


__all__ = ["lesson_html"]
