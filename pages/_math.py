"""TeX in a page's Markdown, as MathML made on the server (the browser draws MathML itself).

``$...$`` is inline math and ``$$...$$`` display math; each becomes a ``<math>`` element
(latex2mathml), so the Markdown is shown with ``dangerously_allow_html=True`` and without dcc.Markdown's
MathJax. MathJax (a 2 MB script) took about 600 ms of the main thread to typeset the Model page's
formulas on a first load here; the MathML costs the browser nothing to speak of.
"""

from __future__ import annotations

import functools
import re

from latex2mathml.converter import convert

BAR = re.compile(r'<mo(?: stretchy="false")?>&#x0007C;</mo>')
"""A | of |c| or of \\lvert m\\rvert: latex2mathml leaves it to the browser's operator spacing, which puts a
space inside the bars; TeX sets none."""
MATH = re.compile(r"\$\$(.+?)\$\$|\$(.+?)\$", re.S)
"""Display math ($$...$$, first) or inline math ($...$); a TeX dollar is never escaped in these texts."""


@functools.lru_cache(maxsize=256)
def mathml(tex: str, display: bool = False) -> str:
    """One formula as a ``<math>`` element (one line: Markdown keeps it inside its paragraph or cell)."""
    text = convert(tex.strip(), display="block" if display else "inline").replace("\n", "")
    return BAR.sub('<mo lspace="0" rspace="0">&#x0007C;</mo>', text)  # an entity: a | ends a table cell


def with_mathml(markdown: str) -> str:
    """``markdown`` with every formula in it replaced by its MathML."""
    return MATH.sub(lambda m: mathml(m.group(1), True) if m.group(1) is not None else mathml(m.group(2)),
                    markdown)
