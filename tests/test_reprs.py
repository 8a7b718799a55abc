"""Notebook manners: one-line reprs, small HTML tables, plot methods returning plotly figures."""

from __future__ import annotations

import re

import plotly.graph_objects as go
import pytest
from conftest import random_genome

from selfcause import figures, simulate
from selfcause.genomes.types import Population


def test_a_genome_prints_one_short_line_and_a_ten_row_table():
    genome = random_genome(3)
    genome = type(genome).from_arrays(genome.tau, genome.bias, genome.weights, name="g-3",
                                      meta={"fitness": 1.25})
    line = repr(genome)
    assert "\n" not in line
    assert len(line) < 150
    assert line.startswith("Genome('g-3', τ ")
    assert line.endswith("fitness 1.25)")
    table = genome._repr_html_()
    assert table.count("<tr>") == 1 + 10
    assert "left motor" in table


def test_a_population_prints_its_size_condition_and_best_fitness():
    members = [random_genome(s) for s in range(4)]
    meta = {"name": "demo", "condition": {"interference": "squared", "lam": 0.5, "duration": 20.0},
            "seed": 9, "generations": 7, "fitness": [3.0, 1.5, 2.0, 4.0]}
    population = Population(members, meta=meta)
    assert repr(population) == ("Population(4 genomes, 'demo', squared λ=0.5 T=20, seed 9, generations 7, "
                                "best fitness 1.5)")
    table = population._repr_html_()
    assert table.count("<tr>") == 1 + 4
    assert table.index("<td>1</td>") < table.index("<td>0</td>")  # best first


def test_a_run_prints_one_line_and_plots_as_plotly_figures():
    genome = random_genome(5)
    run = simulate(genome, "clock", interference="sigmoid", lam=0.5, duration=3,
                   lesions={"interference-left"})
    line = repr(run)
    assert line.startswith("Trajectories(12 lights x 301 samples, sigmoid λ=0.5 T=3, "
                           "lesions interference-left")
    assert "\n" not in line
    assert len(line) < 200
    assert run._repr_html_().count("<tr>") == 1 + 12
    arena = run.plot()
    assert isinstance(arena, go.Figure)
    assert len([t for t in arena.data if t.mode == "lines" and (t.name or "").startswith("light ")]) == 12
    series = run.plot_timeseries(11, genome=genome)
    assert isinstance(series, go.Figure)
    assert len(series.data) > 5
    with pytest.raises(ValueError, match=re.escape("light: expected an index 0..11")):
        run.plot_timeseries(12)


def test_raincloud_takes_runs_by_label():
    runs = {name: simulate(random_genome(seed), "clock", duration=25) for name, seed in (("a", 1), ("b", 2))}
    fig = figures.raincloud(runs, squared=True)
    assert isinstance(fig, go.Figure)
    assert {"a", "b"} <= {t.name for t in fig.data}
    with pytest.raises(ValueError, match="no samples between 20 and 50"):
        figures.raincloud({"short": simulate(random_genome(1), "clock", duration=5)})
    with pytest.raises(ValueError, match="at least one"):
        figures.raincloud({})


def test_metadata_numbers_are_read_by_the_one_reader():
    """reprs reads a metadata number with selfcause.core.checked.real_or_none: a string or a bool is none."""
    import numpy as np

    from selfcause.core.checked import real_or_none

    assert real_or_none(3) == 3.0
    assert isinstance(real_or_none(3), float)
    assert real_or_none(np.float32(0.5)) == 0.5
    assert real_or_none(np.int64(7)) == 7.0
    assert real_or_none(True) is None
    assert real_or_none("1.5") is None
    assert real_or_none(None) is None
