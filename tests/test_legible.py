"""Figures and tables a projector shows legibly: log axes with a few ticks written out, every neuron
row named, every light of the Lesions table within reach (tests/browser/test_legible.py: the pages)."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest
from pages_app import _app, find

from selfcause import figures
from selfcause.figures.analysis import fitness_figure, robustness_figure
from selfcause.figures.style import log_ticks

ROOT = Path(__file__).resolve().parent.parent


def visible_ticks(axis, values) -> list[float]:
    """The axis's tick values within the range of the data it shows."""
    lo, hi = min(values), max(values)
    return [t for t in axis.tickvals if lo <= t <= hi]


def test_the_robustness_figures_log_axis_has_a_few_ticks_each_written_out():
    lams = np.linspace(0, 1, 21)
    curves = {"a": (lams, np.geomspace(0.3, 300, 21), np.arange(21) % 13),
              "b": (lams, np.geomspace(250, 0.35, 21), np.arange(21) % 13)}
    axis = robustness_figure(curves).layout.yaxis
    values = [v for _, fitness, _ in curves.values() for v in fitness]
    ticks = visible_ticks(axis, values)
    assert 3 <= len(ticks) <= 7  # plotly's own labels of this range: 1, 2, 5, 10, 2, 5, 100, 2 ... crowd
    assert list(axis.ticktext) == [f"{t:g}" for t in axis.tickvals]  # each with its magnitude: 0.3, 100


def test_the_evolve_curves_log_axis_stays_legible_over_five_decades():
    rows = [{"generation": g, "best": b, "median": 2 * b} for g, b in enumerate(np.geomspace(20000, 0.2, 50))]
    axis = fitness_figure(rows, 50).layout.yaxis
    assert 3 <= len(visible_ticks(axis, [0.2, 40000])) <= 7
    assert list(axis.ticktext) == [f"{t:g}" for t in axis.tickvals]


@pytest.mark.parametrize(("values", "texts"), [
    ([0.3, 300], ["0.3", "1", "3", "10", "30", "100", "300"]),
    ([0.9, 4.5], ["1", "2"]),
    ([1.0, 1e8], ["1", "100", "10000", "1e+06", "1e+08"]),
])
def test_log_ticks_choose_1_2_5_then_1_3_then_powers_of_ten(values, texts):
    assert log_ticks(values)["ticktext"] == texts


def test_the_time_series_names_every_neuron_row():
    from selfcause import load_genome, simulate

    genome = load_genome(ROOT / "data" / "populations" / "squared.json")
    run = simulate(genome, [(0.0, 3.0)], interference="squared", lam=0.5, duration=2)
    axis = figures.timeseries_figure(run, 0, genome=genome).layout.yaxis4
    assert list(axis.tickvals) == list(range(1, 11))
    assert list(axis.ticktext) == ["1 L in", "2 R in", "3", "4", "5", "6", "7", "8", "9 L mot", "10 R mot"]


def test_the_lesions_table_comes_in_halves_of_six_lights(monkeypatch):
    monkeypatch.setenv("SELFCAUSE_DATA", str(ROOT / "data" / "populations"))
    _app()
    from pages import lesions

    out = lesions.update("squared", ["interference-left"], 20, 0.5, "own", 0.5)
    tables = find(out["table"], "le-lights-table").children
    heads = [[th.children for th in t.children[0].children.children][1:] for t in tables]
    assert [[h.children[1] for h in head] for head in heads] == [[f" {h}" for h in range(1, 7)],
                                                                  [f" {h}" for h in range(7, 13)]]
