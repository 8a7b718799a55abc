"""pages/_math.py: the Model page's TeX as MathML, made on the server."""

from __future__ import annotations

from pages._math import mathml, with_mathml


def test_inline_and_display_math_become_math_elements():
    text = with_mathml("Weighted by $\\lambda$:\n\n$$ s' = \\lambda\\,\\psi(m) + (1 - \\lambda)\\,s $$\n")
    assert "$" not in text
    assert text.count('<math xmlns="http://www.w3.org/1998/Math/MathML" display="inline">') == 1
    assert text.count('<math xmlns="http://www.w3.org/1998/Math/MathML" display="block">') == 1
    assert text.startswith("Weighted by <math")
    assert "&#x003BB;" in text


def test_a_formula_stays_on_one_line_and_in_its_table_cell():
    row = with_mathml("| sigmoid | $1/(1 + e^{-k(\\lvert m\\rvert - p)})$ | avoidable |")
    assert "\n" not in row
    assert row.count("|") == 4  # the cell separators only: the formula's bars are entities
    assert row.count('<mo lspace="0" rspace="0">&#x0007C;</mo>') == 2  # |m| set tight, as TeX does


def test_fractions_and_vectors():
    out = mathml(r"\frac{1}{1 + e^{-x}}")
    assert "<mfrac>" in out
    assert "<msup>" in out
    assert '<mi mathvariant="bold">b</mi>' in mathml(r"\mathbf b")  # made bold by assets/style.css
